// SPDX-License-Identifier: GPL-3.0-or-later
// OBJ (v and f records; texture and normal indices, groups, materials ignored).
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "mesh/mesh_formats.hpp"

namespace vox::detail::meshio {

Soup read_obj(std::string_view data, const Reporter& fail) {
  Lines lines(data, true);
  std::string_view raw;
  std::string joined;
  std::vector<std::string_view> tok;
  Soup s;
  s.base = 1;
  while (lines.next(raw)) {
    std::string_view line = raw;
    const int ln = lines.line_number();
    // A trailing backslash continues the record on the next line.
    while (!line.empty() && (line.back() == '\\' || (line.back() == '\r' && line.size() > 1 &&
                                                     line[line.size() - 2] == '\\'))) {
      joined.assign(line.substr(0, line.rfind('\\')));
      std::string_view more;
      if (!lines.next(more)) break;
      joined += ' ';
      joined += more;
      line = joined;
    }
    split(line, tok);
    if (tok.empty()) continue;
    const std::string_view kw = tok[0];
    if (kw == "v") {
      if (tok.size() < 4) fail.io("line " + std::to_string(ln) + ": vertex needs 3 coordinates");
      Vec3 p;
      for (int a = 0; a < 3; ++a) {
        if (!parse_double(tok[a + 1], p[a]))
          fail.io("line " + std::to_string(ln) + ": bad coordinate " + show_token(tok[a + 1]));
      }
      s.V.push_back(p);
    } else if (kw == "f" || kw == "fo") {
      const auto nv = static_cast<std::int64_t>(s.V.size());
      for (std::size_t k = 1; k < tok.size(); ++k) {
        const std::string_view t = tok[k].substr(0, tok[k].find('/'));
        std::int64_t idx = 0;
        if (!parse_int(t, idx))
          fail.io("line " + std::to_string(ln) + ": bad vertex index " + show_token(tok[k]));
        if (idx == 0)
          fail.input("line " + std::to_string(ln) + ": vertex index 0 (OBJ indices start at 1)");
        if (idx < 0) {
          if (-idx > nv) {
            fail.input("line " + std::to_string(ln) + ": relative vertex index " +
                       std::to_string(idx) + " refers before the first vertex");
          }
          s.corners.push_back(nv + idx);
        } else {
          s.corners.push_back(idx - 1);
        }
      }
      s.add_polygon(ln);
    }
    // vt, vn, vp, g, o, s, l, p, usemtl, mtllib, ...: not geometry we need.
  }
  return s;
}

std::string obj_text(const TriangleMesh& m) {
  std::string out = "# written by libvox\n";
  for (Eigen::Index v = 0; v < m.V.rows(); ++v) {
    out += 'v';
    for (int a = 0; a < 3; ++a) {
      out += ' ';
      append_double(out, m.V(v, a));
    }
    out += '\n';
  }
  for (Eigen::Index f = 0; f < m.F.rows(); ++f) {
    out += 'f';
    for (int c = 0; c < 3; ++c) {
      out += ' ';
      append_int(out, m.F(f, c) + 1LL);
    }
    out += '\n';
  }
  return out;
}

}  // namespace vox::detail::meshio
