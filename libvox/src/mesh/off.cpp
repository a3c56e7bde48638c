// SPDX-License-Identifier: GPL-3.0-or-later
// OFF (ASCII; [ST][C][N]OFF header keywords; colours and normals after the coordinates ignored).
#include <cstdint>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "mesh/mesh_formats.hpp"

namespace vox::detail::meshio {

Soup read_off(std::string_view data, const Reporter& fail) {
  Lines lines(data, true);
  std::string_view line;
  std::vector<std::string_view> tok;
  // Header keyword.
  do {
    if (!lines.next(line)) fail.io("no OFF header");
    split(line, tok);
  } while (tok.empty());
  std::string_view kw = tok[0];
  if (kw.substr(0, 2) == "ST") kw.remove_prefix(2);
  if (kw.substr(0, 1) == "C") kw.remove_prefix(1);
  if (kw.substr(0, 1) == "N") kw.remove_prefix(1);
  if (kw == "4OFF" || kw == "nOFF")
    fail.io("only 3-D OFF files are supported, found " + show_token(tok[0]));
  if (kw != "OFF") fail.io("not an OFF file: header keyword is " + show_token(tok[0]));
  std::vector<std::string_view> counts(tok.begin() + 1, tok.end());
  if (!counts.empty() && counts[0] == "BINARY") fail.io("binary OFF is not supported");
  if (counts.empty()) {
    do {
      if (!lines.next(line)) fail.io("truncated: no vertex and face counts after the header");
      split(line, counts);
    } while (counts.empty());
  }
  std::int64_t nv = 0, nf = 0, ne = 0;
  if (counts.size() < 2 || counts.size() > 3 || !parse_int(counts[0], nv) ||
      !parse_int(counts[1], nf) || (counts.size() == 3 && !parse_int(counts[2], ne)) || nv < 0 ||
      nf < 0 || ne < 0) {
    fail.io("line " + std::to_string(lines.line_number()) +
            ": bad counts line (expected 'vertices faces edges')");
  }
  // Data lines: each vertex and each face is one non-empty line.
  std::vector<std::pair<std::string_view, int>> body;
  while (lines.next(line)) {
    split(line, tok);
    if (!tok.empty()) body.emplace_back(line, lines.line_number());
  }
  const auto have = static_cast<std::int64_t>(body.size());
  if (have < nv + nf) {
    fail.io("truncated: header declares " + std::to_string(nv) + " vertices and " +
            std::to_string(nf) + " faces, but the file has only " + std::to_string(have) +
            " data lines");
  }
  if (have > nv + nf) {
    fail.io("line " + std::to_string(body[static_cast<std::size_t>(nv + nf)].second) +
            ": unexpected data after the " + std::to_string(nf) + " declared faces");
  }
  Soup s;
  s.V.reserve(static_cast<std::size_t>(nv));
  for (std::int64_t v = 0; v < nv; ++v) {
    const auto& [text, ln] = body[static_cast<std::size_t>(v)];
    split(text, tok);
    if (tok.size() < 3) fail.io("line " + std::to_string(ln) + ": vertex needs 3 coordinates");
    Vec3 p;
    for (int a = 0; a < 3; ++a) {
      if (!parse_double(tok[a], p[a]))
        fail.io("line " + std::to_string(ln) + ": bad coordinate " + show_token(tok[a]));
    }
    s.V.push_back(p);
  }
  for (std::int64_t f = 0; f < nf; ++f) {
    const auto& [text, ln] = body[static_cast<std::size_t>(nv + f)];
    split(text, tok);
    std::int64_t n = 0;
    if (!parse_int(tok[0], n) || n < 0)
      fail.io("line " + std::to_string(ln) + ": bad face vertex count " + show_token(tok[0]));
    if (static_cast<std::int64_t>(tok.size()) - 1 < n) {
      fail.io("line " + std::to_string(ln) + ": face declares " + std::to_string(n) +
              " vertices but lists " + std::to_string(tok.size() - 1));
    }
    for (std::int64_t k = 1; k <= n; ++k) {
      std::int64_t idx = 0;
      if (!parse_int(tok[static_cast<std::size_t>(k)], idx))
        fail.io("line " + std::to_string(ln) + ": bad vertex index " +
                show_token(tok[static_cast<std::size_t>(k)]));
      s.corners.push_back(idx);
    }
    s.add_polygon(ln);
  }
  return s;
}

std::string off_text(const TriangleMesh& m) {
  std::string out = "OFF\n";
  append_int(out, m.V.rows());
  out += ' ';
  append_int(out, m.F.rows());
  out += " 0\n";
  for (Eigen::Index v = 0; v < m.V.rows(); ++v) {
    for (int a = 0; a < 3; ++a) {
      if (a) out += ' ';
      append_double(out, m.V(v, a));
    }
    out += '\n';
  }
  for (Eigen::Index f = 0; f < m.F.rows(); ++f) {
    out += '3';
    for (int c = 0; c < 3; ++c) {
      out += ' ';
      append_int(out, m.F(f, c));
    }
    out += '\n';
  }
  return out;
}

}  // namespace vox::detail::meshio
