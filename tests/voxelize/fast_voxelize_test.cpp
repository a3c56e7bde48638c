// SPDX-License-Identifier: GPL-3.0-or-later
// The fast rasterizer (VoxelizeMethod::Fast, bytes and bits) against the AABB stabbing and
// against the independent Side_of_triangle_mesh oracle, voxel for voxel, on shapes chosen so
// that columns pass exactly through edges and vertices, on grids whose sizes are not multiples
// of 64, on meshes leaving the grid, and with 1 and 2 threads.
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include "support/shared_meshes.hpp"
#include "support/voxelize_shapes.hpp"

namespace vox {
namespace {

Mask unpack(const BitGrid& bits) {
  Mask m(bits.spec(), 0);
  for (std::size_t v = 0; v < m.size(); ++v) m[v] = bits.test(v);
  return m;
}

/// Fast (bytes), Fast (bits) and Stabbing agree exactly, with 1 and 2 threads; returns the
/// fast mask for a comparison with the oracle.
Mask check_methods(const TriangleMesh& mesh, const GridSpec& spec, const std::string& what) {
  const Mask stab = voxelize_mesh(mesh, spec, VoxelizeMethod::Stabbing);
  Mask fast;
  for (int threads : {1, 2}) {
    const tbb::global_control limit(tbb::global_control::max_allowed_parallelism,
                                    static_cast<std::size_t>(threads));
    fast = voxelize_mesh(mesh, spec, VoxelizeMethod::Fast);
    EXPECT_TRUE(same_mask(fast, stab)) << what << ", " << threads << " threads (bytes)";
    const BitGrid bits = voxelize_mesh_bits(mesh, spec, VoxelizeMethod::Fast);
    EXPECT_EQ(bits.spec(), spec);
    EXPECT_TRUE(same_mask(unpack(bits), stab)) << what << ", " << threads << " threads (bits)";
    // No bit beyond the grid in the last word.
    if (spec.size() % 64) {
      EXPECT_EQ(bits.words().back() >> (spec.size() % 64), 0u) << what;
    }
  }
  return fast;
}

TEST(FastVoxelize, MatchesStabbingAndOracleOnRotatedBoxes) {
  std::mt19937 g(5);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  // 37 × 29 × 41: no axis a multiple of 64 or of 8 (slab size).
  const GridSpec spec{{37, 29, 41}, Vec3(-1.8, -1.4, -2.0), 0.1};
  for (unsigned seed = 1; seed <= 6; ++seed) {
    const Vec3 c(0.3 * u(g) - 0.15, 0.3 * u(g) - 0.15, 0.3 * u(g) - 0.15);
    const Vec3 half(0.4 + 0.8 * u(g), 0.2 + 0.8 * u(g), 0.3 + 0.8 * u(g));
    const TriangleMesh mesh = box_mesh(c, half, random_rotation(seed + 100));
    const Mask fast = check_methods(mesh, spec, "box " + std::to_string(seed));
    EXPECT_TRUE(same_mask(fast, oracle(mesh, spec))) << "seed " << seed;
    EXPECT_GT(count(fast), 0u);
  }
}

TEST(FastVoxelize, MatchesStabbingAndOracleOnToriAndIcospheres) {
  const GridSpec spec{{45, 38, 33}, Vec3(-1.1, -1.1, -1.0), 1.0 / 16};
  for (unsigned seed = 1; seed <= 3; ++seed) {
    const TriangleMesh torus =
        torus_mesh(Vec3(0.02 * seed, 0, 0), 0.65, 0.25, 20 + 6 * seed, 10, random_rotation(seed));
    EXPECT_TRUE(same_mask(check_methods(torus, spec, "torus"), oracle(torus, spec)));
    const TriangleMesh ball =
        transformed(icosphere(Vec3::Zero(), 0.95, 3), Eigen::Affine3d(random_rotation(seed + 7)));
    EXPECT_TRUE(same_mask(check_methods(ball, spec, "icosphere"), oracle(ball, spec)));
  }
}

TEST(FastVoxelize, MatchesOnLatticeSnappedMeshes) {
  // Vertices on integer and half-integer positions: columns through edges and vertices,
  // faces through voxel centres, faces containing whole columns (box faces y = j).
  const GridSpec spec = cube_spec(28);
  unsigned seed = 0;
  for (const Vec3& c : {Vec3(13, 14, 13), Vec3(13.3, 14.1, 12.8), Vec3(13.5, 13.5, 13.5)})
    for (double q : {1.0, 0.5}) {
      const TriangleMesh mesh = snapped_icosphere(c, 10.5, 2, q, ++seed);
      EXPECT_TRUE(same_mask(check_methods(mesh, spec, "snapped"), oracle(mesh, spec)))
          << "q = " << q << " c = " << c.transpose();
    }
  for (const std::array<double, 6>& r :
       {std::array<double, 6>{6, 6, 6, 6, 6, 6}, {9, 5, 11, 7, 4, 10}, {3, 12, 8, 2, 12, 6}}) {
    const TriangleMesh mesh = lattice_octahedron(Vec3(13, 14, 13), r);
    EXPECT_TRUE(same_mask(check_methods(mesh, spec, "octahedron"), oracle(mesh, spec)));
  }
  for (int n : {1, 2, 3}) {
    const TriangleMesh mesh = subdivided_box(Vec3(3, 4, 5), Vec3(21, 22, 17), n * 3);
    EXPECT_TRUE(same_mask(check_methods(mesh, spec, "box"), oracle(mesh, spec))) << n;
  }
  const TriangleMesh half_box = box_mesh(Vec3(12, 12.5, 13.25), Vec3(7, 6.5, 4.25));
  EXPECT_TRUE(same_mask(check_methods(half_box, spec, "half box"), oracle(half_box, spec)));
}

TEST(FastVoxelize, MeshesTouchingOrLeavingTheGrid) {
  // 70 voxels along x: rows span two 64-bit words and straddle word boundaries.
  const GridSpec spec{{70, 23, 19}, Vec3::Zero(), 0.1};
  for (const Vec3& c :
       {Vec3(0.2, 1.1, 0.9), Vec3(6.8, 0.0, 0.9), Vec3(3.5, 1.1, 1.8), Vec3(3.5, 2.2, 0.0)}) {
    const TriangleMesh mesh = icosphere(c, 0.8, 3);
    const Mask fast = check_methods(mesh, spec, "leaving");
    EXPECT_GT(count(fast), 0u);
    EXPECT_TRUE(same_mask(fast, oracle(mesh, spec))) << c.transpose();
  }
  // A box whose faces lie exactly on the grid's first and last centres (touching).
  const TriangleMesh touching = box_mesh(Vec3(3.45, 1.1, 0.9), Vec3(3.45, 1.1, 0.9));
  EXPECT_TRUE(same_mask(check_methods(touching, spec, "touching"), oracle(touching, spec)));
  // Far away and huge: nothing, everything.
  EXPECT_EQ(count(check_methods(icosphere(Vec3(1e12, 1, 1), 0.5, 2), spec, "far")), 0u);
  EXPECT_EQ(count(check_methods(box_mesh(Vec3(1, 1, 1), Vec3(1e11, 1e11, 1e11)), spec, "huge")),
            spec.size());
}

TEST(FastVoxelize, NestedAndTouchingShellsByWinding) {
  const GridSpec spec = cube_spec(33);
  const TriangleMesh outer = icosphere(Vec3(15.5, 15.2, 15.7), 13.0, 3);
  const TriangleMesh inner = icosphere(Vec3(15.5, 15.2, 15.7), 7.0, 3);
  check_methods(concatenate({outer, reversed(inner)}), spec, "hollow");
  check_methods(concatenate({outer, inner}), spec, "nested");
  const TriangleMesh a = subdivided_box(Vec3(2, 3, 4), Vec3(10, 15, 12), 2);
  const TriangleMesh b = subdivided_box(Vec3(10, 5, 2), Vec3(20, 11, 18), 3);
  check_methods(concatenate({a, b}), spec, "touching boxes");
}

TEST(FastVoxelize, TinyAndEmptyGrids) {
  const TriangleMesh mesh = box_mesh(Vec3(1, 1, 1), Vec3(0.7, 0.7, 0.7));
  for (const GridSpec& spec :
       {GridSpec{{1, 1, 1}, Vec3(1, 1, 1), 1.0}, GridSpec{{3, 2, 1}, Vec3::Zero(), 1.0},
        GridSpec{{0, 4, 4}, Vec3::Zero(), 1.0}}) {
    const Mask fast = check_methods(mesh, spec, "tiny");
    EXPECT_TRUE(same_mask(fast, oracle(mesh, spec)));
  }
}

TEST(FastVoxelize, BitsOfStabbingAndPerVoxelAreTheirMasks) {
  const GridSpec spec{{21, 19, 17}, Vec3(-1.1, -1.0, -0.9), 0.11};
  const TriangleMesh mesh = box_mesh(Vec3(0.05, 0, 0), Vec3(0.9, 0.5, 0.7), random_rotation(3));
  for (VoxelizeMethod m : {VoxelizeMethod::Stabbing, VoxelizeMethod::PerVoxel})
    EXPECT_TRUE(same_mask(unpack(voxelize_mesh_bits(mesh, spec, m)), voxelize_mesh(mesh, spec, m)));
}

TEST(SharedMeshes, FastMatchesStabbingAndOracleOnEveryClosedMesh) {
  if (!test::have_shared_meshes()) GTEST_SKIP() << "no shared meshes at " << VOX_SHARED_MESHES;
  const std::vector<std::filesystem::path> files = test::closed_shared_meshes();
  ASSERT_FALSE(files.empty());
  for (const auto& path : files) {
    const TriangleMesh mesh = read_mesh(path);
    // 45: not a multiple of 8 or 64; the mesh fills the grid up to one voxel of padding.
    const GridSpec spec = fit_grid(bounding_box(mesh), {.resolution = 45});
    const Mask fast = check_methods(mesh, spec, path.filename().string());
    EXPECT_TRUE(same_mask(fast, oracle(mesh, spec))) << path.filename();
  }
}

}  // namespace
}  // namespace vox
