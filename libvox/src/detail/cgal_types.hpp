// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// \file Every CGAL typedef of libvox, in one private header (compile firewall: no public
/// header includes CGAL). Include only from the few translation units that need CGAL.

#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Surface_mesh.h>

#include <vector>

#include "vox/mesh/mesh.hpp"

namespace vox::detail {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point3 = K::Point_3;
using Vector3 = K::Vector_3;
using Segment3 = K::Segment_3;
using Line3 = K::Line_3;
using Ray3 = K::Ray_3;
using Triangle3 = K::Triangle_3;
using Point2 = K::Point_2;
using SurfaceMesh = CGAL::Surface_mesh<Point3>;

using TriangleList = std::vector<Triangle3>;
using TrianglePrimitive = CGAL::AABB_triangle_primitive<K, TriangleList::const_iterator>;
using TriangleTraits = CGAL::AABB_traits<K, TrianglePrimitive>;
using TriangleTree = CGAL::AABB_tree<TriangleTraits>;

inline Point3 to_point(const Eigen::Vector3d& v) {
  return Point3(v.x(), v.y(), v.z());
}

/// Triangles of a mesh, face order preserved (index f ↔ F.row(f)).
inline TriangleList to_triangles(const TriangleMesh& m) {
  TriangleList t;
  t.reserve(m.num_faces());
  for (Eigen::Index f = 0; f < m.F.rows(); ++f)
    t.emplace_back(to_point(m.V.row(m.F(f, 0))), to_point(m.V.row(m.F(f, 1))),
                   to_point(m.V.row(m.F(f, 2))));
  return t;
}

/// The mesh as a CGAL Surface_mesh (vertex and face order preserved). Faces that
/// Surface_mesh refuses (non-manifold) are skipped; the return says how many.
inline std::size_t to_surface_mesh(const TriangleMesh& m, SurfaceMesh& out) {
  out.clear();
  std::vector<SurfaceMesh::Vertex_index> vs;
  vs.reserve(m.num_vertices());
  for (Eigen::Index v = 0; v < m.V.rows(); ++v)
    vs.push_back(out.add_vertex(Point3(m.V(v, 0), m.V(v, 1), m.V(v, 2))));
  std::size_t skipped = 0;
  for (Eigen::Index f = 0; f < m.F.rows(); ++f) {
    auto fi = out.add_face(vs[m.F(f, 0)], vs[m.F(f, 1)], vs[m.F(f, 2)]);
    if (fi == SurfaceMesh::null_face()) ++skipped;
  }
  return skipped;
}

}  // namespace vox::detail
