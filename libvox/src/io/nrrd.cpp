// SPDX-License-Identifier: GPL-3.0-or-later
// NRRD (teem's "nearly raw raster data", format versions NRRD0001..NRRD0005), attached data only.
//
// Written:
//   NRRD0004
//   # libvox volume (docs/formats.md)
//   type: uint8 | uint16
//   dimension: 3
//   space dimension: 3
//   sizes: nx ny nz
//   space directions: (h,0,0) (0,h,0) (0,0,h)
//   space origin: (ox,oy,oz)          position of the first sample = centre of voxel (0,0,0)
//   kinds: domain domain domain
//   endian: little
//   encoding: raw | gzip
//   vox_labels:=object-id | class
//   <blank line>, then the samples, x fastest.
// Read: types int8..uint32/int64/uint64 (values must be 0..65535), encodings raw, gzip (gz),
// ascii (text, txt); `endian` little or big (required for multi-byte binary samples, checked
// whenever present); `spacings` or a diagonal `space directions` with one spacing for the
// three axes (libvox grids are isotropic); no detached data files, line or byte skips.
#include <algorithm>
#include <cctype>
#include <cmath>
#include <map>

#include "io/io_util.hpp"
#include "io/volume_formats.hpp"

namespace vox::detail {

namespace {

struct NrrdType {
  int bytes = 0;
  bool is_signed = false;
};

bool nrrd_type(const std::string& t, NrrdType& out) {
  static const std::map<std::string, NrrdType> types = {
      {"signed char", {1, true}},
      {"int8", {1, true}},
      {"int8_t", {1, true}},
      {"uchar", {1, false}},
      {"unsigned char", {1, false}},
      {"uint8", {1, false}},
      {"uint8_t", {1, false}},
      {"short", {2, true}},
      {"short int", {2, true}},
      {"signed short", {2, true}},
      {"signed short int", {2, true}},
      {"int16", {2, true}},
      {"int16_t", {2, true}},
      {"ushort", {2, false}},
      {"unsigned short", {2, false}},
      {"unsigned short int", {2, false}},
      {"uint16", {2, false}},
      {"uint16_t", {2, false}},
      {"int", {4, true}},
      {"signed int", {4, true}},
      {"int32", {4, true}},
      {"int32_t", {4, true}},
      {"uint", {4, false}},
      {"unsigned int", {4, false}},
      {"uint32", {4, false}},
      {"uint32_t", {4, false}},
      {"longlong", {8, true}},
      {"long long", {8, true}},
      {"int64", {8, true}},
      {"int64_t", {8, true}},
      {"ulonglong", {8, false}},
      {"unsigned long long", {8, false}},
      {"uint64", {8, false}},
      {"uint64_t", {8, false}},
  };
  const auto it = types.find(t);
  if (it == types.end()) return false;
  out = it->second;
  return true;
}

/// "(a,b,c)" -> three numbers.
bool parse_vector(std::string_view t, double v[3]) {
  if (t.size() < 2 || t.front() != '(' || t.back() != ')') return false;
  t = t.substr(1, t.size() - 2);
  for (int a = 0; a < 3; ++a) {
    const std::size_t c = a < 2 ? t.find(',') : t.size();
    if (c == std::string_view::npos) return false;
    if (!parse_double(trim(t.substr(0, c)), v[a])) return false;
    t = c < t.size() ? t.substr(c + 1) : std::string_view{};
  }
  return t.empty();
}

/// Split "(a,b,c) (d,e,f) ..." into the parenthesised groups (spaces inside allowed).
std::vector<std::string> paren_groups(std::string_view t) {
  std::vector<std::string> out;
  std::size_t p = 0;
  while (p < t.size()) {
    while (p < t.size() && (t[p] == ' ' || t[p] == '\t')) ++p;
    if (p >= t.size()) break;
    if (t[p] != '(') {  // e.g. "none"
      const std::size_t e = std::min(t.find(' ', p), t.size());
      out.emplace_back(t.substr(p, e - p));
      p = e;
      continue;
    }
    const std::size_t e = t.find(')', p);
    if (e == std::string_view::npos) {
      out.emplace_back(t.substr(p));
      break;
    }
    std::string g;
    for (std::size_t q = p; q <= e; ++q)
      if (t[q] != ' ' && t[q] != '\t') g += t[q];
    out.push_back(g);
    p = e + 1;
  }
  return out;
}

}  // namespace

std::string format_nrrd(const VoxelValues& v, bool compress, const Reporter& fail) {
  const GridSpec& s = v.spec;
  const bool wide = max_value(v) > 255;
  std::string out = "NRRD0004\n# libvox volume (docs/formats.md)\n";
  out += wide ? "type: uint16\n" : "type: uint8\n";
  out += "dimension: 3\nspace dimension: 3\nsizes: " + std::to_string(s.dims[0]) + " " +
         std::to_string(s.dims[1]) + " " + std::to_string(s.dims[2]) + "\nspace directions:";
  for (int a = 0; a < 3; ++a) {
    out += " (";
    for (int b = 0; b < 3; ++b) {
      if (b) out += ',';
      if (a == b)
        append_double(out, s.h);
      else
        out += '0';
    }
    out += ')';
  }
  out += "\nspace origin: (";
  for (int a = 0; a < 3; ++a) {
    if (a) out += ',';
    append_double(out, s.origin[a]);
  }
  out += ")\nkinds: domain domain domain\n";
  out += "endian: little\n";  // meaningful for uint16 only; written always (docs/formats.md)
  out += compress ? "encoding: gzip\n" : "encoding: raw\n";
  out += std::string("vox_labels:=") + labels_name(v.labels) + "\n\n";
  std::string bytes;
  bytes.reserve(v.values.size() * (wide ? 2 : 1));
  for (std::uint16_t x : v.values) {
    if (wide)
      put_le<std::uint16_t>(bytes, x);
    else
      bytes.push_back(static_cast<char>(x));
  }
  out += compress ? deflate_bytes(bytes, ZFormat::Gzip, fail) : bytes;
  return out;
}

VoxelValues parse_nrrd(std::string_view data, const Reporter& fail) {
  if (data.empty()) fail.io("empty file");
  if (data.substr(0, 7) != "NRRD000" || data.size() < 9 || data[7] < '1' || data[7] > '5' ||
      (data[8] != '\n' && data[8] != '\r'))
    fail.io("not a NRRD file (first line must be NRRD0001..NRRD0005)");
  std::size_t pos = data.find('\n');
  if (pos == std::string_view::npos) fail.io("truncated header");
  ++pos;
  std::map<std::string, std::string> fields;
  VoxelValues out;
  bool ended = false;
  for (int lines = 0; lines < 1024; ++lines) {
    const std::size_t nl = data.find('\n', pos);
    if (nl == std::string_view::npos) break;
    std::string_view line = data.substr(pos, nl - pos);
    pos = nl + 1;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    if (line.empty()) {
      ended = true;
      break;
    }
    if (line.front() == '#') continue;
    const std::size_t kv = line.find(":=");
    const std::size_t colon = line.find(": ");
    if (kv != std::string_view::npos && (colon == std::string_view::npos || kv < colon)) {
      const std::string key = trim(line.substr(0, kv));
      if (key == "vox_labels" && !parse_labels_name(trim(line.substr(kv + 2)), out.labels))
        fail.io("unsupported vox_labels " + printable(line.substr(kv + 2)) +
                " (expected object-id or class)");
      continue;
    }
    if (colon == std::string_view::npos || colon == 0)
      fail.io("header line " + printable(line) + " is not 'field: value'");
    const std::string key = trim(line.substr(0, colon));
    if (fields.count(key)) fail.io("duplicate field '" + key + "'");
    fields[key] = trim(line.substr(colon + 2));
  }
  if (!ended) fail.io("truncated header: no blank line before the data");
  auto get = [&](const char* key) -> const std::string& {
    const auto it = fields.find(key);
    if (it == fields.end()) fail.io(std::string("missing field '") + key + "'");
    return it->second;
  };
  for (const char* k : {"data file", "datafile"})
    if (fields.count(k)) fail.io("detached data files are not supported (use one .nrrd file)");
  for (const char* k : {"line skip", "lineskip", "byte skip", "byteskip"})
    if (fields.count(k) && fields[k] != "0") fail.io(std::string("'") + k + "' is not supported");

  NrrdType type;
  if (!nrrd_type(get("type"), type))
    fail.io("unsupported type " + printable(get("type")) + " (integer types only)");
  if (get("dimension") != "3")
    fail.io("dimension " + printable(get("dimension")) + " (a volume has dimension 3)");
  const auto sizes = split_ws(get("sizes"));
  std::array<std::int64_t, 3> dims{};
  if (sizes.size() != 3) fail.io("'sizes' must have three numbers");
  for (int a = 0; a < 3; ++a)
    if (!parse_int(sizes[a], dims[a])) fail.io("bad 'sizes' " + printable(get("sizes")));
  const std::uint64_t total = check_dims(dims, fail);
  for (int a = 0; a < 3; ++a) out.spec.dims[a] = static_cast<int>(dims[a]);

  // Spacing and origin.
  double spacing[3] = {1, 1, 1};
  bool have_spacing = false;
  if (fields.count("space directions")) {
    const auto groups = paren_groups(fields["space directions"]);
    if (groups.size() != 3) fail.io("'space directions' must have three vectors");
    for (int a = 0; a < 3; ++a) {
      double d[3];
      if (!parse_vector(groups[a], d))
        fail.io("bad 'space directions' vector " + printable(groups[a]));
      for (int b = 0; b < 3; ++b)
        if (b != a && d[b] != 0)
          fail.io("'space directions' is not diagonal (rotated grids are not supported)");
      spacing[a] = d[a];
    }
    have_spacing = true;
  } else if (fields.count("spacings")) {
    const auto sp = split_ws(fields["spacings"]);
    if (sp.size() != 3) fail.io("'spacings' must have three numbers");
    for (int a = 0; a < 3; ++a)
      if (!parse_double(sp[a], spacing[a]))
        fail.io("bad 'spacings' " + printable(fields["spacings"]));
    have_spacing = true;
  }
  for (int a = 0; a < 3; ++a)
    if (!(spacing[a] > 0)) fail.io("spacing must be positive (axis flips are not supported)");
  if (spacing[0] != spacing[1] || spacing[1] != spacing[2])
    fail.io("anisotropic spacing " + std::to_string(spacing[0]) + " " + std::to_string(spacing[1]) +
            " " + std::to_string(spacing[2]) + " (libvox grids have one voxel size)");
  out.spec.h = spacing[0];
  if (!have_spacing) out.notes.push_back("NRRD without spacing: voxel size 1");
  if (fields.count("space origin")) {
    double o[3];
    const auto groups = paren_groups(fields["space origin"]);
    if (groups.size() != 1 || !parse_vector(groups[0], o))
      fail.io("bad 'space origin' " + printable(fields["space origin"]));
    out.spec.origin = Vec3(o[0], o[1], o[2]);
  }

  const std::string& enc = get("encoding");
  // `endian` is required for multi-byte binary samples; when present it must be valid.
  bool big = false;
  const bool binary_multibyte = type.bytes > 1 && enc != "ascii" && enc != "text" && enc != "txt";
  if (binary_multibyte || fields.count("endian")) {
    const std::string& e = get("endian");
    if (e == "big")
      big = true;
    else if (e != "little")
      fail.io("bad endian " + printable(e) + " (little or big)");
  }
  const std::string_view payload = data.substr(pos);
  auto store = [&](std::uint64_t n, long double v) {
    if (v < 0 || v > 65535)
      fail.io("value " + std::to_string(static_cast<long long>(v)) + " at voxel " +
              std::to_string(n) + " outside 0..65535");
    out.values[n] = static_cast<std::uint16_t>(v);
  };
  if (enc == "ascii" || enc == "text" || enc == "txt") {
    if (payload.size() < 2 * total - 1)
      fail.io("truncated data: " + std::to_string(payload.size()) + " bytes cannot hold " +
              std::to_string(total) + " ascii samples");
    out.values.resize(total);
    std::uint64_t n = 0;
    std::size_t p = 0;
    while (true) {
      while (p < payload.size() && std::isspace(static_cast<unsigned char>(payload[p]))) ++p;
      if (p >= payload.size()) break;
      const std::size_t b = p;
      while (p < payload.size() && !std::isspace(static_cast<unsigned char>(payload[p]))) ++p;
      std::int64_t x = 0;
      if (!parse_int(payload.substr(b, p - b), x))
        fail.io("bad ascii sample " + printable(payload.substr(b, p - b)));
      if (n >= total) fail.io("more ascii samples than the " + std::to_string(total) + " declared");
      store(n++, static_cast<long double>(x));
    }
    if (n != total)
      fail.io("truncated data: " + std::to_string(n) + " of " + std::to_string(total) + " samples");
    return out;
  }
  const std::uint64_t nbytes = total * static_cast<std::uint64_t>(type.bytes);
  std::vector<unsigned char> raw;
  const unsigned char* bytes = nullptr;
  if (enc == "raw") {
    if (payload.size() < nbytes)
      fail.io("truncated data: " + std::to_string(payload.size()) + " of " +
              std::to_string(nbytes) + " bytes");
    if (payload.size() > nbytes)
      fail.io(std::to_string(payload.size() - nbytes) + " unexpected bytes after the data");
    bytes = reinterpret_cast<const unsigned char*>(payload.data());
  } else if (enc == "gzip" || enc == "gz") {
    if (payload.empty()) fail.io("truncated data: no compressed samples");
    if (nbytes > max_inflated(payload.size()))
      fail.io("truncated compressed data: " + std::to_string(payload.size()) +
              " bytes cannot hold " + std::to_string(nbytes));
    raw.resize(nbytes);
    inflate_exact(payload, raw.data(), raw.size(), ZFormat::Gzip, fail);
    bytes = raw.data();
  } else {
    fail.io("unsupported encoding " + printable(enc) + " (raw, gzip or ascii)");
  }
  out.values.resize(total);
  for (std::uint64_t n = 0; n < total; ++n) {
    const std::uint64_t u = get_uint(bytes + n * type.bytes, type.bytes, big);
    long double v = static_cast<long double>(u);
    if (type.is_signed && type.bytes < 8 && (u >> (8 * type.bytes - 1))) v = -1;  // negative
    if (type.is_signed && type.bytes == 8 && (u >> 63)) v = -1;
    store(n, v);
  }
  return out;
}

}  // namespace vox::detail
