// SPDX-License-Identifier: GPL-3.0-or-later
// voxelize_mesh (stabbing) against an independent oracle: CGAL::Side_of_triangle_mesh run
// here on the same index-space mesh, voxel for voxel.
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <CGAL/Side_of_triangle_mesh.h>

#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include "support/shared_meshes.hpp"
#include "support/voxelize_shapes.hpp"

namespace vox {
namespace {

TEST(Stabbing, AxisAlignedBoxOnVoxelCentresIsExact) {
  // Corners at index coordinates 2 and 9: the faces lie on voxel centres, the closed-set rule
  // keeps them. Unit grid, then a dyadic h and origin (the index mapping stays exact).
  const std::vector<GridSpec> specs = {cube_spec(12), cube_spec(12, 0.25, Vec3(-1.5, 2.0, 0.75)),
                                       cube_spec(12, 8.0, Vec3(64.0, -16.0, 1024.0))};
  for (const GridSpec& spec : specs) {
    const Vec3 lo = spec.world(Coord{2, 2, 2}), hi = spec.world(Coord{9, 9, 9});
    for (const TriangleMesh& mesh :
         {box_mesh((lo + hi) / 2, (hi - lo) / 2), subdivided_box(lo, hi, 7)}) {
      const Mask got = voxelize_mesh(mesh, spec);
      Mask want(spec, 0);
      for (int k = 2; k <= 9; ++k)
        for (int j = 2; j <= 9; ++j)
          for (int i = 2; i <= 9; ++i) want.at({i, j, k}) = 1;
      EXPECT_TRUE(same_mask(got, want)) << "h = " << spec.h;
    }
  }
}

TEST(Stabbing, MatchesOracleOnRandomRotatedBoxes) {
  std::mt19937 g(11);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const GridSpec spec = cube_spec(32, 0.1, Vec3(-1.6, -1.5, -1.55));
  for (unsigned seed = 1; seed <= 6; ++seed) {
    const Vec3 c(0.3 * u(g) - 0.15, 0.3 * u(g) - 0.15, 0.3 * u(g) - 0.15);
    const Vec3 half(0.4 + 0.8 * u(g), 0.2 + 0.8 * u(g), 0.3 + 0.8 * u(g));
    const TriangleMesh mesh = box_mesh(c, half, random_rotation(seed));
    EXPECT_TRUE(same_mask(voxelize_mesh(mesh, spec), oracle(mesh, spec))) << "seed " << seed;
  }
}

TEST(Stabbing, MatchesOracleOnRandomRotatedTori) {
  const GridSpec spec = cube_spec(36, 1.0 / 16, Vec3(-1.1, -1.1, -1.1));
  for (unsigned seed = 1; seed <= 4; ++seed) {
    const TriangleMesh mesh =
        torus_mesh(Vec3(0.01 * seed, 0, 0), 0.7, 0.25, 24 + 4 * seed, 12, random_rotation(seed));
    EXPECT_TRUE(same_mask(voxelize_mesh(mesh, spec), oracle(mesh, spec))) << "seed " << seed;
  }
}

TEST(Stabbing, MatchesOracleOnRandomRotatedIcospheres) {
  const GridSpec spec = cube_spec(30, 0.07, Vec3(-1.0, -1.05, -0.99));
  for (unsigned seed = 1; seed <= 4; ++seed) {
    // Rotating a sphere still moves every vertex: the triangles meet the columns differently.
    const Eigen::Affine3d A(random_rotation(seed));
    const TriangleMesh mesh = transformed(icosphere(Vec3::Zero(), 0.9, 3), A);
    EXPECT_TRUE(same_mask(voxelize_mesh(mesh, spec), oracle(mesh, spec))) << "seed " << seed;
  }
}

TEST(Stabbing, MatchesOracleWithVerticesOnColumnsAndCentres) {
  const GridSpec spec = cube_spec(28);
  // Icosphere centred on a voxel centre or off it, vertices rounded to the
  // lattice (1) or to halves: every vertex (q = 1) lies on a column.
  unsigned seed = 0;
  for (const Vec3& c : {Vec3(13, 14, 13), Vec3(13.3, 14.1, 12.8)}) {
    for (double q : {1.0, 0.5}) {
      const TriangleMesh mesh = snapped_icosphere(c, 10.5, 2, q, ++seed);
      EXPECT_TRUE(same_mask(voxelize_mesh(mesh, spec), oracle(mesh, spec)))
          << "q = " << q << " c = " << c.transpose();
    }
  }
  for (const std::array<double, 6>& r : {std::array<double, 6>{6, 6, 6, 6, 6, 6},
                                         {12, 12, 12, 12, 12, 12},
                                         {9, 5, 11, 7, 4, 10},
                                         {3, 12, 8, 2, 12, 6}}) {
    const TriangleMesh mesh = lattice_octahedron(Vec3(13, 14, 13), r);
    EXPECT_TRUE(same_mask(voxelize_mesh(mesh, spec), oracle(mesh, spec))) << "r[0] = " << r[0];
  }
  // Boxes with integer corners, split so that vertices and edges lie on columns.
  for (int n : {1, 2, 3}) {
    const TriangleMesh mesh = subdivided_box(Vec3(3, 4, 5), Vec3(21, 22, 17), n * 3);
    EXPECT_TRUE(same_mask(voxelize_mesh(mesh, spec), oracle(mesh, spec))) << "n = " << n;
  }
  // Unrotated box from the mesh module with corners on half-integers and integers mixed.
  const TriangleMesh box = box_mesh(Vec3(12, 12.5, 13.25), Vec3(7, 6.5, 4.25));
  EXPECT_TRUE(same_mask(voxelize_mesh(box, spec), oracle(box, spec)));
}

TEST(Stabbing, MeshCrossingTheGridBoundaryIsCropped) {
  const GridSpec spec = cube_spec(20, 0.1);
  const TriangleMesh mesh = icosphere(Vec3(0.3, 1.9, 1.0), 0.8, 3);
  const Mask got = voxelize_mesh(mesh, spec);
  EXPECT_GT(count(got), 0u);
  EXPECT_TRUE(same_mask(got, oracle(mesh, spec)));
  // Entirely outside, also far beyond int range in index space: nothing.
  EXPECT_EQ(count(voxelize_mesh(icosphere(Vec3(5, 5, 5), 0.5, 2), spec)), 0u);
  EXPECT_EQ(count(voxelize_mesh(icosphere(Vec3(1e12, 1, 1), 0.5, 2), spec)), 0u);
  EXPECT_EQ(count(voxelize_mesh(icosphere(Vec3(1, -1e12, 1e12), 0.5, 2), spec)), 0u);
  // Spanning far beyond the grid on every side: every centre is inside.
  EXPECT_EQ(count(voxelize_mesh(box_mesh(Vec3(1, 1, 1), Vec3(1e11, 1e11, 1e11)), spec)),
            spec.size());
}

TEST(Stabbing, ReversedInnerShellMakesHollowBall) {
  const GridSpec spec = cube_spec(32);
  const TriangleMesh outer = icosphere(Vec3(15.5, 15.2, 15.7), 13.0, 3);
  const TriangleMesh inner = icosphere(Vec3(15.5, 15.2, 15.7), 7.0, 3);
  const Mask got = voxelize_mesh(concatenate({outer, reversed(inner)}), spec);
  const Mask in_outer = oracle(outer, spec), in_inner = oracle(inner, spec);
  Mask want(spec, 0);
  for (std::size_t v = 0; v < want.size(); ++v) want[v] = in_outer[v] && !in_inner[v];
  EXPECT_GT(count(want), 1000u);
  EXPECT_TRUE(same_mask(got, want));
}

TEST(Stabbing, SameOrientationNestedShellsAreSolidByWinding) {
  const GridSpec spec = cube_spec(32);
  const TriangleMesh outer = icosphere(Vec3(15.5, 15.2, 15.7), 13.0, 3);
  const TriangleMesh inner = icosphere(Vec3(15.5, 15.2, 15.7), 7.0, 3);
  // Parity would hollow it out; the winding number is 2 inside the inner shell.
  EXPECT_TRUE(same_mask(voxelize_mesh(concatenate({outer, inner}), spec), oracle(outer, spec)));
}

TEST(Stabbing, TouchingAndOverlappingShellsGiveTheUnion) {
  const GridSpec spec = cube_spec(24);
  // Two boxes sharing part of the face x = 10 (on voxel centres), a sphere overlapping one.
  const TriangleMesh a = subdivided_box(Vec3(2, 3, 4), Vec3(10, 15, 12), 2);
  const TriangleMesh b = subdivided_box(Vec3(10, 5, 2), Vec3(20, 11, 18), 3);
  const TriangleMesh c = icosphere(Vec3(15, 17, 10), 6.0 * 0.999, 3);
  const Mask got = voxelize_mesh(concatenate({a, b, c}), spec);
  const Mask ma = oracle(a, spec), mb = oracle(b, spec), mc = oracle(c, spec);
  Mask want(spec, 0);
  for (std::size_t v = 0; v < want.size(); ++v) want[v] = ma[v] || mb[v] || mc[v];
  EXPECT_TRUE(same_mask(got, want));
}

TEST(Stabbing, ResultDoesNotDependOnThreadCount) {
  const GridSpec spec = cube_spec(40, 0.05, Vec3(-1, -1, -1));
  const TriangleMesh mesh = torus_mesh(Vec3::Zero(), 0.6, 0.3, 40, 16, random_rotation(7));
  Mask one;
  {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 1);
    one = voxelize_mesh(mesh, spec);
  }
  const Mask many = voxelize_mesh(mesh, spec);
  EXPECT_EQ(one, many);
  EXPECT_GT(count(one), 0u);
}

TEST(PerVoxel, MatchesTheOracle) {
  const GridSpec spec = cube_spec(24, 0.1, Vec3(-1.2, -1.2, -1.2));
  const TriangleMesh mesh = box_mesh(Vec3(0.05, 0, 0), Vec3(0.9, 0.5, 0.7), random_rotation(3));
  const Mask per_voxel = voxelize_mesh(mesh, spec, VoxelizeMethod::PerVoxel);
  EXPECT_TRUE(same_mask(per_voxel, oracle(mesh, spec)));
  EXPECT_TRUE(same_mask(voxelize_mesh(mesh, spec, VoxelizeMethod::Stabbing), per_voxel));
}

TEST(Stabbing, RejectsNonFiniteVerticesAndBadIndices) {
  const GridSpec spec = cube_spec(8);
  TriangleMesh m = box_mesh(Vec3(4, 4, 4), Vec3(2, 2, 2));
  m.V(3, 1) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(voxelize_mesh(m, spec), InvalidInput);
  m = box_mesh(Vec3(4, 4, 4), Vec3(2, 2, 2));
  m.F(5, 2) = 99;
  EXPECT_THROW(voxelize_mesh(m, spec), InvalidInput);
  EXPECT_THROW(voxelize_mesh(box_mesh(Vec3(4, 4, 4), Vec3(2, 2, 2)), GridSpec{{8, 8, 8}, {}, 0.0}),
               InvalidInput);
}

TEST(SharedMeshes, StabbingMatchesOracleOnEveryClosedMesh) {
  if (!test::have_shared_meshes()) GTEST_SKIP() << "no shared meshes at " << VOX_SHARED_MESHES;
  const std::vector<std::filesystem::path> files = test::closed_shared_meshes();
  ASSERT_FALSE(files.empty());
  std::size_t nonempty = 0;
  for (const auto& path : files) {
    const TriangleMesh mesh = read_mesh(path);
    const GridSpec spec = fit_grid(bounding_box(mesh), {.resolution = 32});
    const Mask got = voxelize_mesh(mesh, spec);
    nonempty += count(got) > 0;  // thin parts (a 0.3-unit tube wall) may hold no centre
    EXPECT_TRUE(same_mask(got, oracle(mesh, spec))) << path.filename();
  }
  EXPECT_GE(nonempty + 2, files.size());
}

}  // namespace
}  // namespace vox
