// SPDX-License-Identifier: GPL-3.0-or-later
// STL (binary or ASCII); corners with the same position are welded.
#include <algorithm>
#include <bit>
#include <cctype>
#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "mesh/mesh_formats.hpp"

namespace vox::detail::meshio {

namespace {

std::uint32_t from_le(std::uint32_t v) {
  if constexpr (std::endian::native == std::endian::big)
    v = (v >> 24) | ((v >> 8) & 0xff00u) | ((v << 8) & 0xff0000u) | (v << 24);
  return v;
}

void weld_corner(Soup& s, std::unordered_map<std::string, std::int64_t>& ids, const Vec3& p) {
  // Key: the bit patterns of the three doubles (-0.0 folded into +0.0: same position).
  char key[24];
  for (int a = 0; a < 3; ++a) {
    const double x = p[a] == 0.0 ? 0.0 : p[a];
    std::memcpy(key + 8 * a, &x, 8);
  }
  const auto [it, inserted] =
      ids.try_emplace(std::string(key, sizeof key), static_cast<std::int64_t>(s.V.size()));
  if (inserted) s.V.push_back(p);
  s.corners.push_back(it->second);
}

Soup read_stl_binary(std::string_view data, const Reporter& fail) {
  std::uint32_t n = 0;
  std::memcpy(&n, data.data() + 80, 4);
  n = from_le(n);
  const std::uint64_t need = 84 + 50ull * n;
  if (data.size() < need) {
    fail.io("truncated binary STL: header declares " + std::to_string(n) + " triangles (" +
            std::to_string(need) + " bytes), file has " + std::to_string(data.size()) + " bytes");
  }
  if (data.size() > need) {
    fail.io("binary STL has " + std::to_string(data.size() - need) +
            " unexpected bytes after the " + std::to_string(n) + " declared triangles");
  }
  Soup s;
  std::unordered_map<std::string, std::int64_t> ids;
  ids.reserve(n);
  for (std::uint32_t t = 0; t < n; ++t) {
    const char* rec = data.data() + 84 + 50ull * t;
    for (int c = 0; c < 3; ++c) {
      Vec3 p;
      for (int a = 0; a < 3; ++a) {
        std::uint32_t bits = 0;
        std::memcpy(&bits, rec + 12 + 12 * c + 4 * a, 4);
        bits = from_le(bits);
        p[a] = static_cast<double>(std::bit_cast<float>(bits));
      }
      weld_corner(s, ids, p);
    }
    s.add_polygon(0);
  }
  return s;
}

Soup read_stl_ascii(std::string_view data, const Reporter& fail) {
  Lines lines(data, false);
  std::string_view line;
  std::vector<std::string_view> tok;
  Soup s;
  std::unordered_map<std::string, std::int64_t> ids;
  enum class State { Start, InSolid, InFacet, InLoop, AfterLoop };
  State state = State::Start;
  std::size_t loop_corners = 0;
  while (lines.next(line)) {
    split(line, tok);
    if (tok.empty()) continue;
    const int ln = lines.line_number();
    const std::string kw = lower(tok[0]);
    auto bad = [&](const std::string& what) {
      fail.io("line " + std::to_string(ln) + ": " + what);
    };
    switch (state) {
      case State::Start:
        if (kw != "solid") bad("expected 'solid', found " + show_token(tok[0]));
        state = State::InSolid;
        break;
      case State::InSolid:
        if (kw == "endsolid") {
          state = State::Start;
        } else if (kw == "facet") {
          state = State::InFacet;
        } else {
          bad("expected 'facet' or 'endsolid', found " + show_token(tok[0]));
        }
        break;
      case State::InFacet:
        if (kw != "outer" || tok.size() < 2 || lower(tok[1]) != "loop")
          bad("expected 'outer loop'");
        state = State::InLoop;
        loop_corners = 0;
        break;
      case State::InLoop:
        if (kw == "vertex") {
          if (tok.size() != 4) bad("vertex needs 3 coordinates");
          Vec3 p;
          for (int a = 0; a < 3; ++a)
            if (!parse_double(tok[a + 1], p[a])) bad("bad coordinate " + show_token(tok[a + 1]));
          weld_corner(s, ids, p);
          ++loop_corners;
        } else if (kw == "endloop") {
          if (loop_corners < 3)
            bad("facet has " + std::to_string(loop_corners) + " vertices (< 3)");
          s.add_polygon(ln);
          state = State::AfterLoop;
        } else {
          bad("expected 'vertex' or 'endloop', found " + show_token(tok[0]));
        }
        break;
      case State::AfterLoop:
        if (kw != "endfacet") bad("expected 'endfacet', found " + show_token(tok[0]));
        state = State::InSolid;
        break;
    }
  }
  if (state != State::Start) {
    fail.io("truncated ASCII STL: file ends inside a solid (after " + std::to_string(s.polygons()) +
            " facets)");
  }
  return s;
}

}  // namespace

Soup read_stl(std::string_view data, const Reporter& fail) {
  // A binary STL's 80-byte header may itself start with "solid": decide by the declared size
  // first, then by whether the start of the file is text.
  if (data.size() >= 84) {
    std::uint32_t n = 0;
    std::memcpy(&n, data.data() + 80, 4);
    n = from_le(n);
    if (data.size() == 84 + 50ull * n) return read_stl_binary(data, fail);
  }
  std::size_t i = 0;
  while (i < data.size() && (is_space(data[i]) || data[i] == '\n')) ++i;
  const bool starts_solid = lower(data.substr(i, 5)) == "solid";
  bool text = true;
  for (std::size_t k = 0; k < std::min<std::size_t>(data.size(), 512); ++k) {
    const auto c = static_cast<unsigned char>(data[k]);
    if (c == 0 || (c < 32 && !std::isspace(c))) text = false;
  }
  if (starts_solid && text) return read_stl_ascii(data, fail);
  if (data.size() < 84)
    fail.io("truncated binary STL: " + std::to_string(data.size()) + " bytes (< 84)");
  return read_stl_binary(data, fail);
}

}  // namespace vox::detail::meshio
