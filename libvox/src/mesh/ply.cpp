// SPDX-License-Identifier: GPL-3.0-or-later
// PLY (ascii, binary_little_endian, binary_big_endian).
#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "mesh/mesh_formats.hpp"

namespace vox::detail::meshio {

namespace {

enum class PlyType { I8, U8, I16, U16, I32, U32, F32, F64 };

bool ply_type(std::string_view name, PlyType& t) {
  static const std::pair<const char*, PlyType> table[] = {
      {"char", PlyType::I8},    {"int8", PlyType::I8},     {"uchar", PlyType::U8},
      {"uint8", PlyType::U8},   {"short", PlyType::I16},   {"int16", PlyType::I16},
      {"ushort", PlyType::U16}, {"uint16", PlyType::U16},  {"int", PlyType::I32},
      {"int32", PlyType::I32},  {"uint", PlyType::U32},    {"uint32", PlyType::U32},
      {"float", PlyType::F32},  {"float32", PlyType::F32}, {"double", PlyType::F64},
      {"float64", PlyType::F64}};
  for (const auto& [n, v] : table) {
    if (name == n) {
      t = v;
      return true;
    }
  }
  return false;
}

std::size_t ply_size(PlyType t) {
  switch (t) {
    case PlyType::I8:
    case PlyType::U8:
      return 1;
    case PlyType::I16:
    case PlyType::U16:
      return 2;
    case PlyType::I32:
    case PlyType::U32:
    case PlyType::F32:
      return 4;
    case PlyType::F64:
      return 8;
  }
  return 1;
}

bool ply_integral(PlyType t) {
  return t != PlyType::F32 && t != PlyType::F64;
}

struct PlyProperty {
  std::string name;
  bool is_list = false;
  PlyType count_type = PlyType::U8, type = PlyType::F32;
};

struct PlyElement {
  std::string name;
  std::int64_t count = 0;
  std::vector<PlyProperty> props;
};

/// Reads PLY values one at a time from the body, bounds-checked, ASCII or binary.
class PlyBody {
 public:
  PlyBody(std::string_view body, int format, const Reporter& fail)
      : m_body(body), m_format(format), m_fail(fail) {}

  /// Next value as a double (exact for every PLY integer type).
  double next(PlyType t, const std::string& context) {
    if (m_format == 0) {
      while (m_pos < m_body.size() && (is_space(m_body[m_pos]) || m_body[m_pos] == '\n')) ++m_pos;
      const std::size_t b = m_pos;
      while (m_pos < m_body.size() && !is_space(m_body[m_pos]) && m_body[m_pos] != '\n') ++m_pos;
      if (b == m_pos) m_fail.io("truncated: data ends in " + context);
      const std::string_view tok = m_body.substr(b, m_pos - b);
      double x = 0;
      std::int64_t i = 0;
      if (ply_integral(t)) {
        if (!parse_int(tok, i)) m_fail.io("bad integer " + show_token(tok) + " in " + context);
        x = static_cast<double>(i);
      } else if (!parse_double(tok, x)) {
        m_fail.io("bad number " + show_token(tok) + " in " + context);
      }
      return x;
    }
    const std::size_t n = ply_size(t);
    if (m_body.size() - m_pos < n) m_fail.io("truncated: data ends in " + context);
    unsigned char b[8];
    std::memcpy(b, m_body.data() + m_pos, n);
    m_pos += n;
    const bool file_little = m_format == 1;
    if (file_little != (std::endian::native == std::endian::little)) std::reverse(b, b + n);
    switch (t) {
      case PlyType::I8:
        return static_cast<double>(static_cast<std::int8_t>(b[0]));
      case PlyType::U8:
        return static_cast<double>(b[0]);
      case PlyType::I16:
        return static_cast<double>(load<std::int16_t>(b));
      case PlyType::U16:
        return static_cast<double>(load<std::uint16_t>(b));
      case PlyType::I32:
        return static_cast<double>(load<std::int32_t>(b));
      case PlyType::U32:
        return static_cast<double>(load<std::uint32_t>(b));
      case PlyType::F32:
        return static_cast<double>(load<float>(b));
      case PlyType::F64:
        return load<double>(b);
    }
    return 0;
  }

  /// Bytes (binary) or characters (ASCII) left.
  std::size_t remaining() const { return m_body.size() - m_pos; }

  bool at_end() {
    if (m_format == 0)
      while (m_pos < m_body.size() && (is_space(m_body[m_pos]) || m_body[m_pos] == '\n')) ++m_pos;
    return m_pos == m_body.size();
  }

 private:
  template <class T>
  static T load(const unsigned char* b) {
    T v;
    std::memcpy(&v, b, sizeof(T));
    return v;
  }
  std::string_view m_body;
  int m_format;  // 0 ascii, 1 little endian, 2 big endian
  const Reporter& m_fail;
  std::size_t m_pos = 0;
};

template <class T>
void append_le(std::string& out, T v) {
  char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  if constexpr (std::endian::native == std::endian::big) std::reverse(b, b + sizeof(T));
  out.append(b, sizeof(T));
}

}  // namespace

Soup read_ply(std::string_view data, const Reporter& fail) {
  Lines lines(data, false);
  std::string_view line;
  std::vector<std::string_view> tok;
  if (!lines.next(line) || (line != "ply" && line != "ply\r"))
    fail.io("not a PLY file (no 'ply' magic)");
  int format = -1;
  std::vector<PlyElement> elements;
  bool ended = false;
  while (lines.next(line)) {
    const std::string where = "header line " + std::to_string(lines.line_number());
    split(line, tok);
    if (tok.empty()) continue;
    if (tok[0] == "end_header") {
      ended = true;
      break;
    }
    if (tok[0] == "comment" || tok[0] == "obj_info") continue;
    if (tok[0] == "format") {
      if (tok.size() != 3 || tok[2] != "1.0") fail.io(where + ": unsupported format line");
      if (tok[1] == "ascii")
        format = 0;
      else if (tok[1] == "binary_little_endian")
        format = 1;
      else if (tok[1] == "binary_big_endian")
        format = 2;
      else
        fail.io(where + ": unknown format " + show_token(tok[1]));
    } else if (tok[0] == "element") {
      std::int64_t n = 0;
      if (tok.size() != 3 || !parse_int(tok[2], n) || n < 0) fail.io(where + ": bad element line");
      elements.push_back({std::string(tok[1]), n, {}});
    } else if (tok[0] == "property") {
      if (elements.empty()) fail.io(where + ": property before any element");
      PlyProperty p;
      if (tok.size() == 5 && tok[1] == "list") {
        p.is_list = true;
        if (!ply_type(tok[2], p.count_type) || !ply_type(tok[3], p.type) ||
            !ply_integral(p.count_type))
          fail.io(where + ": bad list property types");
        p.name = tok[4];
      } else if (tok.size() == 3) {
        if (!ply_type(tok[1], p.type))
          fail.io(where + ": unknown property type " + show_token(tok[1]));
        p.name = tok[2];
      } else {
        fail.io(where + ": bad property line");
      }
      elements.back().props.push_back(p);
    } else {
      fail.io(where + ": unknown header keyword " + show_token(tok[0]));
    }
  }
  if (!ended) fail.io("truncated: PLY header has no end_header");
  if (format < 0) fail.io("PLY header has no format line");
  // The body starts after the end_header line terminator.
  PlyBody body(data.substr(lines.position()), format, fail);

  Soup s;
  bool have_vertices = false, have_faces = false;
  for (const PlyElement& e : elements) {
    // Reject counts the data cannot hold before allocating anything.
    std::size_t min_item = 0;
    for (const auto& p : e.props)
      min_item += format == 0 ? 2 : ply_size(p.is_list ? p.count_type : p.type);
    if (min_item > 0 && static_cast<std::uint64_t>(e.count) > (body.remaining() + 1) / min_item) {
      fail.io("truncated: element '" + e.name + "' declares " + std::to_string(e.count) +
              " items, more than the remaining " + std::to_string(body.remaining()) +
              " bytes can hold");
    }
    const bool is_vertex = e.name == "vertex", is_face = e.name == "face";
    int ix = -1, iy = -1, iz = -1, iface = -1;
    for (int k = 0; k < static_cast<int>(e.props.size()); ++k) {
      const auto& p = e.props[static_cast<std::size_t>(k)];
      if (is_vertex && !p.is_list) {
        if (p.name == "x") ix = k;
        if (p.name == "y") iy = k;
        if (p.name == "z") iz = k;
      }
      if (is_face && p.is_list && (p.name == "vertex_indices" || p.name == "vertex_index"))
        iface = k;
    }
    if (is_vertex) {
      if (ix < 0 || iy < 0 || iz < 0) fail.io("PLY vertex element lacks an x, y or z property");
      have_vertices = true;
      s.V.reserve(static_cast<std::size_t>(e.count));
    }
    if (is_face) {
      if (iface < 0) fail.io("PLY face element lacks a vertex_indices list");
      have_faces = true;
    }
    for (std::int64_t item = 0; item < e.count; ++item) {
      const std::string context = "element '" + e.name + "' item " + std::to_string(item);
      Vec3 p = Vec3::Zero();
      for (int k = 0; k < static_cast<int>(e.props.size()); ++k) {
        const auto& prop = e.props[static_cast<std::size_t>(k)];
        if (prop.is_list) {
          const double n = body.next(prop.count_type, context);
          if (n < 0) fail.io("negative list length in " + context);
          if (k == iface) {
            for (double j = 0; j < n; ++j) {
              const double idx = body.next(prop.type, context);
              if (idx != std::floor(idx) || std::abs(idx) > 9.0e15)
                fail.io("non-integer vertex index in " + context);
              s.corners.push_back(static_cast<std::int64_t>(idx));
            }
            s.add_polygon(0);
          } else {
            for (double j = 0; j < n; ++j) body.next(prop.type, context);
          }
        } else {
          const double x = body.next(prop.type, context);
          if (k == ix) p.x() = x;
          if (k == iy) p.y() = x;
          if (k == iz) p.z() = x;
        }
      }
      if (is_vertex) s.V.push_back(p);
    }
  }
  if (!have_vertices) fail.io("PLY file has no vertex element");
  if (!have_faces) fail.input("no faces (PLY file has no face element)");
  if (!body.at_end()) fail.io("unexpected data after the last PLY element");
  return s;
}

std::string ply_bytes(const TriangleMesh& m) {
  std::string out =
      "ply\nformat binary_little_endian 1.0\ncomment written by libvox\nelement vertex ";
  append_int(out, m.V.rows());
  out += "\nproperty double x\nproperty double y\nproperty double z\nelement face ";
  append_int(out, m.F.rows());
  out += "\nproperty list uchar int vertex_indices\nend_header\n";
  out.reserve(out.size() + 24 * static_cast<std::size_t>(m.V.rows()) +
              13 * static_cast<std::size_t>(m.F.rows()));
  for (Eigen::Index v = 0; v < m.V.rows(); ++v)
    for (int a = 0; a < 3; ++a) append_le<double>(out, m.V(v, a));
  for (Eigen::Index f = 0; f < m.F.rows(); ++f) {
    out += static_cast<char>(3);
    for (int c = 0; c < 3; ++c) append_le<std::int32_t>(out, m.F(f, c));
  }
  return out;
}

}  // namespace vox::detail::meshio
