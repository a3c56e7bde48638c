// SPDX-License-Identifier: GPL-3.0-or-later
// VTK XML ImageData (.vti), the format ParaView opens directly.
//
// Written: version 1.0, LittleEndian, header_type UInt64, one Piece, voxels as cells:
//   WholeExtent="0 nx 0 ny 0 nz", Origin = corner of voxel (0,0,0) = origin − h/2, Spacing h,
//   CellData arrays `object` (UInt8/UInt16, ids) and optionally `label` (UInt8: 0 empty,
//   1 surface, 2 inside), raw appended data; with compression (VolumeWriteOptions::compress)
//   compressor="vtkZLibDataCompressor" and each array zlib-compressed in blocks of 1 MiB
//   (VTK's layout: UInt64 words blocks, block size, last block size (0: full), the compressed
//   sizes, then the blocks).
// Read: CellData or PointData (point samples are voxel centres), formats ascii, binary
// (base64) and appended (raw or base64), compressor absent or vtkZLibDataCompressor, header
// UInt32 or UInt64, Little or BigEndian, integer or integral float arrays of one component,
// Direction absent or identity, one Piece covering WholeExtent.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <map>
#include <optional>
#include <utility>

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

/// Byte source of one array: raw bytes from an offset, or base64 text.
class Source {
 public:
  Source(std::string_view raw, std::size_t pos, const Reporter& fail)
      : m_raw(raw), m_pos(pos), m_fail(fail) {}
  Source(Base64Reader b64, const Reporter& fail) : m_b64(std::move(b64)), m_fail(fail) {}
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
  std::optional<Base64Reader> m_b64;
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

// ---------------------------------------------------------------------------------------------
// Reading, step 1: the XML part (everything up to the appended binary data).

/// Attribute `key` of a tag, "" when absent.
std::string attr_of(const std::map<std::string, std::string>& attrs, const char* key) {
  const auto it = attrs.find(key);
  return it == attrs.end() ? std::string() : it->second;
}

/// What the markup of a .vti file says.
struct VtiXml {
  std::map<std::string, std::string> file, image, piece;  ///< VTKFile, ImageData, Piece attributes
  bool seen_vtk = false, closed_vtk = false, seen_image = false, seen_piece = false;
  std::vector<ArrayDesc> arrays;  ///< the DataArray elements inside CellData or PointData
  /// The AppendedData payload is bytes [appended_base, appended_end) of the file; appended_base
  /// is npos when the file has no AppendedData element.
  std::size_t appended_base = std::string_view::npos, appended_end = 0;
  std::string appended_encoding;
};

/// If data[lt] starts a comment or an XML declaration, the position after it; else npos.
std::size_t skip_comment_or_declaration(std::string_view data, std::size_t lt,
                                        const Reporter& fail) {
  if (data.substr(lt, 4) == "<!--") {
    const std::size_t e = data.find("-->", lt + 4);
    if (e == std::string_view::npos) fail.io("truncated XML comment");
    return e + 3;
  }
  if (data.substr(lt, 2) == "<?") {
    const std::size_t e = data.find("?>", lt + 2);
    if (e == std::string_view::npos) fail.io("truncated XML declaration");
    return e + 2;
  }
  if (data.substr(lt, 2) == "<!") fail.io("DOCTYPE/CDATA sections are not supported");
  return std::string_view::npos;
}

/// A DataArray tag ending at p; an inline (non-self-closing) array's text is taken up to its
/// </DataArray>, and p moves past it.
ArrayDesc read_data_array(std::string_view data, const Tag& t, bool point_data, std::size_t& p,
                          const Reporter& fail) {
  ArrayDesc a;
  a.attrs = t.attrs;
  a.point_data = point_data;
  if (!t.self_closing) {
    const std::size_t e = data.find("</DataArray>", p);
    if (e == std::string_view::npos) fail.io("truncated XML: DataArray not closed");
    a.inline_text = data.substr(p, e - p);
    p = e + 12;
  }
  return a;
}

/// The AppendedData tag ending at p: locate its payload, which runs from after the '_' marker
/// to the last "</AppendedData>", followed by "</VTKFile>" only.
void locate_appended(std::string_view data, const Tag& t, std::size_t p, VtiXml& xml,
                     const Reporter& fail) {
  xml.appended_encoding = t.attrs.count("encoding") ? t.attrs.at("encoding") : "raw";
  const std::size_t u = data.find('_', p);
  if (u == std::string_view::npos) fail.io("AppendedData without its '_' marker");
  for (std::size_t q = p; q < u; ++q)
    if (!std::isspace(static_cast<unsigned char>(data[q])))
      fail.io("unexpected text before the AppendedData '_' marker");
  xml.appended_base = u + 1;
  xml.appended_end = data.rfind("</AppendedData>");
  if (xml.appended_end == std::string_view::npos || xml.appended_end < xml.appended_base)
    fail.io("truncated: no </AppendedData> after the appended data");
  std::string_view tail = data.substr(xml.appended_end + 15);
  while (!tail.empty() && std::isspace(static_cast<unsigned char>(tail.front())))
    tail.remove_prefix(1);
  while (!tail.empty() && std::isspace(static_cast<unsigned char>(tail.back())))
    tail.remove_suffix(1);
  if (tail != "</VTKFile>") fail.io("truncated: the file does not end with </VTKFile>");
  xml.closed_vtk = true;
}

/// Walk the tags (bounded in count and depth), matching open and close tags, and collect the
/// attributes, the arrays and where the appended data lies.
VtiXml scan_xml(std::string_view data, const Reporter& fail) {
  VtiXml xml;
  std::vector<std::string> stack;
  bool in_cell = false, in_point = false;
  std::size_t p = 0;
  int tags = 0;
  while (p < data.size()) {
    const std::size_t lt = data.find('<', p);
    if (lt == std::string_view::npos) break;
    if (++tags > 100000) fail.io("too many XML tags");
    if (const std::size_t after = skip_comment_or_declaration(data, lt, fail);
        after != std::string_view::npos) {
      p = after;
      continue;
    }
    const Tag t = parse_tag(data, lt, fail);
    p = t.end;
    if (t.closing) {
      if (stack.empty() || stack.back() != t.name)
        fail.io("malformed XML: unexpected </" + t.name + ">");
      stack.pop_back();
      if (t.name == "VTKFile") xml.closed_vtk = true;
      if (t.name == "CellData") in_cell = false;
      if (t.name == "PointData") in_point = false;
      continue;
    }
    if (stack.size() > 16) fail.io("XML nested too deeply");
    bool open = !t.self_closing;
    if (t.name == "VTKFile") {
      if (xml.seen_vtk) fail.io("two VTKFile elements");
      xml.seen_vtk = true;
      xml.file = t.attrs;
    } else if (t.name == "ImageData") {
      if (xml.seen_image) fail.io("two ImageData elements");
      xml.seen_image = true;
      xml.image = t.attrs;
    } else if (t.name == "Piece") {
      if (xml.seen_piece) fail.io("more than one Piece (multi-piece files are not supported)");
      xml.seen_piece = true;
      xml.piece = t.attrs;
    } else if (t.name == "CellData") {
      in_cell = true;
    } else if (t.name == "PointData") {
      in_point = true;
    } else if (t.name == "DataArray" && (in_cell || in_point)) {
      xml.arrays.push_back(read_data_array(data, t, in_point, p, fail));
      open = false;  // its text and closing tag are consumed
    } else if (t.name == "AppendedData") {
      locate_appended(data, t, p, xml, fail);
      break;  // the rest is binary
    }
    if (open) stack.push_back(t.name);
  }
  if (!xml.seen_vtk) fail.io("not a VTK XML file (no VTKFile element)");
  if (!xml.closed_vtk) fail.io("truncated XML: no </VTKFile>");
  return xml;
}

// ---------------------------------------------------------------------------------------------
// Reading, step 2: the file's encoding and the image geometry.

/// How the arrays' bytes are laid out (VTKFile attributes).
struct Encoding {
  bool big = false;              ///< byte_order BigEndian
  std::size_t header_bytes = 4;  ///< header_type UInt32 or UInt64
  bool zlib = false;             ///< compressor vtkZLibDataCompressor
};

Encoding file_encoding(const VtiXml& xml, const Reporter& fail) {
  const std::string type = attr_of(xml.file, "type");
  if (type != "ImageData") fail.io("VTK file of type " + printable(type) + " (expected ImageData)");
  if (!xml.seen_image) fail.io("no ImageData element");
  Encoding enc;
  if (xml.file.count("byte_order")) {
    const std::string& order = xml.file.at("byte_order");
    enc.big = order == "BigEndian";
    if (!enc.big && order != "LittleEndian") fail.io("bad byte_order " + printable(order));
  }
  if (xml.file.count("header_type")) {
    const std::string& header = xml.file.at("header_type");
    if (header == "UInt64")
      enc.header_bytes = 8;
    else if (header != "UInt32")
      fail.io("bad header_type " + printable(header));
  }
  const std::string compressor = attr_of(xml.file, "compressor");
  if (!compressor.empty()) {
    if (compressor != "vtkZLibDataCompressor")
      fail.io("unsupported compressor " + printable(compressor) + " (only vtkZLibDataCompressor)");
    enc.zlib = true;
  }
  return enc;
}

/// ImageData's WholeExtent, Origin and Spacing (Direction must be the identity, the Piece
/// must cover the whole extent).
struct ImageGeometry {
  std::array<std::int64_t, 6> extent{};  ///< x0 x1 y0 y1 z0 z1 (point indices)
  double origin[3] = {0, 0, 0}, spacing[3] = {1, 1, 1};
};

/// `text` as exactly `count` words (IoError "bad <what> '<text>'" otherwise).
std::vector<std::string_view> words(const std::string& text, std::size_t count, const char* what,
                                    const Reporter& fail) {
  auto w = split_ws(text);
  if (w.size() != count) fail.io(std::string("bad ") + what + " " + printable(text));
  return w;
}

ImageGeometry image_geometry(const VtiXml& xml, const Reporter& fail) {
  ImageGeometry g;
  const std::string whole = attr_of(xml.image, "WholeExtent");
  const auto we = words(whole, 6, "WholeExtent", fail);
  for (int a = 0; a < 6; ++a)
    if (!parse_int(we[a], g.extent[a]) || g.extent[a] < -(std::int64_t{1} << 31) ||
        g.extent[a] > (std::int64_t{1} << 31))
      fail.io("bad WholeExtent " + printable(whole));
  if (xml.seen_piece && xml.piece.count("Extent") &&
      split_ws(xml.piece.at("Extent")) != split_ws(whole))
    fail.io("Piece Extent differs from WholeExtent (partial pieces are not supported)");
  if (xml.image.count("Origin")) {
    const std::string& text = xml.image.at("Origin");
    const auto o = words(text, 3, "Origin", fail);
    for (int a = 0; a < 3; ++a)
      if (!parse_double(o[a], g.origin[a])) fail.io("bad Origin " + printable(text));
  }
  const std::string spacing = attr_of(xml.image, "Spacing");
  if (xml.image.count("Spacing")) {
    const auto s = words(spacing, 3, "Spacing", fail);
    for (int a = 0; a < 3; ++a)
      if (!parse_double(s[a], g.spacing[a]) || !(g.spacing[a] > 0))
        fail.io("bad Spacing " + printable(spacing));
  }
  if (g.spacing[0] != g.spacing[1] || g.spacing[1] != g.spacing[2])
    fail.io("anisotropic Spacing " + printable(spacing) + " (libvox grids have one voxel size)");
  if (xml.image.count("Direction")) {
    const auto d = words(xml.image.at("Direction"), 9, "Direction", fail);
    for (int a = 0; a < 9; ++a) {
      double x = 0;
      if (!parse_double(d[a], x) || x != (a % 4 == 0 ? 1.0 : 0.0))
        fail.io("Direction is not the identity (rotated grids are not supported)");
    }
  }
  return g;
}

/// The arrays that become the volume: cell data if there is any, else point data; `object`
/// and `label` by name, or the first array as object ids (with a note) when neither is named.
struct ChosenArrays {
  bool cells = false;
  const ArrayDesc* object = nullptr;
  const ArrayDesc* label = nullptr;
};

ChosenArrays choose_arrays(const std::vector<ArrayDesc>& arrays, std::vector<std::string>& notes,
                           const Reporter& fail) {
  ChosenArrays c;
  c.cells =
      std::any_of(arrays.begin(), arrays.end(), [](const ArrayDesc& a) { return !a.point_data; });
  std::vector<const ArrayDesc*> chosen;
  for (const auto& a : arrays)
    if (a.point_data != c.cells) chosen.push_back(&a);
  if (chosen.empty()) fail.io("no CellData or PointData array");
  for (const auto* a : chosen) {
    const std::string name = attr_of(a->attrs, "Name");
    if (name == "object" && !c.object) c.object = a;
    if (name == "label" && !c.label) c.label = a;
  }
  if (!c.object && !c.label) {
    c.object = chosen.front();
    notes.push_back("array '" + attr_of(c.object->attrs, "Name") + "' read as object ids");
  }
  return c;
}

/// The voxel grid: one voxel per cell (or per point sample), centred.
GridSpec voxel_grid(const ImageGeometry& g, bool cells, const Reporter& fail) {
  std::array<std::int64_t, 3> dims{};
  for (int a = 0; a < 3; ++a) dims[a] = g.extent[2 * a + 1] - g.extent[2 * a] + (cells ? 0 : 1);
  check_dims(dims, fail);
  GridSpec spec;
  spec.h = g.spacing[0];
  for (int a = 0; a < 3; ++a) {
    spec.dims[a] = static_cast<int>(dims[a]);
    spec.origin[a] =
        g.origin[a] + spec.h * (static_cast<double>(g.extent[2 * a]) + (cells ? 0.5 : 0.0));
  }
  if (!spec.origin.allFinite()) fail.io("origin is not finite");
  return spec;
}

// ---------------------------------------------------------------------------------------------
// Reading, step 3: one array's values (ascii text, or binary bytes from base64 or the appended
// data, each optionally zlib-compressed in blocks).

/// What decoding an array needs besides the array itself.
struct ArrayContext {
  std::string_view data;
  const VtiXml& xml;
  const Encoding& enc;
  std::uint64_t total;  ///< voxels
  const Reporter& fail;
};

std::vector<std::uint16_t> decode_ascii(const ArrayDesc& a, const std::string& name,
                                        std::uint64_t total, const Reporter& fail) {
  const auto w = split_ws(a.inline_text);
  if (w.size() != total)
    fail.io("array '" + name + "' has " + std::to_string(w.size()) + " values, expected " +
            std::to_string(total));
  std::vector<std::uint16_t> vals(total);
  for (std::uint64_t n = 0; n < total; ++n) {
    double x = 0;
    if (!parse_double(w[n], x) || x < 0 || x > 65535 || x != std::floor(x))
      fail.io("array '" + name + "' value " + printable(w[n]) + " is not an integer in 0..65535");
    vals[n] = static_cast<std::uint16_t>(x);
  }
  return vals;
}

/// The byte source of a binary array, and `bound`, the most bytes it can yield.
Source open_source(const ArrayDesc& a, const std::string& name, const ArrayContext& ctx,
                   std::uint64_t& bound) {
  const std::string format = attr_of(a.attrs, "format");
  if (format == "binary") {
    bound = a.inline_text.size() / 4 * 3 + 3;
    return Source(Base64Reader(a.inline_text, ctx.fail), ctx.fail);
  }
  if (format != "appended")
    ctx.fail.io("array '" + name + "' has unsupported format " + printable(format));
  if (ctx.xml.appended_base == std::string_view::npos)
    ctx.fail.io("appended array but no AppendedData");
  std::int64_t off = 0;
  const std::string offset = attr_of(a.attrs, "offset");
  if (!parse_int(offset, off) || off < 0)
    ctx.fail.io("array '" + name + "' has a bad offset " + printable(offset));
  const std::string_view rest =
      ctx.data.substr(ctx.xml.appended_base, ctx.xml.appended_end - ctx.xml.appended_base);
  if (static_cast<std::uint64_t>(off) > rest.size())
    ctx.fail.io("array '" + name + "' offset beyond the end of the file");
  bound = rest.size() - static_cast<std::size_t>(off);
  if (ctx.xml.appended_encoding == "base64") {
    bound = bound / 4 * 3 + 3;
    return Source(Base64Reader(rest.substr(static_cast<std::size_t>(off)), ctx.fail), ctx.fail);
  }
  if (ctx.xml.appended_encoding != "raw")
    ctx.fail.io("unsupported AppendedData encoding " + printable(ctx.xml.appended_encoding));
  return Source(rest, static_cast<std::size_t>(off), ctx.fail);
}

/// Header word i of a block of header words.
std::uint64_t header_word(const std::string& h, std::size_t i, const Encoding& enc) {
  return get_uint(reinterpret_cast<const unsigned char*>(h.data()) + i * enc.header_bytes,
                  enc.header_bytes, enc.big);
}

/// An uncompressed payload: one header word with its length (which must be `want`), the bytes.
std::string read_plain(Source& src, const std::string& name, std::uint64_t want,
                       const ArrayContext& ctx) {
  const std::uint64_t len = header_word(src.read(ctx.enc.header_bytes), 0, ctx.enc);
  if (len != want)
    ctx.fail.io("array '" + name + "' holds " + std::to_string(len) + " bytes, the extent needs " +
                std::to_string(want));
  if (len > src.left()) ctx.fail.io("truncated data in array '" + name + "'");
  return src.read(len);
}

/// A zlib-compressed payload: header (blocks, block size, last block size, compressed sizes)
/// checked against `want` before anything is allocated, then each block inflated exactly.
std::string inflate_blocks(Source& src, const std::string& name, std::uint64_t want,
                           const ArrayContext& ctx) {
  const std::size_t hb = ctx.enc.header_bytes;
  const std::string h3 = src.read(3 * hb);
  const std::uint64_t blocks = header_word(h3, 0, ctx.enc), bsize = header_word(h3, 1, ctx.enc),
                      last = header_word(h3, 2, ctx.enc);
  if (blocks > 1 + want / std::max<std::uint64_t>(bsize, 1) || (blocks && bsize == 0) ||
      blocks * hb > src.left())
    ctx.fail.io("array '" + name + "' has a bad compression header");
  const std::uint64_t usize = blocks == 0 ? 0 : (blocks - 1) * bsize + (last ? last : bsize);
  if (usize != want || last > bsize)
    ctx.fail.io("array '" + name + "' decompresses to " + std::to_string(usize) +
                " bytes, the extent needs " + std::to_string(want));
  const std::string sizes = src.read(blocks * hb);
  std::string bytes(want, '\0');
  std::uint64_t done = 0;
  for (std::uint64_t b = 0; b < blocks; ++b) {
    const std::uint64_t csize = header_word(sizes, b, ctx.enc);
    const std::uint64_t ub = b + 1 == blocks ? want - done : bsize;
    if (csize > src.left() || ub > max_inflated(csize))
      ctx.fail.io("truncated compressed block " + std::to_string(b) + " in array '" + name + "'");
    const std::string c = src.read(csize);
    inflate_exact(c, reinterpret_cast<unsigned char*>(bytes.data()) + done, ub, ZFormat::Zlib,
                  ctx.fail);
    done += ub;
  }
  return bytes;
}

/// One array's values, one per voxel, each an integer in 0..65535.
std::vector<std::uint16_t> decode_array(const ArrayDesc& a, const ArrayContext& ctx) {
  const std::string name = attr_of(a.attrs, "Name");
  VtkType type;
  if (!vtk_type(attr_of(a.attrs, "type"), type))
    ctx.fail.io("array '" + name + "' has unsupported type " + printable(attr_of(a.attrs, "type")));
  const std::string nc = attr_of(a.attrs, "NumberOfComponents");
  if (!nc.empty() && nc != "1") ctx.fail.io("array '" + name + "' has more than one component");
  if (attr_of(a.attrs, "format") == "ascii") return decode_ascii(a, name, ctx.total, ctx.fail);
  std::uint64_t bound = 0;
  Source src = open_source(a, name, ctx, bound);
  const std::uint64_t want = ctx.total * static_cast<std::uint64_t>(type.bytes);
  const std::uint64_t most = ctx.enc.zlib ? max_inflated(bound) : bound;
  if (want > most)
    ctx.fail.io("truncated data: array '" + name + "' needs " + std::to_string(want) +
                " bytes, the file holds at most " + std::to_string(most));
  const std::string bytes =
      ctx.enc.zlib ? inflate_blocks(src, name, want, ctx) : read_plain(src, name, want, ctx);
  const auto* u = reinterpret_cast<const unsigned char*>(bytes.data());
  std::vector<std::uint16_t> vals(ctx.total);
  for (std::uint64_t n = 0; n < ctx.total; ++n)
    vals[n] = sample(u + n * type.bytes, type, ctx.enc.big, n, name, ctx.fail);
  return vals;
}

// ---------------------------------------------------------------------------------------------
// Reading, step 4: the volume.

/// Object ids (with the label array as a second channel of classes when both are present), or
/// classes alone.
void fill_values(const ChosenArrays& chosen, const ArrayContext& ctx, VoxelValues& out) {
  if (!chosen.object) {
    out.values = decode_array(*chosen.label, ctx);
    out.labels = VolumeLabels::Class;
    return;
  }
  out.values = decode_array(*chosen.object, ctx);
  if (!chosen.label) return;
  const auto l = decode_array(*chosen.label, ctx);
  out.classes.emplace(l.size());
  for (std::size_t n = 0; n < l.size(); ++n) {
    if (l[n] > 255) ctx.fail.io("array 'label' value " + std::to_string(l[n]) + " is not a class");
    (*out.classes)[n] = static_cast<std::uint8_t>(l[n]);
  }
}

}  // namespace

namespace {

/// One array's appended payload: the UInt64 length word and the bytes, or (compress) VTK's
/// zlib block header and the compressed blocks.
void append_payload(std::string& appended, const std::string& bytes, bool compress,
                    const Reporter& fail) {
  if (!compress) {
    put_le<std::uint64_t>(appended, bytes.size());
    appended += bytes;
    return;
  }
  constexpr std::size_t kBlock = std::size_t{1} << 20;
  const std::size_t blocks = (bytes.size() + kBlock - 1) / kBlock;
  std::vector<std::string> z(blocks);
  for (std::size_t b = 0; b < blocks; ++b)
    z[b] = deflate_bytes(std::string_view(bytes).substr(b * kBlock, kBlock), ZFormat::Zlib, fail);
  put_le<std::uint64_t>(appended, blocks);
  put_le<std::uint64_t>(appended, kBlock);
  put_le<std::uint64_t>(appended, bytes.size() % kBlock);
  for (const auto& c : z) put_le<std::uint64_t>(appended, c.size());
  for (const auto& c : z) appended += c;
}

}  // namespace

std::string format_vti(const VoxelValues& v, bool compress, const Reporter& fail) {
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
  std::string out =
      "<?xml version=\"1.0\"?>\n"
      "<!-- libvox volume: one cell per voxel (docs/formats.md) -->\n"
      "<VTKFile type=\"ImageData\" version=\"1.0\" byte_order=\"LittleEndian\" "
      "header_type=\"UInt64\"";
  if (compress) out += " compressor=\"vtkZLibDataCompressor\"";
  out += ">\n  <ImageData WholeExtent=\"" + ext + "\" Origin=\"" + origin + "\" Spacing=\"" + hs +
         " " + hs + " " + hs + "\">\n    <Piece Extent=\"" + ext +
         "\">\n      <CellData Scalars=\"" + (with_object ? "object" : "label") + "\">\n";
  std::string appended;
  if (with_object) {
    out += std::string("        <DataArray type=\"") + (wide ? "UInt16" : "UInt8") +
           "\" Name=\"object\" NumberOfComponents=\"1\" format=\"appended\" offset=\"0\"/>\n";
    std::string bytes;
    bytes.reserve(v.values.size() * (wide ? 2 : 1));
    for (std::uint16_t x : v.values) {
      if (wide)
        put_le<std::uint16_t>(bytes, x);
      else
        bytes.push_back(static_cast<char>(x));
    }
    append_payload(appended, bytes, compress, fail);
  }
  if (v.classes || !with_object) {
    out +=
        "        <DataArray type=\"UInt8\" Name=\"label\" NumberOfComponents=\"1\" "
        "format=\"appended\" offset=\"" +
        std::to_string(appended.size()) + "\"/>\n";
    std::string bytes;
    if (with_object)
      bytes.assign(reinterpret_cast<const char*>(v.classes->data()), v.classes->size());
    else
      for (std::uint16_t x : v.values) bytes.push_back(static_cast<char>(x));
    append_payload(appended, bytes, compress, fail);
  }
  out += "      </CellData>\n    </Piece>\n  </ImageData>\n  <AppendedData encoding=\"raw\">\n   _";
  out += appended;
  out += "\n  </AppendedData>\n</VTKFile>\n";
  return out;
}

VoxelValues parse_vti(std::string_view data, const Reporter& fail) {
  if (data.empty()) fail.io("empty file");
  const VtiXml xml = scan_xml(data, fail);
  const Encoding enc = file_encoding(xml, fail);
  const ImageGeometry geometry = image_geometry(xml, fail);
  VoxelValues out;
  const ChosenArrays chosen = choose_arrays(xml.arrays, out.notes, fail);
  out.spec = voxel_grid(geometry, chosen.cells, fail);
  fill_values(chosen, {data, xml, enc, out.spec.size(), fail}, out);
  return out;
}

}  // namespace vox::detail
