// SPDX-License-Identifier: GPL-3.0-or-later
// Mesh file I/O: OFF, OBJ, PLY (ASCII and binary) and STL (ASCII and binary).
//
// libvox parses these four formats itself rather than through OpenMesh's readers, because
// OpenMesh 9 (measured): reads PLY and STL coordinates as float (PLY doubles lose precision),
// accepts truncated files silently (an OFF header declaring 100 vertices followed by 3; a binary
// STL cut in the middle reads as 0 faces with success), and, its half-edge kernel being unable
// to store non-manifold edges, duplicates vertices at "complex edges", which would hide exactly
// the defects validate() must report. The parsers (one file per format: off.cpp, obj.cpp,
// ply.cpp, stl.cpp, sharing mesh_formats.hpp) are strict: every count is checked, every read is
// bounds-checked, and every error names the file and the defect on one line.
//
// This file holds what the formats share: the small parsers, the polygon-soup checks and
// triangulation, and the dispatch by format (parse_mesh, read_mesh, write_mesh).
#include <algorithm>
#include <cctype>
#include <charconv>
#include <cstdint>
#include <cstdlib>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "detail/reporter.hpp"
#include "mesh/mesh_formats.hpp"
#include "vox/core/file.hpp"
#include "vox/mesh/mesh.hpp"

namespace vox {
namespace detail::meshio {

std::string show_token(std::string_view t) {
  constexpr std::size_t kMax = 40;
  std::string s(t.substr(0, kMax));
  for (char& c : s)
    if (!std::isprint(static_cast<unsigned char>(c))) c = '?';
  return "'" + s + (t.size() > kMax ? "...'" : "'");
}

bool parse_double(std::string_view t, double& x) {
  if (t.size() > 1 && t[0] == '+' && t[1] != '-' && t[1] != '+') t.remove_prefix(1);
  if (t.empty()) return false;
  const auto [ptr, ec] = std::from_chars(t.data(), t.data() + t.size(), x);
  if (ptr != t.data() + t.size()) return false;
  if (ec == std::errc::result_out_of_range) {
    // Overflow or underflow: let strtod produce ±HUGE_VAL or the (sub)normal/zero value.
    const std::string copy(t);
    x = std::strtod(copy.c_str(), nullptr);
    return true;
  }
  return ec == std::errc();
}

bool parse_int(std::string_view t, std::int64_t& x) {
  if (t.size() > 1 && t[0] == '+' && t[1] != '-') t.remove_prefix(1);
  if (t.empty()) return false;
  const auto [ptr, ec] = std::from_chars(t.data(), t.data() + t.size(), x);
  return ec == std::errc() && ptr == t.data() + t.size();
}

void split(std::string_view line, std::vector<std::string_view>& out) {
  out.clear();
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && is_space(line[i])) ++i;
    const std::size_t j = i;
    while (i < line.size() && !is_space(line[i])) ++i;
    if (i > j) out.push_back(line.substr(j, i - j));
  }
}

std::string lower(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

void append_double(std::string& out, double x) {
  char buf[32];
  // Shortest representation that reads back to the same double (exact round trip).
  const auto res = std::to_chars(buf, buf + sizeof buf, x);
  out.append(buf, res.ptr);
}

void append_int(std::string& out, long long x) {
  char buf[24];
  const auto res = std::to_chars(buf, buf + sizeof buf, x);
  out.append(buf, res.ptr);
}

}  // namespace detail::meshio

namespace fs = std::filesystem;
using detail::Reporter;
using namespace detail::meshio;

namespace {

std::string where(const Soup& s, std::size_t p) {
  return s.line[p] > 0 ? "line " + std::to_string(s.line[p]) : "face " + std::to_string(p);
}

TriangleMesh to_mesh(const Soup& s, const Reporter& fail) {
  constexpr auto kMaxIndex = static_cast<std::int64_t>(std::numeric_limits<int>::max());
  const auto nv = static_cast<std::int64_t>(s.V.size());
  if (nv > kMaxIndex) fail.input("too many vertices (" + std::to_string(nv) + ")");
  for (std::size_t v = 0; v < s.V.size(); ++v) {
    if (!s.V[v].allFinite()) {
      fail.input("vertex " + std::to_string(static_cast<std::int64_t>(v) + s.base) +
                 " has a non-finite coordinate");
    }
  }
  std::size_t triangles = 0;
  for (std::size_t p = 0; p < s.polygons(); ++p) {
    const std::size_t n = s.offsets[p + 1] - s.offsets[p];
    if (n < 3) fail.input(where(s, p) + ": face has " + std::to_string(n) + " vertices (< 3)");
    for (std::size_t c = s.offsets[p]; c < s.offsets[p + 1]; ++c) {
      if (s.corners[c] < 0 || s.corners[c] >= nv) {
        fail.input(where(s, p) + ": face references vertex " +
                   std::to_string(s.corners[c] + s.base) + ", but the file has " +
                   std::to_string(nv) + " vertices");
      }
    }
    triangles += n - 2;
  }
  if (triangles == 0) fail.input("no faces");
  if (triangles > static_cast<std::size_t>(kMaxIndex)) fail.input("too many faces");
  TriangleMesh m;
  m.V.resize(nv, 3);
  for (std::int64_t v = 0; v < nv; ++v) m.V.row(v) = s.V[static_cast<std::size_t>(v)].transpose();
  m.F.resize(static_cast<Eigen::Index>(triangles), 3);
  Eigen::Index f = 0;
  for (std::size_t p = 0; p < s.polygons(); ++p) {
    const std::size_t b = s.offsets[p], n = s.offsets[p + 1] - b;
    for (std::size_t k = 1; k + 1 < n; ++k) {  // fan triangulation around the first corner
      m.F.row(f++) << static_cast<int>(s.corners[b]), static_cast<int>(s.corners[b + k]),
          static_cast<int>(s.corners[b + k + 1]);
    }
  }
  return m;
}

void check_writable(const TriangleMesh& m, const Reporter& fail) {
  if (m.V.cols() != 3 || (m.F.rows() > 0 && m.F.cols() != 3))
    fail.input("mesh arrays must be #V by 3 and #F by 3");
  for (Eigen::Index v = 0; v < m.V.rows(); ++v)
    if (!m.V.row(v).allFinite()) fail.input("vertex " + std::to_string(v) + " is not finite");
  for (Eigen::Index f = 0; f < m.F.rows(); ++f)
    for (int c = 0; c < 3; ++c)
      if (m.F(f, c) < 0 || m.F(f, c) >= m.V.rows())
        fail.input("face " + std::to_string(f) + " references missing vertex " +
                   std::to_string(m.F(f, c)));
}

}  // namespace

std::optional<MeshFormat> mesh_format_from_extension(const fs::path& path) {
  const std::string ext = lower(path.extension().string());
  if (ext == ".off") return MeshFormat::Off;
  if (ext == ".obj") return MeshFormat::Obj;
  if (ext == ".ply") return MeshFormat::Ply;
  if (ext == ".stl") return MeshFormat::Stl;
  return std::nullopt;
}

TriangleMesh parse_mesh(std::string_view data, MeshFormat format, const fs::path& name) {
  const Reporter fail{name};
  if (std::all_of(data.begin(), data.end(), [](char c) { return c == '\n' || is_space(c); }))
    fail.io("empty file");
  Soup soup;
  switch (format) {
    case MeshFormat::Off:
      soup = read_off(data, fail);
      break;
    case MeshFormat::Obj:
      soup = read_obj(data, fail);
      break;
    case MeshFormat::Ply:
      soup = read_ply(data, fail);
      break;
    case MeshFormat::Stl:
      soup = read_stl(data, fail);
      break;
  }
  return to_mesh(soup, fail);
}

TriangleMesh read_mesh(const fs::path& path) {
  const Reporter fail{path};
  const std::optional<MeshFormat> format = mesh_format_from_extension(path);
  if (!format)
    fail.io("unknown mesh file extension " + show_token(path.extension().string()) +
            " (expected .off, .obj, .ply or .stl)");
  const std::string data = detail::read_file_bytes(path, fail);
  return parse_mesh(data, *format, path);
}

void write_mesh(const fs::path& path, const TriangleMesh& mesh) {
  const Reporter fail{path};
  const std::string ext = lower(path.extension().string());
  if (ext != ".off" && ext != ".obj" && ext != ".ply") {
    fail.io("cannot write mesh extension " + show_token(path.extension().string()) +
            " (expected .off, .obj or .ply)");
  }
  check_writable(mesh, fail);
  if (ext == ".off")
    write_file_atomic(path, off_text(mesh));
  else if (ext == ".obj")
    write_file_atomic(path, obj_text(mesh));
  else
    write_file_atomic(path, ply_bytes(mesh));
}

}  // namespace vox
