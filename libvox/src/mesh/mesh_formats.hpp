// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// \file Private: what the mesh readers and writers share. One reader per format turns the file
/// into a polygon soup (mesh/off.cpp, obj.cpp, ply.cpp, stl.cpp); mesh_io.cpp checks the soup,
/// triangulates it and dispatches by format. The number parsers here are the mesh parsers' own
/// (they differ from io/io_util.hpp's on purpose: a coordinate that overflows reads as ±inf and
/// is then reported as non-finite, naming the vertex).

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "detail/reporter.hpp"
#include "vox/mesh/mesh.hpp"

namespace vox::detail::meshio {

// ---------------------------------------------------------------------------------------------
// Small parsing helpers (mesh_io.cpp)

/// "'text'" with non-printable bytes as '?', at most 40 characters (for error messages).
std::string show_token(std::string_view t);

/// Blank other than '\n' (lines are split first).
inline bool is_space(char c) {
  return c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v';
}

/// The whole token as a double; an overflowing or underflowing value reads as strtod gives it.
bool parse_double(std::string_view t, double& x);
/// The whole token as an integer ('+' allowed).
bool parse_int(std::string_view t, std::int64_t& x);
/// The blank-separated tokens of one line.
void split(std::string_view line, std::vector<std::string_view>& out);
/// ASCII lower case.
std::string lower(std::string_view s);

/// Line cursor over a text buffer; strips '#' comments when asked.
class Lines {
 public:
  Lines(std::string_view data, bool strip_comments) : m_data(data), m_strip(strip_comments) {}
  bool next(std::string_view& line) {
    if (m_pos >= m_data.size()) return false;
    std::size_t end = m_data.find('\n', m_pos);
    if (end == std::string_view::npos) end = m_data.size();
    line = m_data.substr(m_pos, end - m_pos);
    m_pos = end + 1;
    ++m_line;
    if (m_strip) {
      const std::size_t hash = line.find('#');
      if (hash != std::string_view::npos) line = line.substr(0, hash);
    }
    return true;
  }
  int line_number() const { return m_line; }
  /// Offset of the first byte after the last line returned.
  std::size_t position() const { return std::min(m_pos, m_data.size()); }

 private:
  std::string_view m_data;
  bool m_strip;
  std::size_t m_pos = 0;
  int m_line = 0;
};

/// Shortest representation that reads back to the same double (exact round trip).
void append_double(std::string& out, double x);
void append_int(std::string& out, long long x);

// ---------------------------------------------------------------------------------------------
// Polygon soup: what every reader produces; mesh_io.cpp turns it into a TriangleMesh with the
// checks common to all formats (finite vertices, indices in range, at least one face).

struct Soup {
  std::vector<Vec3> V;
  std::vector<std::int64_t> corners;    // 0-based vertex indices of all polygons
  std::vector<std::size_t> offsets{0};  // polygon p is corners[offsets[p], offsets[p+1])
  std::vector<int> line;                // source line of each polygon (0: binary file)
  std::int64_t base = 0;                // index of the first vertex in the file's numbering

  void add_polygon(int source_line) {
    offsets.push_back(corners.size());
    line.push_back(source_line);
  }
  std::size_t polygons() const { return offsets.size() - 1; }
};

// ---------------------------------------------------------------------------------------------
// One reader per format (IoError for a malformed file, InvalidInput for bad geometry), and the
// writers. The writers take a mesh that mesh_io.cpp has already checked.

Soup read_off(std::string_view data, const Reporter& fail);  ///< off.cpp
Soup read_obj(std::string_view data, const Reporter& fail);  ///< obj.cpp
Soup read_ply(std::string_view data, const Reporter& fail);  ///< ply.cpp
Soup read_stl(std::string_view data, const Reporter& fail);  ///< stl.cpp, binary or ASCII

std::string off_text(const TriangleMesh& m);   ///< ASCII OFF
std::string obj_text(const TriangleMesh& m);   ///< OBJ, 1-based indices
std::string ply_bytes(const TriangleMesh& m);  ///< binary little-endian PLY, double vertices

}  // namespace vox::detail::meshio
