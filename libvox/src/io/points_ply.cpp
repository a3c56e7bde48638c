// SPDX-License-Identifier: GPL-3.0-or-later
#include <cstring>
#include <fstream>
#include <sstream>

#include "vox/io/points.hpp"

namespace vox {

namespace fs = std::filesystem;

namespace {

// Property list of the stable schema, in file order.
struct Prop {
  const char* type;
  const char* name;
};
constexpr Prop kProps[] = {
    {"double", "x"},    {"double", "y"}, {"double", "z"}, {"int", "i"},    {"int", "j"},
    {"int", "k"},       {"float", "nx"}, {"float", "ny"}, {"float", "nz"}, {"int", "object"},
    {"uchar", "state"}, {"int", "bi"},   {"int", "bj"},   {"int", "bk"},   {"int", "steps"},
};

template <class T>
void put(std::string& s, T v) {
  char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));  // x86-64 and every supported target are little-endian
  s.append(b, sizeof(T));
}

template <class T>
T get(const char*& p) {
  T v;
  std::memcpy(&v, p, sizeof(T));
  p += sizeof(T);
  return v;
}

constexpr std::size_t kRecordBytes = 3 * 8 + 3 * 4 + 3 * 4 + 4 + 1 + 3 * 4 + 4;

}  // namespace

void write_points_ply(const fs::path& path, const PointsPly& d, bool binary) {
  const std::size_t n = d.points.size();
  if (d.normals.size() != n || d.visibility.size() != n || d.points.objects.size() != n ||
      (!d.exact.empty() && d.exact.size() != n))
    throw InvalidInput(path.string() + ": points, normals, visibility and exact differ in length");
  const bool exact = !d.exact.empty();
  std::string s;
  s.reserve(512 + n * (binary ? kRecordBytes : 120));
  s += "ply\nformat ";
  s += binary ? "binary_little_endian" : "ascii";
  s += " 1.0\ncomment written by libvox (schema: docs/formats.md)\n";
  for (const auto& [k, v] : d.comments) s += "comment vox " + k + " " + v + "\n";
  std::ostringstream g;
  g.precision(17);
  g << "comment vox grid " << d.spec.dims[0] << "," << d.spec.dims[1] << "," << d.spec.dims[2]
    << " origin " << d.spec.origin.x() << "," << d.spec.origin.y() << "," << d.spec.origin.z()
    << " h " << d.spec.h << "\n";
  s += g.str();
  s += "element vertex " + std::to_string(n) + "\n";
  for (const auto& p : kProps) s += std::string("property ") + p.type + " " + p.name + "\n";
  if (exact) s += "property uchar exact\n";
  s += "end_header\n";
  char line[512];
  for (std::size_t m = 0; m < n; ++m) {
    const Coord c = d.points.points[m];
    const Vec3 w = d.spec.world(c);
    const Vec3& nn = d.normals[m];
    const auto& v = d.visibility[m];
    if (binary) {
      put(s, w.x()), put(s, w.y()), put(s, w.z());
      put<std::int32_t>(s, c.i), put<std::int32_t>(s, c.j), put<std::int32_t>(s, c.k);
      put(s, static_cast<float>(nn.x())), put(s, static_cast<float>(nn.y())),
          put(s, static_cast<float>(nn.z()));
      put<std::int32_t>(s, d.points.objects[m]);
      put<std::uint8_t>(s, static_cast<std::uint8_t>(v.state));
      put<std::int32_t>(s, v.blocker.i), put<std::int32_t>(s, v.blocker.j),
          put<std::int32_t>(s, v.blocker.k);
      put<std::int32_t>(s, v.steps);
      if (exact) put<std::uint8_t>(s, d.exact[m] ? 1 : 0);
    } else {
      const int len = std::snprintf(
          line, sizeof line, "%.17g %.17g %.17g %d %d %d %.9g %.9g %.9g %d %d %d %d %d %d\n", w.x(),
          w.y(), w.z(), c.i, c.j, c.k, static_cast<double>(static_cast<float>(nn.x())),
          static_cast<double>(static_cast<float>(nn.y())),
          static_cast<double>(static_cast<float>(nn.z())), int(d.points.objects[m]), int(v.state),
          v.blocker.i, v.blocker.j, v.blocker.k, int(v.steps));
      s.append(line, static_cast<std::size_t>(len));
      if (exact) {
        s.back() = ' ';
        s += d.exact[m] ? "1\n" : "0\n";
      }
    }
  }
  write_file_atomic(path, s);
}

PointsPly read_points_ply(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError(path.string() + ": cannot open");
  std::string data((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto fail = [&](const std::string& why) { return IoError(path.string() + ": " + why); };
  const std::size_t end = data.find("end_header\n");
  if (data.rfind("ply\n", 0) != 0 || end == std::string::npos) throw fail("not a PLY file");
  std::istringstream hdr(data.substr(0, end));
  std::string line;
  bool binary = false;
  std::size_t n = 0, prop = 0;
  bool has_exact = false, has_element = false;
  PointsPly out;
  while (std::getline(hdr, line)) {
    std::istringstream ls(line);
    std::string w;
    ls >> w;
    if (w == "format") {
      std::string f;
      ls >> f;
      if (f == "binary_little_endian")
        binary = true;
      else if (f != "ascii")
        throw fail("unsupported PLY format '" + f + "'");
    } else if (w == "element") {
      std::string e;
      long long count = -1;
      ls >> e >> count;
      if (e != "vertex" || !ls || count < 0 || has_element)
        throw fail("expected one 'element vertex N'");
      n = static_cast<std::size_t>(count);
      has_element = true;
    } else if (w == "property") {
      std::string t, name;
      ls >> t >> name;
      if (prop == std::size(kProps) && t == "uchar" && name == "exact" && !has_exact) {
        has_exact = true;  // optional last property
        continue;
      }
      if (prop >= std::size(kProps) || has_exact || t != kProps[prop].type ||
          name != kProps[prop].name)
        throw fail("property '" + t + " " + name + "' does not match the libvox points schema");
      ++prop;
    } else if (w == "comment") {
      std::string tag, key;
      ls >> tag >> key;
      if (tag == "vox" && key == "grid") {
        std::string dims, o, origin, hh;
        ls >> dims >> o >> origin >> hh >> out.spec.h;
        if (std::sscanf(dims.c_str(), "%d,%d,%d", &out.spec.dims[0], &out.spec.dims[1],
                        &out.spec.dims[2]) != 3 ||
            std::sscanf(origin.c_str(), "%lf,%lf,%lf", &out.spec.origin.x(), &out.spec.origin.y(),
                        &out.spec.origin.z()) != 3)
          throw fail("bad 'comment vox grid' line");
      } else if (tag == "vox") {
        std::string rest;
        std::getline(ls >> std::ws, rest);
        out.comments.emplace_back(key, rest);
      }
    }
  }
  if (prop != std::size(kProps)) throw fail("missing properties of the libvox points schema");
  const char* p = data.data() + end + 11;
  const char* e = data.data() + data.size();
  const std::size_t record = kRecordBytes + (has_exact ? 1 : 0);
  // Bound n by the bytes present before allocating (an ASCII record has 15+ numbers).
  const std::size_t avail = static_cast<std::size_t>(e - p);
  if (binary ? n > avail / record : n > avail / 30 + 1)
    throw fail("truncated vertex data: the header declares " + std::to_string(n) + " points");
  if (binary && avail != n * record)
    throw fail(std::to_string(avail - n * record) + " unexpected bytes after the vertex data");
  if (has_exact) out.exact.resize(n);
  out.points.points.resize(n);
  out.points.objects.resize(n);
  out.normals.resize(n);
  out.visibility.resize(n);
  std::istringstream body(binary ? std::string() : std::string(p, e));
  for (std::size_t m = 0; m < n; ++m) {
    double x, y, z;
    int i, j, k, obj, st, bi, bj, bk, steps, ex = 0;
    float nx, ny, nz;
    if (binary) {
      x = get<double>(p), y = get<double>(p), z = get<double>(p);
      i = get<std::int32_t>(p), j = get<std::int32_t>(p), k = get<std::int32_t>(p);
      nx = get<float>(p), ny = get<float>(p), nz = get<float>(p);
      obj = get<std::int32_t>(p);
      st = get<std::uint8_t>(p);
      bi = get<std::int32_t>(p), bj = get<std::int32_t>(p), bk = get<std::int32_t>(p);
      steps = get<std::int32_t>(p);
      if (has_exact) ex = get<std::uint8_t>(p);
    } else {
      body >> x >> y >> z >> i >> j >> k >> nx >> ny >> nz >> obj >> st >> bi >> bj >> bk >> steps;
      if (has_exact) body >> ex;
      if (!body) throw fail("truncated or malformed vertex " + std::to_string(m));
    }
    if (st < 0 || st > 3) throw fail("bad state " + std::to_string(st));
    if (ex < 0 || ex > 1) throw fail("bad exact flag " + std::to_string(ex));
    if (obj < 0 || obj > 65535) throw fail("bad object id " + std::to_string(obj));
    if (has_exact) out.exact[m] = static_cast<std::uint8_t>(ex);
    out.points.points[m] = {i, j, k};
    out.points.objects[m] = static_cast<ObjectId>(obj);
    out.normals[m] = Vec3(nx, ny, nz);
    out.visibility[m] = {static_cast<PointState>(st), {bi, bj, bk}, steps};
  }
  return out;
}

}  // namespace vox
