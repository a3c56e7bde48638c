// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Shared by the voxelization tests: the Side_of_triangle_mesh oracle, mask comparison, and
// meshes whose vertices, edges and faces lie on lattice positions (degenerate columns).
#include <gtest/gtest.h>

#include <CGAL/Side_of_triangle_mesh.h>

#include <array>
#include <string>
#include <vector>

#include "detail/cgal_types.hpp"
#include "vox/voxelize/voxelize.hpp"

namespace vox {
namespace {

using Mask = Grid3<std::uint8_t>;

/// The oracle: centre (i,j,k) is in iff Side_of_triangle_mesh says bounded side or boundary,
/// on the mesh mapped to index space by the formula the contract states.
Mask oracle(const TriangleMesh& mesh_ws, const GridSpec& spec) {
  TriangleMesh m = mesh_ws;
  for (Eigen::Index v = 0; v < m.V.rows(); ++v)
    for (int a = 0; a < 3; ++a) m.V(v, a) = (mesh_ws.V(v, a) - spec.origin[a]) / spec.h;
  detail::SurfaceMesh sm;
  EXPECT_EQ(detail::to_surface_mesh(m, sm), 0u);
  CGAL::Side_of_triangle_mesh<detail::SurfaceMesh, detail::K> side(sm);
  Mask out(spec, 0);
  for (int k = 0; k < spec.dims[2]; ++k)
    for (int j = 0; j < spec.dims[1]; ++j)
      for (int i = 0; i < spec.dims[0]; ++i)
        out.at({i, j, k}) = side(detail::Point3(i, j, k)) != CGAL::ON_UNBOUNDED_SIDE;
  return out;
}

std::size_t count(const Mask& m) {
  std::size_t n = 0;
  for (auto v : m.data()) n += v != 0;
  return n;
}

/// Voxel-for-voxel comparison; reports the first few differences.
::testing::AssertionResult same_mask(const Mask& got, const Mask& want) {
  if (!(got.spec() == want.spec())) return ::testing::AssertionFailure() << "specs differ";
  std::size_t diffs = 0;
  std::string where;
  for (std::size_t v = 0; v < got.size(); ++v) {
    if ((got[v] != 0) == (want[v] != 0)) continue;
    if (++diffs <= 5) {
      const Coord c = got.spec().coord(v);
      where += " (" + std::to_string(c.i) + "," + std::to_string(c.j) + "," + std::to_string(c.k) +
               ")=" + std::to_string(got[v]);
    }
  }
  if (diffs == 0) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure()
         << diffs << " voxels differ (of " << count(want) << " expected in):" << where;
}

GridSpec cube_spec(int n, double h = 1.0, Vec3 origin = Vec3::Zero()) {
  return GridSpec{{n, n, n}, origin, h};
}

TriangleMesh reversed(TriangleMesh m) {
  m.F.col(1).swap(m.F.col(2));
  return m;
}

/// Closed box [lo, hi] with every face split into n × n quads (two triangles each),
/// outward oriented. With integer lo, hi and n dividing hi − lo, many vertices and edges lie on
/// voxel centres and columns.
TriangleMesh subdivided_box(const Vec3& lo, const Vec3& hi, int n) {
  std::vector<Vec3> V;
  std::vector<Eigen::Vector3i> F;
  for (int axis = 0; axis < 3; ++axis) {
    for (int side = 0; side < 2; ++side) {
      const int u = (axis + 1) % 3, w = (axis + 2) % 3;  // (u, w, axis) right-handed
      const int base = static_cast<int>(V.size());
      for (int b = 0; b <= n; ++b)
        for (int a = 0; a <= n; ++a) {
          Vec3 p;
          p[axis] = side ? hi[axis] : lo[axis];
          p[u] = lo[u] + (hi[u] - lo[u]) * a / n;
          p[w] = lo[w] + (hi[w] - lo[w]) * b / n;
          V.push_back(p);
        }
      const auto id = [&](int a, int b) { return base + a + (n + 1) * b; };
      for (int b = 0; b < n; ++b)
        for (int a = 0; a < n; ++a) {
          // u × w = +axis: counter-clockwise in (u, w) faces +axis.
          Eigen::Vector3i t0(id(a, b), id(a + 1, b), id(a + 1, b + 1));
          Eigen::Vector3i t1(id(a, b), id(a + 1, b + 1), id(a, b + 1));
          if (!side) {
            std::swap(t0[1], t0[2]);
            std::swap(t1[1], t1[2]);
          }
          F.push_back(t0);
          F.push_back(t1);
        }
    }
  }
  // Weld the shared edge vertices (exact coordinates) so the mesh is closed.
  TriangleMesh m;
  std::vector<Vec3> U;
  std::vector<int> remap(V.size());
  for (std::size_t v = 0; v < V.size(); ++v) {
    std::size_t u = 0;
    while (u < U.size() && U[u] != V[v]) ++u;
    if (u == U.size()) U.push_back(V[v]);
    remap[v] = static_cast<int>(u);
  }
  m.V.resize(static_cast<Eigen::Index>(U.size()), 3);
  for (std::size_t u = 0; u < U.size(); ++u) m.V.row(static_cast<Eigen::Index>(u)) = U[u];
  m.F.resize(static_cast<Eigen::Index>(F.size()), 3);
  for (std::size_t f = 0; f < F.size(); ++f)
    for (int c = 0; c < 3; ++c) m.F(static_cast<Eigen::Index>(f), c) = remap[F[f][c]];
  return m;
}

/// Octahedron with vertices c + r[2a] e_a and c − r[2a+1] e_a. With integer c and r its faces
/// pass through many voxel centres, its edges along lattice diagonals, its vertices on columns;
/// unequal radii make a column enter through an edge and leave through a face interior.
TriangleMesh lattice_octahedron(const Vec3& c, const std::array<double, 6>& r) {
  TriangleMesh m;
  m.V.resize(6, 3);
  for (int a = 0; a < 3; ++a) {
    Vec3 e = Vec3::Zero();
    e[a] = 1;
    m.V.row(2 * a) = c + r[2 * a] * e;
    m.V.row(2 * a + 1) = c - r[2 * a + 1] * e;
  }
  // Vertices: 0 +x, 1 −x, 2 +y, 3 −y, 4 +z, 5 −z.
  m.F.resize(8, 3);
  m.F << 0, 2, 4, 2, 1, 4, 1, 3, 4, 3, 0, 4, 2, 0, 5, 1, 2, 5, 3, 1, 5, 0, 3, 5;
  return m;
}

/// Icosphere, rotated (its mirror symmetries would pair every column's entry and exit), whose
/// vertices are rounded to multiples of `q` index units, so that many of them lie exactly on
/// columns and voxel centres (the coarse edges keep it free of folds).
TriangleMesh snapped_icosphere(const Vec3& c, double r, int subdivisions, double q, unsigned seed) {
  Eigen::Affine3d A = Eigen::Translation3d(c) * Eigen::Affine3d(random_rotation(seed));
  TriangleMesh m = transformed(icosphere(Vec3::Zero(), r, subdivisions), A);
  for (Eigen::Index v = 0; v < m.V.rows(); ++v)
    for (int a = 0; a < 3; ++a) m.V(v, a) = std::round(m.V(v, a) / q) * q;
  return m;
}

}  // namespace
}  // namespace vox
