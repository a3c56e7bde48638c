// SPDX-License-Identifier: GPL-3.0-or-later
// The boundary faces of the cube model as a quad mesh, and its OFF / OBJ+MTL / PLY writers.
#include "vox/io/voxel_mesh.hpp"

#include <algorithm>
#include <cctype>
#include <cstring>
#include <map>
#include <unordered_map>

#include "detail/reporter.hpp"
#include "io/io_util.hpp"
#include "vox/core/file.hpp"

namespace vox {
namespace fs = std::filesystem;

namespace {

struct CornerKey {
  std::uint64_t corner;
  ObjectId object;
  bool operator==(const CornerKey&) const = default;
};
struct CornerHash {
  std::size_t operator()(const CornerKey& k) const {
    return std::hash<std::uint64_t>()(k.corner * 0x9E3779B97F4A7C15ull ^ k.object);
  }
};

// Face directions: +x −x +y −y +z −z.
constexpr Coord kDir[6] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};

}  // namespace

VoxelMesh boundary_mesh(const Scene& scene, ObjectId only) {
  const GridSpec& g = scene.spec();
  VoxelMesh m;
  std::unordered_map<CornerKey, int, CornerHash> index;
  const std::uint64_t cx = static_cast<std::uint64_t>(g.dims[0]) + 1,
                      cy = static_cast<std::uint64_t>(g.dims[1]) + 1;
  auto vertex = [&](ObjectId obj, int x, int y, int z) {  // corner (x,y,z) at voxel − ½
    const CornerKey key{static_cast<std::uint64_t>(x) + cx * (static_cast<std::uint64_t>(y) +
                                                              cy * static_cast<std::uint64_t>(z)),
                        obj};
    const auto [it, fresh] = index.try_emplace(key, static_cast<int>(m.vertices.size()));
    if (fresh) m.vertices.push_back(g.world(Vec3(x - 0.5, y - 0.5, z - 0.5)));
    return it->second;
  };
  const auto& ids = scene.ids;
  for (int k = 0; k < g.dims[2]; ++k)
    for (int j = 0; j < g.dims[1]; ++j)
      for (int i = 0; i < g.dims[0]; ++i) {
        const Coord c{i, j, k};
        const ObjectId id = ids.at(c);
        if (id == 0 || (only && id != only)) continue;
        for (int d = 0; d < 6; ++d) {
          if (ids.get(c + kDir[d], 0) == id) continue;
          const int a = d / 2;  // axis
          const int u = (a + 1) % 3, v = (a + 2) % 3;
          // Corner offsets (0/1 per axis) of the face square; the face lies at +½ (positive
          // direction) or −½ along a.
          int base[3] = {i, j, k};
          if (d % 2 == 0) base[a] += 1;
          std::array<std::array<int, 3>, 4> q;
          const int du[4] = {0, 1, 1, 0}, dv[4] = {0, 0, 1, 1};
          for (int n = 0; n < 4; ++n) {
            q[n] = {base[0], base[1], base[2]};
            q[n][u] += du[n];
            q[n][v] += dv[n];
          }
          // (e_u, e_v) counter-clockwise has normal e_a: keep for +, reverse for −.
          if (d % 2 == 1) std::swap(q[1], q[3]);
          std::array<int, 4> f;
          for (int n = 0; n < 4; ++n) f[n] = vertex(id, q[n][0], q[n][1], q[n][2]);
          m.quads.push_back(f);
          m.face_object.push_back(id);
          m.face_voxel.push_back(g.linear(c));
          m.face_direction.push_back(static_cast<std::uint8_t>(d));
        }
      }
  return m;
}

TriangleMesh to_triangle_mesh(const VoxelMesh& mesh) {
  TriangleMesh t;
  t.V.resize(static_cast<Eigen::Index>(mesh.vertices.size()), 3);
  for (std::size_t n = 0; n < mesh.vertices.size(); ++n)
    t.V.row(static_cast<Eigen::Index>(n)) = mesh.vertices[n].transpose();
  t.F.resize(static_cast<Eigen::Index>(2 * mesh.quads.size()), 3);
  for (std::size_t n = 0; n < mesh.quads.size(); ++n) {
    const auto& q = mesh.quads[n];
    t.F.row(static_cast<Eigen::Index>(2 * n)) << q[0], q[1], q[2];
    t.F.row(static_cast<Eigen::Index>(2 * n + 1)) << q[0], q[2], q[3];
  }
  return t;
}

Rgb mesh_state_colour(int state) {
  switch (state) {
    case 0:
      return {150, 150, 150};  // back-facing
    case 1:
      return {40, 60, 160};  // occluded by an inside point
    case 2:
      return {235, 140, 30};  // occluded by a surface point
    case 3:
      return {60, 180, 75};  // visible
    default:
      return {255, 0, 255};
  }
}

Rgb mesh_object_colour(ObjectId id) {
  static constexpr Rgb kPalette[] = {
      {31, 119, 180}, {255, 127, 14},  {44, 160, 44},   {214, 39, 40},  {148, 103, 189},
      {140, 86, 75},  {227, 119, 194}, {127, 127, 127}, {188, 189, 34}, {23, 190, 207}};
  return id == 0 ? Rgb{0, 0, 0} : kPalette[(id - 1) % 10];
}

void write_voxel_mesh(const fs::path& path, const VoxelMesh& m, const VoxelMeshWriteOptions& o) {
  const detail::Reporter fail{path};
  const bool colours = !o.face_colours.empty();
  if (colours && o.face_colours.size() != m.quads.size())
    fail.input("face colours and faces differ in number");
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return std::tolower(c); });
  auto num = [](std::string& s, double x) { detail::append_double(s, x); };
  std::string out;
  if (ext == ".off") {
    out = "OFF\n";
    for (const auto& [k, v] : o.comments) out += "# " + k + " " + v + "\n";
    out += std::to_string(m.vertices.size()) + " " + std::to_string(m.quads.size()) + " 0\n";
    for (const Vec3& p : m.vertices) {
      num(out, p.x()), out += ' ', num(out, p.y()), out += ' ', num(out, p.z()), out += '\n';
    }
    for (std::size_t f = 0; f < m.quads.size(); ++f) {
      out += "4";
      for (int v : m.quads[f]) out += ' ', out += std::to_string(v);
      if (colours)
        for (auto c : o.face_colours[f]) out += ' ', out += std::to_string(int(c));
      out += '\n';
    }
  } else if (ext == ".obj") {
    std::string mtl;
    std::map<Rgb, std::string> material;
    if (colours) {
      for (std::size_t f = 0; f < m.quads.size(); ++f) {
        const Rgb& c = o.face_colours[f];
        if (material.count(c)) continue;
        std::string name = "c" + std::to_string(int(c[0])) + "_" + std::to_string(int(c[1])) + "_" +
                           std::to_string(int(c[2]));
        material[c] = name;
      }
      mtl = "# libvox face materials\n";
      for (const auto& [c, name] : material) {
        mtl += "newmtl " + name + "\nKd";
        for (auto x : c) {
          mtl += ' ';
          num(mtl, x / 255.0);
        }
        mtl += "\nKa 0 0 0\nKs 0 0 0\nd 1\nillum 1\n";
      }
    }
    for (const auto& [k, v] : o.comments) out += "# " + k + " " + v + "\n";
    fs::path mtl_path = path;
    mtl_path.replace_extension(".mtl");
    if (colours) out += "mtllib " + mtl_path.filename().string() + "\n";
    for (const Vec3& p : m.vertices) {
      out += "v ", num(out, p.x()), out += ' ', num(out, p.y()), out += ' ', num(out, p.z());
      out += '\n';
    }
    const Rgb* current = nullptr;
    for (std::size_t f = 0; f < m.quads.size(); ++f) {
      if (colours && (!current || *current != o.face_colours[f])) {
        current = &o.face_colours[f];
        out += "usemtl " + material[*current] + "\n";
      }
      out += "f";
      for (int v : m.quads[f]) out += ' ', out += std::to_string(v + 1);
      out += '\n';
    }
    if (colours) write_file_atomic(mtl_path, mtl);
  } else if (ext == ".ply") {
    out = std::string("ply\nformat ") + (o.binary ? "binary_little_endian" : "ascii") +
          " 1.0\ncomment written by libvox: boundary faces of the voxel objects\n";
    for (const auto& [k, v] : o.comments) out += "comment vox " + k + " " + v + "\n";
    out += "element vertex " + std::to_string(m.vertices.size()) +
           "\nproperty double x\nproperty double y\nproperty double z\nelement face " +
           std::to_string(m.quads.size()) + "\nproperty list uchar int vertex_indices\n";
    out += "property int object\n";
    if (colours) out += "property uchar red\nproperty uchar green\nproperty uchar blue\n";
    out += "end_header\n";
    for (const Vec3& p : m.vertices) {
      if (o.binary) {
        for (int a = 0; a < 3; ++a) {
          const double x = p[a];
          char b[8];
          std::memcpy(b, &x, 8);
          out.append(b, 8);
        }
      } else {
        num(out, p.x()), out += ' ', num(out, p.y()), out += ' ', num(out, p.z()), out += '\n';
      }
    }
    for (std::size_t f = 0; f < m.quads.size(); ++f) {
      if (o.binary) {
        out.push_back(4);
        for (int v : m.quads[f]) detail::put_le<std::uint32_t>(out, static_cast<std::uint32_t>(v));
        detail::put_le<std::uint32_t>(out, m.face_object[f]);
        if (colours)
          for (auto c : o.face_colours[f]) out.push_back(static_cast<char>(c));
      } else {
        out += "4";
        for (int v : m.quads[f]) out += ' ', out += std::to_string(v);
        out += ' ', out += std::to_string(m.face_object[f]);
        if (colours)
          for (auto c : o.face_colours[f]) out += ' ', out += std::to_string(int(c));
        out += '\n';
      }
    }
  } else {
    fail.input("unknown mesh extension '" + path.extension().string() + "' (.off, .obj, .ply)");
  }
  write_file_atomic(path, out);
}

}  // namespace vox
