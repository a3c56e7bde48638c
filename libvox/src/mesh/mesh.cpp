// SPDX-License-Identifier: GPL-3.0-or-later
// TriangleMesh utilities that need no CGAL: bounding box, transforms, concatenation and the
// MeshReport summary. Validation itself (CGAL) is in validate.cpp, file I/O in mesh_io.cpp.
#include <string>
#include <vector>

#include "vox/mesh/mesh.hpp"

namespace vox {

bool MeshReport::is_watertight() const {
  return faces > 0 && is_closed() && is_manifold() && is_oriented() && nonfinite_vertices == 0 &&
         degenerate_faces == 0 && duplicate_faces == 0 && self_intersections == 0;
}

std::string MeshReport::defects() const {
  std::vector<std::string> parts;
  auto add = [&](std::size_t n, const char* singular, const char* plural) {
    if (n) parts.push_back(std::to_string(n) + " " + (n == 1 ? singular : plural));
  };
  if (faces == 0) parts.emplace_back("no faces");
  if (boundary_edges) {
    parts.push_back("open: " + std::to_string(boundary_edges) +
                    (boundary_edges == 1 ? " boundary edge" : " boundary edges"));
  }
  add(nonmanifold_edges, "non-manifold edge", "non-manifold edges");
  add(nonmanifold_vertices, "non-manifold vertex", "non-manifold vertices");
  add(inconsistent_edges, "inconsistently oriented edge", "inconsistently oriented edges");
  add(nonfinite_vertices, "non-finite vertex", "non-finite vertices");
  add(degenerate_faces, "degenerate face", "degenerate faces");
  add(duplicate_faces, "duplicate face", "duplicate faces");
  add(self_intersections, "self-intersecting face pair", "self-intersecting face pairs");
  if (parts.empty())
    return self_intersections_checked ? "watertight"
                                      : "watertight (self-intersections not checked)";
  std::string out;
  for (std::size_t n = 0; n < parts.size(); ++n) {
    if (n) out += "; ";
    out += parts[n];
  }
  return out;
}

Eigen::AlignedBox3d bounding_box(const TriangleMesh& mesh) {
  Eigen::AlignedBox3d box;  // empty
  for (Eigen::Index v = 0; v < mesh.V.rows(); ++v) box.extend(Vec3(mesh.V.row(v).transpose()));
  return box;
}

TriangleMesh transformed(const TriangleMesh& mesh, const Eigen::Affine3d& A) {
  TriangleMesh out;
  out.V.resize(mesh.V.rows(), 3);
  for (Eigen::Index v = 0; v < mesh.V.rows(); ++v)
    out.V.row(v) = (A * Vec3(mesh.V.row(v).transpose())).transpose();
  out.F = mesh.F;
  // A reflection turns an outward-oriented mesh inside out; swapping two corners restores it.
  if (A.linear().determinant() < 0) out.F.col(1).swap(out.F.col(2));
  return out;
}

TriangleMesh concatenate(const std::vector<TriangleMesh>& meshes) {
  Eigen::Index nv = 0, nf = 0;
  for (const auto& m : meshes) {
    nv += m.V.rows();
    nf += m.F.rows();
  }
  TriangleMesh out;
  out.V.resize(nv, 3);
  out.F.resize(nf, 3);
  Eigen::Index v0 = 0, f0 = 0;
  for (const auto& m : meshes) {
    if (m.V.rows()) out.V.middleRows(v0, m.V.rows()) = m.V;
    if (m.F.rows()) out.F.middleRows(f0, m.F.rows()) = m.F.array() + static_cast<int>(v0);
    v0 += m.V.rows();
    f0 += m.F.rows();
  }
  return out;
}

}  // namespace vox
