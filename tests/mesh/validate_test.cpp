// SPDX-License-Identifier: GPL-3.0-or-later
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <string>

#include "support/shared_meshes.hpp"
#include "vox/mesh/mesh.hpp"
#include "vox/mesh/primitive.hpp"

namespace vox {
namespace {

namespace fs = std::filesystem;

TriangleMesh make(std::initializer_list<std::array<double, 3>> V,
                  std::initializer_list<std::array<int, 3>> F) {
  TriangleMesh m;
  m.V.resize(static_cast<Eigen::Index>(V.size()), 3);
  m.F.resize(static_cast<Eigen::Index>(F.size()), 3);
  Eigen::Index i = 0;
  for (const auto& v : V) m.V.row(i++) << v[0], v[1], v[2];
  i = 0;
  for (const auto& f : F) m.F.row(i++) << f[0], f[1], f[2];
  return m;
}

TriangleMesh tetra() {
  return make({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}},
              {{0, 2, 1}, {0, 1, 3}, {1, 2, 3}, {0, 3, 2}});
}

TEST(Validate, TetrahedronIsWatertightWithVolumeOneSixth) {
  const MeshReport r = validate(tetra());
  EXPECT_TRUE(r.is_watertight()) << r.defects();
  EXPECT_EQ(r.defects(), "watertight");
  EXPECT_EQ(r.components, 1u);
  EXPECT_TRUE(r.self_intersections_checked);
  EXPECT_NEAR(r.signed_volume, 1.0 / 6.0, 1e-15);
}

TEST(Validate, RemovingAFaceLeavesThreeBoundaryEdges) {
  TriangleMesh m = tetra();
  m.F.conservativeResize(3, 3);
  const MeshReport r = validate(m);
  EXPECT_EQ(r.boundary_edges, 3u);
  EXPECT_FALSE(r.is_closed());
  EXPECT_FALSE(r.is_watertight());
  EXPECT_EQ(r.defects(), "open: 3 boundary edges");
}

TEST(Validate, FlippedFaceGivesThreeInconsistentEdgesAndReversedVolumeSign) {
  TriangleMesh m = tetra();
  m.F.row(2) = Eigen::RowVector3i(1, 3, 2);
  const MeshReport r = validate(m);
  EXPECT_EQ(r.inconsistent_edges, 3u);
  EXPECT_EQ(r.boundary_edges, 0u);
  EXPECT_FALSE(r.is_oriented());
  // Whole mesh inverted: consistent again, negative volume.
  TriangleMesh inv = tetra();
  inv.F.col(1).swap(inv.F.col(2));
  const MeshReport ri = validate(inv);
  EXPECT_EQ(ri.inconsistent_edges, 0u);
  EXPECT_NEAR(ri.signed_volume, -1.0 / 6.0, 1e-15);
}

TEST(Validate, ThreeFacesOnOneEdgeIsNonManifold) {
  // Three triangles hinged on edge (0,1) plus nothing else.
  const TriangleMesh m = make({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}},
                              {{0, 1, 2}, {1, 0, 3}, {1, 0, 4}});
  const MeshReport r = validate(m);
  EXPECT_EQ(r.nonmanifold_edges, 1u);
  EXPECT_EQ(r.boundary_edges, 6u);
  EXPECT_EQ(r.nonmanifold_vertices, 0u);
  EXPECT_FALSE(r.is_manifold());
}

TEST(Validate, TwoTetrahedraTouchingAtAVertexGiveOneNonManifoldVertex) {
  const TriangleMesh a = tetra();
  Eigen::Affine3d mirror = Eigen::Affine3d::Identity();
  mirror.linear() = -Eigen::Matrix3d::Identity();  // point reflection, det −1: faces flipped
  TriangleMesh b = transformed(a, mirror);
  TriangleMesh both = concatenate({a, b});
  // Weld b's vertex 0 (the origin) onto a's.
  for (Eigen::Index f = 4; f < 8; ++f)
    for (int c = 0; c < 3; ++c)
      if (both.F(f, c) == 4) both.F(f, c) = 0;
  const MeshReport r = validate(both);
  EXPECT_EQ(r.nonmanifold_vertices, 1u);
  EXPECT_EQ(r.nonmanifold_edges, 0u);
  EXPECT_EQ(r.boundary_edges, 0u);
  EXPECT_EQ(r.components, 1u);
  EXPECT_NEAR(r.signed_volume, 2.0 / 6.0, 1e-15);
  EXPECT_EQ(r.self_intersections, 0u);  // touching in the shared vertex only
}

TEST(Validate, DegenerateDuplicateAndNonFiniteAreCounted) {
  TriangleMesh m = make({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {2, 0, 0}, {NAN, 0, 0}},
                        {{0, 2, 1},
                         {0, 1, 3},
                         {1, 2, 3},
                         {0, 3, 2},    // tetra
                         {1, 2, 0},    // duplicate of face 0
                         {0, 1, 4},    // collinear
                         {3, 3, 2},    // repeated index
                         {5, 1, 2}});  // non-finite corner
  const MeshReport r = validate(m);
  EXPECT_EQ(r.duplicate_faces, 1u);
  EXPECT_EQ(r.degenerate_faces, 2u);
  EXPECT_EQ(r.nonfinite_vertices, 1u);
  EXPECT_FALSE(r.is_watertight());
  EXPECT_TRUE(std::isfinite(r.signed_volume));
  const std::string d = r.defects();
  EXPECT_NE(d.find("1 duplicate face"), std::string::npos) << d;
  EXPECT_NE(d.find("2 degenerate faces"), std::string::npos) << d;
  EXPECT_NE(d.find("1 non-finite vertex"), std::string::npos) << d;
}

TEST(Validate, InterpenetratingBoxesSelfIntersect) {
  // Two boxes crossing like a plus sign: each face of the thin bar's sides cuts the other.
  const TriangleMesh m = concatenate(
      {box_mesh(Vec3::Zero(), Vec3(2, 0.5, 0.5)), box_mesh(Vec3::Zero(), Vec3(0.5, 2, 0.5))});
  const MeshReport r = validate(m);
  EXPECT_GT(r.self_intersections, 0u);
  EXPECT_EQ(r.components, 2u);
  EXPECT_FALSE(r.is_watertight());
  const MeshReport skipped = validate(m, {.self_intersections = false});
  EXPECT_FALSE(skipped.self_intersections_checked);
  EXPECT_EQ(skipped.self_intersections, 0u);
  EXPECT_EQ(skipped.defects(), "watertight (self-intersections not checked)");
  // Apart, no intersection.
  const TriangleMesh apart = concatenate(
      {box_mesh(Vec3::Zero(), Vec3(2, 0.5, 0.5)), box_mesh(Vec3(0, 0, 3), Vec3(0.5, 2, 0.5))});
  EXPECT_TRUE(validate(apart).is_watertight());
}

TEST(Validate, CoplanarFoldOverAcrossASharedEdgeIntersects) {
  // Two triangles on edge (0,1), both on the same side of it in the same plane.
  const TriangleMesh m = make({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}}, {{0, 1, 2}, {1, 0, 3}});
  EXPECT_EQ(validate(m).self_intersections, 1u);
  const TriangleMesh flat =
      make({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, -1, 0}}, {{0, 1, 2}, {1, 0, 3}});
  EXPECT_EQ(validate(flat).self_intersections, 0u);
}

fs::path shared(const char* name) {
  return fs::path(VOX_SHARED_MESHES) / name;
}

#define SKIP_WITHOUT_SHARED_MESHES() \
  if (!test::have_shared_meshes())   \
  GTEST_SKIP() << "shared meshes not found at " << VOX_SHARED_MESHES

TEST(ValidateShared, GoodMeshesAreWatertight) {
  SKIP_WITHOUT_SHARED_MESHES();
  int checked = 0;
  for (const fs::path& path : test::closed_shared_meshes()) {
    SCOPED_TRACE(path.filename().string());
    const MeshReport r = validate(read_mesh(path));
    EXPECT_TRUE(r.is_watertight()) << r.defects();
    EXPECT_GT(r.signed_volume, 0.0);
    EXPECT_EQ(r.components, 1u);
    ++checked;
  }
  EXPECT_GE(checked, 5);
}

TEST(ValidateShared, OpenCubeHasEightBoundaryEdges) {
  SKIP_WITHOUT_SHARED_MESHES();
  const MeshReport r = validate(read_mesh(shared("bad_open_cube_no_bottom.obj")));
  EXPECT_EQ(r.boundary_edges, 8u);
  EXPECT_TRUE(r.is_manifold());
  EXPECT_TRUE(r.is_oriented());
  EXPECT_EQ(r.self_intersections, 0u);
  EXPECT_FALSE(r.is_watertight());
  EXPECT_EQ(r.defects(), "open: 8 boundary edges");
}

TEST(ValidateShared, JoinedTetrahedraHaveNonManifoldEdgesAndADuplicateFace) {
  SKIP_WITHOUT_SHARED_MESHES();
  const MeshReport r = validate(read_mesh(shared("bad_nonmanifold_edge_joined_tetrahedra.obj")));
  EXPECT_EQ(r.nonmanifold_edges, 3u);
  EXPECT_EQ(r.duplicate_faces, 1u);
  EXPECT_EQ(r.nonmanifold_vertices, 0u);
  EXPECT_EQ(r.boundary_edges, 0u);
  EXPECT_EQ(r.self_intersections, 0u);
  EXPECT_EQ(r.components, 1u);
  EXPECT_FALSE(r.is_watertight());
}

TEST(ValidateShared, HourglassHasOneNonManifoldVertex) {
  SKIP_WITHOUT_SHARED_MESHES();
  const MeshReport r = validate(read_mesh(shared("bad_nonmanifold_vertex_hourglass.obj")));
  EXPECT_EQ(r.nonmanifold_vertices, 1u);
  EXPECT_EQ(r.nonmanifold_edges, 0u);
  EXPECT_EQ(r.boundary_edges, 0u);
  EXPECT_EQ(r.self_intersections, 0u);
  EXPECT_FALSE(r.is_watertight());
}

TEST(ValidateShared, SelfIntersectingLoopIsClosedManifoldButIntersects) {
  SKIP_WITHOUT_SHARED_MESHES();
  const TriangleMesh loop = read_mesh(shared("bad_self_intersecting_loop.obj"));
  const MeshReport r = validate(loop);
  EXPECT_TRUE(r.is_closed());
  EXPECT_TRUE(r.is_manifold());
  EXPECT_TRUE(r.is_oriented());
  EXPECT_GT(r.self_intersections, 0u);
  EXPECT_FALSE(r.is_watertight());
  // Oracle: the triangle-soup path (taken for non-manifold input) counts what CGAL PMP's
  // Surface_mesh path counts. A far-away hourglass makes the whole mesh non-manifold.
  const TriangleMesh hourglass = read_mesh(shared("bad_nonmanifold_vertex_hourglass.obj"));
  Eigen::Affine3d away = Eigen::Affine3d::Identity();
  away.translation() = Vec3(100, 0, 0);
  const MeshReport both = validate(concatenate({loop, transformed(hourglass, away)}));
  EXPECT_EQ(both.nonmanifold_vertices, 1u);
  EXPECT_EQ(both.self_intersections, r.self_intersections);
}

TEST(ValidateShared, IntersectingPartsBoxHasTenComponentsAndIntersections) {
  SKIP_WITHOUT_SHARED_MESHES();
  const MeshReport r = validate(read_mesh(shared("bad_intersecting_parts_box.stl")));
  EXPECT_EQ(r.components, 10u);
  EXPECT_TRUE(r.is_closed());
  EXPECT_TRUE(r.is_manifold());
  EXPECT_GT(r.self_intersections, 0u);
  EXPECT_FALSE(r.is_watertight());
}

}  // namespace
}  // namespace vox
