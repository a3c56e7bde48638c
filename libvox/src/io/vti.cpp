// SPDX-License-Identifier: GPL-3.0-or-later
// VTK XML ImageData (.vti), the format ParaView opens directly.
//
// Written: version 1.0, LittleEndian, header_type UInt64, one Piece, voxels as cells:
//   WholeExtent="0 nx 0 ny 0 nz", Origin = corner of voxel (0,0,0) = origin − h/2, Spacing h,
//   CellData arrays `object` (UInt8/UInt16, ids) and optionally `label` (UInt8: 0 empty,
//   1 surface, 2 inside), raw appended data.
// Read: CellData or PointData (point samples are voxel centres), formats ascii, binary
// (base64) and appended (raw or base64), compressor absent or vtkZLibDataCompressor, header
// UInt32 or UInt64, Little or BigEndian, integer or integral float arrays of one component,
// Direction absent or identity, one Piece covering WholeExtent.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <map>

#include "io/io_util.hpp"
#include "io/volume_formats.hpp"

namespace vox::detail {

namespace {

struct Tag {
  std::string name;
  std::map<std::string, std::string> attrs;
  bool closing = false, self_closing = false;
  std::size_t end = 0;  ///< position after '>'
};

/// Parse the tag starting at data[p] == '<'.
Tag parse_tag(std::string_view data, std::size_t p, const Reporter& fail) {
  Tag t;
  std::size_t q = p + 1;
  if (q < data.size() && data[q] == '/') {
    t.closing = true;
    ++q;
  }
  auto is_name = [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == ':' ||
           c == '.';
  };
  const std::size_t nb = q;
  while (q < data.size() && is_name(data[q])) ++q;
  t.name = std::string(data.substr(nb, q - nb));
  if (t.name.empty()) fail.io("malformed XML tag at byte " + std::to_string(p));
  while (true) {
    while (q < data.size() && std::isspace(static_cast<unsigned char>(data[q]))) ++q;
    if (q >= data.size()) fail.io("truncated XML: tag <" + t.name + "> not closed");
    if (data[q] == '>') {
      t.end = q + 1;
      return t;
    }
    if (data[q] == '/' && q + 1 < data.size() && data[q + 1] == '>') {
      t.self_closing = true;
      t.end = q + 2;
      return t;
    }
    const std::size_t ab = q;
    while (q < data.size() && is_name(data[q])) ++q;
    const std::string key(data.substr(ab, q - ab));
    while (q < data.size() && std::isspace(static_cast<unsigned char>(data[q]))) ++q;
    if (key.empty() || q >= data.size() || data[q] != '=')
      fail.io("malformed attribute in XML tag <" + t.name + ">");
    ++q;
    while (q < data.size() && std::isspace(static_cast<unsigned char>(data[q]))) ++q;
    if (q >= data.size() || (data[q] != '"' && data[q] != '\''))
      fail.io("malformed attribute value in XML tag <" + t.name + ">");
    const char quote = data[q++];
    const std::size_t ve = data.find(quote, q);
    if (ve == std::string_view::npos) fail.io("truncated XML: unterminated attribute value");
    if (t.attrs.count(key)) fail.io("duplicate attribute '" + key + "' in <" + t.name + ">");
    t.attrs[key] = std::string(data.substr(q, ve - q));
    q = ve + 1;
  }
}

int b64_value(char c) {
  if (c >= 'A' && c <= 'Z') return c - 'A';
  if (c >= 'a' && c <= 'z') return c - 'a' + 26;
  if (c >= '0' && c <= '9') return c - '0' + 52;
  if (c == '+') return 62;
  if (c == '/') return 63;
  return -1;
}

/// Base64 reader over text; '=' padding may end a quad in the middle (VTK writes header and
/// compressed data as separate base64 streams). Whitespace is skipped.
class Base64Reader {
 public:
  Base64Reader(std::string_view text, const Reporter& fail) : m_text(text), m_fail(fail) {}
  /// Append exactly n decoded bytes to out.
  void read(std::uint64_t n, std::string& out) {
    while (n > 0) {
      if (m_have == m_len) next_quad();
      const std::size_t take = std::min<std::uint64_t>(n, m_len - m_have);
      out.append(reinterpret_cast<const char*>(m_buf + m_have), take);
      m_have += take;
      n -= take;
    }
  }
  /// True if only whitespace or padding is left.
  bool at_end() const {
    if (m_have != m_len) return false;
    for (std::size_t p = m_pos; p < m_text.size(); ++p)
      if (!std::isspace(static_cast<unsigned char>(m_text[p]))) return false;
    return true;
  }

 private:
  void next_quad() {
    int v[4];
    int got = 0, pad = 0;
    while (got < 4) {
      if (m_pos >= m_text.size()) m_fail.io("truncated base64 data");
      const char c = m_text[m_pos++];
      if (std::isspace(static_cast<unsigned char>(c))) continue;
      if (c == '=') {
        if (got < 2) m_fail.io("bad base64 padding");
        v[got++] = 0;
        ++pad;
        continue;
      }
      const int x = b64_value(c);
      if (x < 0 || pad) m_fail.io("bad base64 character " + printable(std::string(1, c)));
      v[got++] = x;
    }
    const std::uint32_t w =
        (static_cast<std::uint32_t>(v[0]) << 18) | (static_cast<std::uint32_t>(v[1]) << 12) |
        (static_cast<std::uint32_t>(v[2]) << 6) | static_cast<std::uint32_t>(v[3]);
    m_buf[0] = static_cast<unsigned char>(w >> 16);
    m_buf[1] = static_cast<unsigned char>(w >> 8);
    m_buf[2] = static_cast<unsigned char>(w);
    m_len = static_cast<std::size_t>(3 - pad);
    m_have = 0;
  }
  std::string_view m_text;
  const Reporter& m_fail;
  std::size_t m_pos = 0, m_have = 0, m_len = 0;
  unsigned char m_buf[3] = {0, 0, 0};
};

/// Byte source of one array: raw bytes from an offset or base64 text.
class Source {
 public:
  Source(std::string_view raw, std::size_t pos, const Reporter& fail)
      : m_raw(raw), m_pos(pos), m_fail(fail) {}
  Source(Base64Reader* b64, const Reporter& fail) : m_b64(b64), m_fail(fail) {}
  std::string read(std::uint64_t n) {
    std::string out;
    if (m_b64) {
      if (n > (std::uint64_t{1} << 36)) m_fail.io("absurd array size");
      m_b64->read(n, out);
      return out;
    }
    if (m_pos > m_raw.size() || n > m_raw.size() - m_pos)
      m_fail.io("truncated appended data: array needs " + std::to_string(n) + " bytes at offset " +
                std::to_string(m_pos) + ", the file has " +
                std::to_string(m_raw.size() > m_pos ? m_raw.size() - m_pos : 0));
    out.assign(m_raw.substr(m_pos, n));
    m_pos += n;
    return out;
  }
  /// Bytes left (raw only; base64: unknown, returns max).
  std::uint64_t left() const {
    if (m_b64) return ~std::uint64_t{0};
    return m_pos <= m_raw.size() ? m_raw.size() - m_pos : 0;
  }

 private:
  std::string_view m_raw;
  std::size_t m_pos = 0;
  Base64Reader* m_b64 = nullptr;
  const Reporter& m_fail;
};

struct VtkType {
  int bytes = 0;
  bool is_signed = false, is_float = false;
};

bool vtk_type(const std::string& t, VtkType& out) {
  static const std::map<std::string, VtkType> types = {
      {"Int8", {1, true, false}},    {"UInt8", {1, false, false}},  {"Int16", {2, true, false}},
      {"UInt16", {2, false, false}}, {"Int32", {4, true, false}},   {"UInt32", {4, false, false}},
      {"Int64", {8, true, false}},   {"UInt64", {8, false, false}}, {"Float32", {4, true, true}},
      {"Float64", {8, true, true}},  {"Char", {1, true, false}},    {"UChar", {1, false, false}},
  };
  const auto it = types.find(t);
  if (it == types.end()) return false;
  out = it->second;
  return true;
}

struct ArrayDesc {
  std::map<std::string, std::string> attrs;
  std::string_view inline_text;
  bool point_data = false;
};

/// Decode the sample at p as a value 0..65535 (fails otherwise).
std::uint16_t sample(const unsigned char* p, const VtkType& t, bool big, std::uint64_t n,
                     const std::string& name, const Reporter& fail) {
  const std::uint64_t u = get_uint(p, static_cast<std::size_t>(t.bytes), big);
  double v = 0;
  if (t.is_float) {
    if (t.bytes == 4) {
      const std::uint32_t w = static_cast<std::uint32_t>(u);
      float f;
      std::memcpy(&f, &w, 4);
      v = f;
    } else {
      std::memcpy(&v, &u, 8);
    }
  } else if (t.is_signed && (u >> (8 * t.bytes - 1))) {
    v = -1;
  } else {
    v = static_cast<double>(u);
  }
  if (!(v >= 0 && v <= 65535) || v != std::floor(v))
    fail.io("array '" + name + "' value at voxel " + std::to_string(n) +
            " is not an integer in 0..65535");
  return static_cast<std::uint16_t>(v);
}

}  // namespace

std::string format_vti(const VoxelValues& v, const Reporter& fail) {
  const GridSpec& s = v.spec;
  const bool wide = max_value(v) > 255;
  const bool with_object = v.labels == VolumeLabels::ObjectId;
  std::string origin;
  for (int a = 0; a < 3; ++a) {
    bool exact = false;
    if (a) origin += ' ';
    append_double(origin, solve_sum(s.origin[a], s.h * 0.5, exact));
  }
  std::string hs;
  append_double(hs, s.h);
  const std::string ext = "0 " + std::to_string(s.dims[0]) + " 0 " + std::to_string(s.dims[1]) +
                          " 0 " + std::to_string(s.dims[2]);
  const std::uint64_t n = s.size();
  std::string out =
      "<?xml version=\"1.0\"?>\n"
      "<!-- libvox volume: one cell per voxel (docs/formats.md) -->\n"
      "<VTKFile type=\"ImageData\" version=\"1.0\" byte_order=\"LittleEndian\" "
      "header_type=\"UInt64\">\n"
      "  <ImageData WholeExtent=\"" +
      ext + "\" Origin=\"" + origin + "\" Spacing=\"" + hs + " " + hs + " " + hs +
      "\">\n    <Piece Extent=\"" + ext + "\">\n      <CellData Scalars=\"" +
      (with_object ? "object" : "label") + "\">\n";
  std::string appended;
  if (with_object) {
    out += std::string("        <DataArray type=\"") + (wide ? "UInt16" : "UInt8") +
           "\" Name=\"object\" NumberOfComponents=\"1\" format=\"appended\" offset=\"0\"/>\n";
    put_le<std::uint64_t>(appended, n * (wide ? 2 : 1));
    for (std::uint16_t x : v.values) {
      if (wide)
        put_le<std::uint16_t>(appended, x);
      else
        appended.push_back(static_cast<char>(x));
    }
  }
  if (v.classes || !with_object) {
    out +=
        "        <DataArray type=\"UInt8\" Name=\"label\" NumberOfComponents=\"1\" "
        "format=\"appended\" offset=\"" +
        std::to_string(appended.size()) + "\"/>\n";
    put_le<std::uint64_t>(appended, n);
    if (with_object)
      appended.append(reinterpret_cast<const char*>(v.classes->data()), v.classes->size());
    else
      for (std::uint16_t x : v.values) appended.push_back(static_cast<char>(x));
  }
  (void)fail;
  out += "      </CellData>\n    </Piece>\n  </ImageData>\n  <AppendedData encoding=\"raw\">\n   _";
  out += appended;
  out += "\n  </AppendedData>\n</VTKFile>\n";
  return out;
}

VoxelValues parse_vti(std::string_view data, const Reporter& fail) {
  if (data.empty()) fail.io("empty file");
  std::map<std::string, std::string> file_attrs, image_attrs, piece_attrs;
  std::vector<ArrayDesc> arrays;
  std::vector<std::string> stack;
  bool seen_vtk = false, in_cell = false, in_point = false, seen_piece = false;
  std::size_t appended_base = std::string_view::npos, appended_end = 0;
  bool closed_vtk = false;
  std::string appended_encoding;
  std::size_t p = 0;
  int tags = 0;
  while (p < data.size()) {
    const std::size_t lt = data.find('<', p);
    if (lt == std::string_view::npos) break;
    if (++tags > 100000) fail.io("too many XML tags");
    if (data.substr(lt, 4) == "<!--") {
      const std::size_t e = data.find("-->", lt + 4);
      if (e == std::string_view::npos) fail.io("truncated XML comment");
      p = e + 3;
      continue;
    }
    if (data.substr(lt, 2) == "<?") {
      const std::size_t e = data.find("?>", lt + 2);
      if (e == std::string_view::npos) fail.io("truncated XML declaration");
      p = e + 2;
      continue;
    }
    if (data.substr(lt, 2) == "<!") fail.io("DOCTYPE/CDATA sections are not supported");
    Tag t = parse_tag(data, lt, fail);
    p = t.end;
    if (t.closing) {
      if (stack.empty() || stack.back() != t.name)
        fail.io("malformed XML: unexpected </" + t.name + ">");
      stack.pop_back();
      if (t.name == "VTKFile") closed_vtk = true;
      if (t.name == "CellData") in_cell = false;
      if (t.name == "PointData") in_point = false;
      continue;
    }
    if (stack.size() > 16) fail.io("XML nested too deeply");
    if (t.name == "VTKFile") {
      if (seen_vtk) fail.io("two VTKFile elements");
      seen_vtk = true;
      file_attrs = t.attrs;
    } else if (t.name == "ImageData") {
      if (!image_attrs.empty()) fail.io("two ImageData elements");
      image_attrs = t.attrs;
      if (image_attrs.empty()) image_attrs["?"] = "";
    } else if (t.name == "Piece") {
      if (seen_piece) fail.io("more than one Piece (multi-piece files are not supported)");
      seen_piece = true;
      piece_attrs = t.attrs;
    } else if (t.name == "CellData") {
      in_cell = true;
    } else if (t.name == "PointData") {
      in_point = true;
    } else if (t.name == "DataArray" && (in_cell || in_point)) {
      ArrayDesc a;
      a.attrs = t.attrs;
      a.point_data = in_point;
      if (!t.self_closing) {
        const std::size_t e = data.find("</DataArray>", p);
        if (e == std::string_view::npos) fail.io("truncated XML: DataArray not closed");
        a.inline_text = data.substr(p, e - p);
        p = e + 12;
        t.self_closing = true;
      }
      arrays.push_back(std::move(a));
    } else if (t.name == "AppendedData") {
      appended_encoding = t.attrs.count("encoding") ? t.attrs["encoding"] : "raw";
      const std::size_t u = data.find('_', p);
      if (u == std::string_view::npos) fail.io("AppendedData without its '_' marker");
      for (std::size_t q = p; q < u; ++q)
        if (!std::isspace(static_cast<unsigned char>(data[q])))
          fail.io("unexpected text before the AppendedData '_' marker");
      appended_base = u + 1;
      // The binary part ends at the last "</AppendedData>", followed by "</VTKFile>" only.
      appended_end = data.rfind("</AppendedData>");
      if (appended_end == std::string_view::npos || appended_end < appended_base)
        fail.io("truncated: no </AppendedData> after the appended data");
      std::string_view tail = data.substr(appended_end + 15);
      while (!tail.empty() && std::isspace(static_cast<unsigned char>(tail.front())))
        tail.remove_prefix(1);
      while (!tail.empty() && std::isspace(static_cast<unsigned char>(tail.back())))
        tail.remove_suffix(1);
      if (tail != "</VTKFile>") fail.io("truncated: the file does not end with </VTKFile>");
      closed_vtk = true;
      break;  // the rest is binary
    }
    if (!t.self_closing) stack.push_back(t.name);
  }
  if (!seen_vtk) fail.io("not a VTK XML file (no VTKFile element)");
  if (!closed_vtk) fail.io("truncated XML: no </VTKFile>");
  if (file_attrs["type"] != "ImageData")
    fail.io("VTK file of type " + printable(file_attrs["type"]) + " (expected ImageData)");
  if (image_attrs.empty()) fail.io("no ImageData element");
  const bool big = file_attrs.count("byte_order") && file_attrs["byte_order"] == "BigEndian";
  if (file_attrs.count("byte_order") && !big && file_attrs["byte_order"] != "LittleEndian")
    fail.io("bad byte_order " + printable(file_attrs["byte_order"]));
  std::size_t header_bytes = 4;
  if (file_attrs.count("header_type")) {
    if (file_attrs["header_type"] == "UInt64")
      header_bytes = 8;
    else if (file_attrs["header_type"] != "UInt32")
      fail.io("bad header_type " + printable(file_attrs["header_type"]));
  }
  bool zlib = false;
  if (file_attrs.count("compressor") && !file_attrs["compressor"].empty()) {
    if (file_attrs["compressor"] != "vtkZLibDataCompressor")
      fail.io("unsupported compressor " + printable(file_attrs["compressor"]) +
              " (only vtkZLibDataCompressor)");
    zlib = true;
  }

  auto numbers = [&](const std::string& text, std::size_t count, const char* what) {
    const auto w = split_ws(text);
    if (w.size() != count) fail.io(std::string("bad ") + what + " " + printable(text));
    return w;
  };
  const auto we = numbers(image_attrs["WholeExtent"], 6, "WholeExtent");
  std::array<std::int64_t, 6> ext{};
  for (int a = 0; a < 6; ++a)
    if (!parse_int(we[a], ext[a]) || ext[a] < -(std::int64_t{1} << 31) ||
        ext[a] > (std::int64_t{1} << 31))
      fail.io("bad WholeExtent " + printable(image_attrs["WholeExtent"]));
  if (seen_piece && piece_attrs.count("Extent") &&
      split_ws(piece_attrs["Extent"]) != split_ws(image_attrs["WholeExtent"]))
    fail.io("Piece Extent differs from WholeExtent (partial pieces are not supported)");
  double origin[3] = {0, 0, 0}, spacing[3] = {1, 1, 1};
  if (image_attrs.count("Origin")) {
    const auto o = numbers(image_attrs["Origin"], 3, "Origin");
    for (int a = 0; a < 3; ++a)
      if (!parse_double(o[a], origin[a])) fail.io("bad Origin " + printable(image_attrs["Origin"]));
  }
  if (image_attrs.count("Spacing")) {
    const auto s = numbers(image_attrs["Spacing"], 3, "Spacing");
    for (int a = 0; a < 3; ++a)
      if (!parse_double(s[a], spacing[a]) || !(spacing[a] > 0))
        fail.io("bad Spacing " + printable(image_attrs["Spacing"]));
  }
  if (spacing[0] != spacing[1] || spacing[1] != spacing[2])
    fail.io("anisotropic Spacing " + printable(image_attrs["Spacing"]) +
            " (libvox grids have one voxel size)");
  if (image_attrs.count("Direction")) {
    const auto d = numbers(image_attrs["Direction"], 9, "Direction");
    for (int a = 0; a < 9; ++a) {
      double x = 0;
      if (!parse_double(d[a], x) || x != (a % 4 == 0 ? 1.0 : 0.0))
        fail.io("Direction is not the identity (rotated grids are not supported)");
    }
  }

  // Pick the arrays: cell data first.
  bool cells =
      std::any_of(arrays.begin(), arrays.end(), [](const ArrayDesc& a) { return !a.point_data; });
  std::vector<const ArrayDesc*> chosen;
  for (const auto& a : arrays)
    if (a.point_data != cells) chosen.push_back(&a);
  if (chosen.empty()) fail.io("no CellData or PointData array");
  const ArrayDesc *object = nullptr, *label = nullptr;
  for (const auto* a : chosen) {
    const auto it = a->attrs.find("Name");
    const std::string name = it == a->attrs.end() ? "" : it->second;
    if (name == "object" && !object) object = a;
    if (name == "label" && !label) label = a;
  }
  VoxelValues out;
  if (!object && !label) {
    object = chosen.front();
    const auto it = object->attrs.find("Name");
    out.notes.push_back("array '" + (it == object->attrs.end() ? std::string() : it->second) +
                        "' read as object ids");
  }
  std::array<std::int64_t, 3> dims{};
  for (int a = 0; a < 3; ++a) dims[a] = ext[2 * a + 1] - ext[2 * a] + (cells ? 0 : 1);
  const std::uint64_t total = check_dims(dims, fail);
  GridSpec& spec = out.spec;
  spec.h = spacing[0];
  for (int a = 0; a < 3; ++a) {
    spec.dims[a] = static_cast<int>(dims[a]);
    spec.origin[a] = origin[a] + spec.h * (static_cast<double>(ext[2 * a]) + (cells ? 0.5 : 0.0));
  }
  if (!spec.origin.allFinite()) fail.io("origin is not finite");

  auto decode = [&](const ArrayDesc& a) {
    auto attr = [&](const char* k) {
      const auto it = a.attrs.find(k);
      return it == a.attrs.end() ? std::string() : it->second;
    };
    const std::string name = attr("Name");
    VtkType type;
    if (!vtk_type(attr("type"), type))
      fail.io("array '" + name + "' has unsupported type " + printable(attr("type")));
    const std::string nc = attr("NumberOfComponents");
    if (!nc.empty() && nc != "1") fail.io("array '" + name + "' has more than one component");
    const std::string format = attr("format");
    std::vector<std::uint16_t> vals;
    if (format == "ascii") {
      const auto w = split_ws(a.inline_text);
      if (w.size() != total)
        fail.io("array '" + name + "' has " + std::to_string(w.size()) + " values, expected " +
                std::to_string(total));
      vals.resize(total);
      for (std::uint64_t n = 0; n < total; ++n) {
        double x = 0;
        if (!parse_double(w[n], x) || x < 0 || x > 65535 || x != std::floor(x))
          fail.io("array '" + name + "' value " + printable(w[n]) +
                  " is not an integer in 0..65535");
        vals[n] = static_cast<std::uint16_t>(x);
      }
      return vals;
    }
    std::optional<Base64Reader> b64;
    std::optional<Source> src;
    std::uint64_t bound = 0;  // most bytes the source can yield
    if (format == "binary") {
      bound = a.inline_text.size() / 4 * 3 + 3;
      b64.emplace(a.inline_text, fail);
      src.emplace(&*b64, fail);
    } else if (format == "appended") {
      if (appended_base == std::string_view::npos) fail.io("appended array but no AppendedData");
      std::int64_t off = 0;
      if (!parse_int(attr("offset"), off) || off < 0)
        fail.io("array '" + name + "' has a bad offset " + printable(attr("offset")));
      const std::string_view rest = data.substr(appended_base, appended_end - appended_base);
      if (static_cast<std::uint64_t>(off) > rest.size())
        fail.io("array '" + name + "' offset beyond the end of the file");
      bound = rest.size() - static_cast<std::size_t>(off);
      if (appended_encoding == "base64") {
        bound = bound / 4 * 3 + 3;
        b64.emplace(rest.substr(static_cast<std::size_t>(off)), fail);
        src.emplace(&*b64, fail);
      } else if (appended_encoding == "raw") {
        src.emplace(rest, static_cast<std::size_t>(off), fail);
      } else {
        fail.io("unsupported AppendedData encoding " + printable(appended_encoding));
      }
    } else {
      fail.io("array '" + name + "' has unsupported format " + printable(format));
    }
    const std::uint64_t want = total * static_cast<std::uint64_t>(type.bytes);
    if (want > (zlib ? max_inflated(bound) : bound))
      fail.io("truncated data: array '" + name + "' needs " + std::to_string(want) +
              " bytes, the file holds at most " +
              std::to_string(zlib ? max_inflated(bound) : bound));
    auto header_value = [&](const std::string& h, std::size_t i) {
      return get_uint(reinterpret_cast<const unsigned char*>(h.data()) + i * header_bytes,
                      header_bytes, big);
    };
    std::string bytes;
    if (!zlib) {
      const std::uint64_t len = header_value(src->read(header_bytes), 0);
      if (len != want)
        fail.io("array '" + name + "' holds " + std::to_string(len) + " bytes, the extent needs " +
                std::to_string(want));
      if (len > src->left()) fail.io("truncated data in array '" + name + "'");
      bytes = src->read(len);
    } else {
      const std::string h3 = src->read(3 * header_bytes);
      const std::uint64_t blocks = header_value(h3, 0), bsize = header_value(h3, 1),
                          last = header_value(h3, 2);
      if (blocks > 1 + want / std::max<std::uint64_t>(bsize, 1) || (blocks && bsize == 0) ||
          blocks * header_bytes > src->left())
        fail.io("array '" + name + "' has a bad compression header");
      const std::uint64_t usize = blocks == 0 ? 0 : (blocks - 1) * bsize + (last ? last : bsize);
      if (usize != want || last > bsize)
        fail.io("array '" + name + "' decompresses to " + std::to_string(usize) +
                " bytes, the extent needs " + std::to_string(want));
      const std::string sizes = src->read(blocks * header_bytes);
      bytes.resize(want);
      std::uint64_t done = 0;
      for (std::uint64_t b = 0; b < blocks; ++b) {
        const std::uint64_t csize = header_value(sizes, b);
        const std::uint64_t ub = b + 1 == blocks ? want - done : bsize;
        if (csize > src->left() || ub > max_inflated(csize))
          fail.io("truncated compressed block " + std::to_string(b) + " in array '" + name + "'");
        const std::string c = src->read(csize);
        inflate_exact(c, reinterpret_cast<unsigned char*>(bytes.data()) + done, ub, ZFormat::Zlib,
                      fail);
        done += ub;
      }
    }
    const auto* u = reinterpret_cast<const unsigned char*>(bytes.data());
    vals.resize(total);
    for (std::uint64_t n = 0; n < total; ++n)
      vals[n] = sample(u + n * type.bytes, type, big, n, name, fail);
    return vals;
  };
  if (object) {
    out.values = decode(*object);
    if (label) {
      const auto l = decode(*label);
      out.classes.emplace(l.size());
      for (std::size_t n = 0; n < l.size(); ++n) {
        if (l[n] > 255) fail.io("array 'label' value " + std::to_string(l[n]) + " is not a class");
        (*out.classes)[n] = static_cast<std::uint8_t>(l[n]);
      }
    }
  } else {
    out.values = decode(*label);
    out.labels = VolumeLabels::Class;
  }
  return out;
}

}  // namespace vox::detail
