// SPDX-License-Identifier: GPL-3.0-or-later
// Mesh families and corner normals (vox/mesh/remesh.hpp, OpenMesh): Loop subdivision of an
// icosahedron against face counts and Loop's analytic limit position, quadric decimation against
// the target count and the input's own vertices (half-edge collapses move none), corner normals
// against brute-force angle-weighted sums and symmetric solids.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>
#include <string>
#include <vector>

#include "vox/mesh/mesh.hpp"
#include "vox/mesh/primitive.hpp"
#include "vox/mesh/remesh.hpp"

namespace vox {
namespace {

Vec3 vertex(const TriangleMesh& m, int v) {
  return m.V.row(v).transpose();
}

/// Loop's limit position of an icosahedron vertex (valence 5, on the unit sphere), as a radius:
/// v∞ = (ω·v + Σ neighbours) / (ω + n) with ω = 3 / (8β), β = (5/8 − (3/8 + cos(2π/n)/4)²) / n
/// (Loop 1987, the weights OpenMesh's LoopT uses); every neighbour has v·u = 1/√5.
double loop_limit_radius_icosahedron() {
  const double n = 5;
  const double c = 3.0 / 8.0 + std::cos(2 * M_PI / n) / 4.0;
  const double beta = (5.0 / 8.0 - c * c) / n;
  const double omega = 3.0 / (8.0 * beta);
  return (omega + n / std::sqrt(5.0)) / (omega + n);
}

TEST(SubdivideLoop, IcosahedronQuadruplesFacesStaysWatertightAndConverges) {
  const TriangleMesh ico = icosphere(Vec3::Zero(), 1.0, 0);
  ASSERT_EQ(ico.num_faces(), 20u);
  const double r_limit = loop_limit_radius_icosahedron();
  TriangleMesh previous = ico;
  double previous_move = 1.0, previous_error = 1.0;
  for (int k = 1; k <= 5; ++k) {
    SCOPED_TRACE(k);
    const TriangleMesh m = subdivide_loop(ico, k, "icosahedron");
    EXPECT_EQ(m.num_faces(), 20u << (2 * k));
    EXPECT_EQ(m.num_vertices(), m.num_faces() / 2 + 2);  // closed genus 0: V = F/2 + 2
    const MeshReport rep = validate(m);
    EXPECT_TRUE(rep.is_watertight()) << rep.defects();
    EXPECT_GT(rep.signed_volume, 0);
    // Every vertex near the sphere through the limit points of the icosahedron's vertices (the
    // limit surface's outermost points; its innermost, mid-face, are 1.2 % further in): the
    // excess above it shrinks about 4× per step (measured 0.062, 0.013, 0.0026, 0.0005, 0.0001).
    const double excess = 0.07 / std::pow(4.0, k - 1);
    for (std::size_t v = 0; v < m.num_vertices(); ++v) {
      const double r = vertex(m, static_cast<int>(v)).norm();
      EXPECT_GT(r, r_limit - 0.01) << "vertex " << v;
      EXPECT_LT(r, r_limit + excess) << "vertex " << v;
    }
    // The vertices of the previous level keep their indices and move less at each step
    // (geometric convergence to their limit points).
    double move = 0;
    for (std::size_t v = 0; v < previous.num_vertices(); ++v)
      move = std::max(
          move, (vertex(m, static_cast<int>(v)) - vertex(previous, static_cast<int>(v))).norm());
    EXPECT_LT(move, 0.6 * previous_move);
    previous_move = move;
    previous = m;
    // The original 12 vertices stay on their rays and approach Loop's limit point.
    for (int v = 0; v < 12; ++v) {
      const Vec3 p = vertex(m, v), p0 = vertex(ico, v);
      EXPECT_LT(p.normalized().cross(p0).norm(), 1e-12) << "vertex " << v << " left its ray";
    }
    const double err = std::abs(vertex(m, 0).norm() - r_limit);
    EXPECT_LT(err, previous_error);
    previous_error = err;
  }
  EXPECT_LT(previous_error, 1e-3);
}

TEST(SubdivideLoop, ZeroIterationsIsTheSameMeshAndLimitsAreChecked) {
  const TriangleMesh ico = icosphere(Vec3::Zero(), 1.0, 0);
  const TriangleMesh same = subdivide_loop(ico, 0);
  EXPECT_EQ(same.V, ico.V);
  EXPECT_EQ(same.F, ico.F);
  EXPECT_THROW(subdivide_loop(ico, -1), InvalidInput);
  EXPECT_THROW(subdivide_loop(ico, 9), InvalidInput);
  try {
    subdivide_loop(icosphere(Vec3::Zero(), 1.0, 5), 8, "big");  // 20480·4^8 faces
    FAIL() << "no error";
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("'big'"), std::string::npos) << e.what();
  }
}

TEST(SubdivideLoop, OpenMeshKeepsItsBoundaryManifold) {
  // A box without its last two triangles (one side): open, manifold, oriented.
  TriangleMesh box = box_mesh(Vec3::Zero(), Vec3(1, 1, 1));
  box.F.conservativeResize(10, 3);
  const MeshReport in = validate(box);
  ASSERT_EQ(in.boundary_edges, 4u);
  const TriangleMesh m = subdivide_loop(box, 2, "open box");
  EXPECT_EQ(m.num_faces(), 160u);
  const MeshReport rep = validate(m);
  EXPECT_EQ(rep.boundary_edges, 16u);  // each boundary edge split in two per step
  EXPECT_TRUE(rep.is_manifold() && rep.is_oriented()) << rep.defects();
}

TEST(SubdivideLoop, RefusesWhatAHalfEdgeStructureCannotHold) {
  // Two tetrahedra sharing one edge: a non-manifold edge.
  TriangleMesh m;
  m.V.resize(6, 3);
  m.V << 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 0, -1, 0, 0, 0, -1;
  m.F.resize(8, 3);
  m.F << 0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3,  // tetrahedron 0 1 2 3
      0, 1, 4, 0, 5, 1, 0, 4, 5, 1, 5, 4;     // tetrahedron 0 1 4 5 (shares edge 0-1)
  ASSERT_FALSE(validate(m).is_manifold());
  for (auto call : {+[](const TriangleMesh& x) { (void)subdivide_loop(x, 1, "joined"); },
                    +[](const TriangleMesh& x) { (void)decimate_quadric(x, 4, "joined"); },
                    +[](const TriangleMesh& x) { (void)corner_normals(x, 60, "joined"); }}) {
    try {
      call(m);
      ADD_FAILURE() << "no error";
    } catch (const InvalidInput& e) {
      const std::string w = e.what();
      EXPECT_NE(w.find("'joined'"), std::string::npos) << w;
      EXPECT_NE(w.find("non-manifold edge"), std::string::npos) << w;
    }
  }
}

TEST(DecimateQuadric, ReachesTheTargetStaysWatertightAndKeepsInputVertices) {
  const TriangleMesh sphere = icosphere(Vec3(0.5, -0.25, 1), 2.0, 4);  // 5120 faces
  std::set<std::array<double, 3>> input;
  for (std::size_t v = 0; v < sphere.num_vertices(); ++v)
    input.insert({sphere.V(v, 0), sphere.V(v, 1), sphere.V(v, 2)});
  for (std::size_t target : {2000u, 500u, 100u}) {
    SCOPED_TRACE(target);
    const TriangleMesh m = decimate_quadric(sphere, target, "icosphere");
    EXPECT_LE(m.num_faces(), target);
    EXPECT_GE(m.num_faces() + 1, target);  // one collapse removes two faces
    const MeshReport rep = validate(m);
    EXPECT_TRUE(rep.is_watertight()) << rep.defects();
    EXPECT_EQ(m.num_vertices(), m.num_faces() / 2 + 2);
    for (std::size_t v = 0; v < m.num_vertices(); ++v)
      EXPECT_TRUE(input.count({m.V(v, 0), m.V(v, 1), m.V(v, 2)})) << "vertex " << v << " moved";
    // Inscribed in the sphere, and not far inside it at 2000 faces (volume within 1 %).
    const double ball = 4.0 / 3.0 * M_PI * 8.0;
    EXPECT_LT(rep.signed_volume, ball);
    if (target == 2000) {
      EXPECT_GT(rep.signed_volume, 0.99 * ball);
    }
  }
}

TEST(DecimateQuadric, SmallMeshUnchangedAndTargetChecked) {
  const TriangleMesh ico = icosphere(Vec3::Zero(), 1.0, 1);  // 80 faces
  const TriangleMesh same = decimate_quadric(ico, 80);
  EXPECT_EQ(same.V, ico.V);
  EXPECT_EQ(same.F, ico.F);
  EXPECT_THROW(decimate_quadric(ico, 3), InvalidInput);
  const TriangleMesh tet = decimate_quadric(ico, 4, "to a tetrahedron");
  EXPECT_LE(tet.num_faces(), 8u);  // the link condition stops collapses near the end
  EXPECT_TRUE(validate(tet).is_watertight()) << validate(tet).defects();
}

/// Brute-force angle-weighted vertex normals (no creases): normalize(Σ angle·face normal).
std::vector<Vec3> brute_vertex_normals(const TriangleMesh& m) {
  std::vector<Vec3> n(m.num_vertices(), Vec3::Zero());
  for (std::size_t f = 0; f < m.num_faces(); ++f) {
    const Vec3 a = vertex(m, m.F(f, 0)), b = vertex(m, m.F(f, 1)), c = vertex(m, m.F(f, 2));
    const Vec3 fn = (b - a).cross(c - a).normalized();
    for (int i = 0; i < 3; ++i) {
      const Vec3 p = vertex(m, m.F(f, i));
      const Vec3 e1 = vertex(m, m.F(f, (i + 1) % 3)) - p, e2 = vertex(m, m.F(f, (i + 2) % 3)) - p;
      n[m.F(f, i)] += std::acos(e1.normalized().dot(e2.normalized())) * fn;
    }
  }
  for (auto& v : n) v.normalize();
  return n;
}

TEST(CornerNormals, SmoothMeshGivesAngleWeightedVertexNormals) {
  for (const TriangleMesh& m :
       {icosphere(Vec3::Zero(), 1.0, 0), icosphere(Vec3(1, 2, 3), 0.5, 2),
        ellipsoid_mesh(Vec3::Zero(), Vec3(1, 0.6, 0.4), 3, rotation(Vec3(1, 1, 0), 0.4)),
        torus_mesh(Vec3::Zero(), 1.0, 0.4, 24, 12)}) {
    const auto brute = brute_vertex_normals(m);
    const auto cn = corner_normals(m);
    ASSERT_EQ(cn.size(), m.num_faces());
    for (std::size_t f = 0; f < m.num_faces(); ++f)
      for (int i = 0; i < 3; ++i)
        EXPECT_LT((cn[f][i] - brute[m.F(f, i)]).norm(), 1e-12) << "face " << f << " corner " << i;
  }
  // The icosahedron's vertex normals are radial (symmetry).
  const TriangleMesh ico = icosphere(Vec3::Zero(), 1.0, 0);
  const auto cn = corner_normals(ico);
  for (std::size_t f = 0; f < ico.num_faces(); ++f)
    for (int i = 0; i < 3; ++i) EXPECT_LT((cn[f][i] - vertex(ico, ico.F(f, i))).norm(), 1e-12);
}

TEST(CornerNormals, CreasesKeepFlatFacesFlat) {
  // Cube: every edge a 90° crease, so each corner normal is its face's normal.
  const TriangleMesh box = box_mesh(Vec3(1, 1, 1), Vec3(1, 0.5, 2), rotation(Vec3(1, 2, 3), 0.3));
  const auto cn = corner_normals(box);
  for (std::size_t f = 0; f < box.num_faces(); ++f) {
    const Vec3 a = vertex(box, box.F(f, 0)), b = vertex(box, box.F(f, 1)),
               c = vertex(box, box.F(f, 2));
    const Vec3 fn = (b - a).cross(c - a).normalized();
    for (int i = 0; i < 3; ++i) EXPECT_LT((cn[f][i] - fn).norm(), 1e-12) << f << " " << i;
  }
  // Without creases (180°) the cube's corners get the angle-weighted vertex normals.
  const auto smooth = corner_normals(box, 180.0);
  const auto brute = brute_vertex_normals(box);
  for (std::size_t f = 0; f < box.num_faces(); ++f)
    for (int i = 0; i < 3; ++i) EXPECT_LT((smooth[f][i] - brute[box.F(f, i)]).norm(), 1e-12);
  // Cylinder: the side is smooth (radial normals at the rim), the caps flat (axis normals).
  const TriangleMesh cyl = cylinder_mesh(Vec3::Zero(), 1.0, 1.0, 32);
  const auto cc = corner_normals(cyl);
  for (std::size_t f = 0; f < cyl.num_faces(); ++f) {
    const Vec3 a = vertex(cyl, cyl.F(f, 0)), b = vertex(cyl, cyl.F(f, 1)),
               c = vertex(cyl, cyl.F(f, 2));
    const Vec3 fn = (b - a).cross(c - a).normalized();
    const bool cap = std::abs(std::abs(fn.z()) - 1) < 1e-12;
    for (int i = 0; i < 3; ++i) {
      const Vec3 p = vertex(cyl, cyl.F(f, i));
      const Vec3 want = cap ? fn : Vec3(p.x(), p.y(), 0).normalized();
      if (!cap && std::hypot(p.x(), p.y()) < 0.5) continue;  // a side face has no centre vertex
      EXPECT_LT((cc[f][i] - want).norm(), 1e-9) << "face " << f << " corner " << i;
    }
  }
}

}  // namespace
}  // namespace vox
