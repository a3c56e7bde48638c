// SPDX-License-Identifier: GPL-3.0-or-later
// fit_grid, rasterize, components6 and voxelize_scene.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <numeric>
#include <random>
#include <string>
#include <vector>

#include "vox/voxelize/voxelize.hpp"

namespace vox {
namespace {

using Mask = Grid3<std::uint8_t>;

std::size_t count(const Mask& m) {
  std::size_t n = 0;
  for (auto v : m.data()) n += v != 0;
  return n;
}

// ---------------------------------------------------------------------------------------------
// fit_grid

TEST(FitGrid, LongestAxisGetsResolutionVoxelsPlusPadding) {
  const Eigen::AlignedBox3d b(Vec3(-1, 0, 2), Vec3(3, 1, 4));  // 4 × 1 × 2
  const GridSpec s = fit_grid(b, {.resolution = 40, .padding = 2});
  EXPECT_DOUBLE_EQ(s.h, 0.1);
  EXPECT_EQ(s.dims[0], 44);
  EXPECT_EQ(s.dims[1], 14);
  EXPECT_EQ(s.dims[2], 24);
}

TEST(FitGrid, BoundsCentreMapsToGridCentreAndPaddingIsEmpty) {
  const Eigen::AlignedBox3d b(Vec3(-0.3, 0.2, 5), Vec3(1.7, 0.9, 6.1));
  for (int res : {1, 7, 32, 33}) {
    for (int pad : {1, 3}) {
      const GridSpec s = fit_grid(b, {.resolution = res, .padding = pad});
      for (int a = 0; a < 3; ++a) {
        const double centre_index = (b.center()[a] - s.origin[a]) / s.h;
        EXPECT_NEAR(centre_index, 0.5 * (s.dims[a] - 1), 1e-9);
        // The pad voxels' centres lie strictly outside the bounds; the bounds fit in the grid.
        EXPECT_LT(s.world(Coord{pad - 1, pad - 1, pad - 1})[a], b.min()[a]);
        const Coord last{s.dims[0] - pad, s.dims[1] - pad, s.dims[2] - pad};
        EXPECT_GT(s.world(last)[a], b.max()[a]);
      }
    }
  }
}

TEST(FitGrid, BallOfDiameterDSpansAboutNVoxels) {
  const double r = 0.37;
  const Primitive ball = make_ball(Vec3(0.1, -0.2, 0.3), r);
  for (int n : {16, 31, 64}) {
    const GridSpec s = fit_grid(ball.bounds(), {.resolution = n});
    const Mask m = rasterize(ball, s);
    // Extent of the voxelized ball along x, in voxels.
    int lo = s.dims[0], hi = -1;
    for (std::size_t v = 0; v < m.size(); ++v)
      if (m[v]) {
        lo = std::min(lo, s.coord(v).i);
        hi = std::max(hi, s.coord(v).i);
      }
    EXPECT_NEAR(hi - lo + 1, n, 1) << n;
    EXPECT_DOUBLE_EQ(s.h, 2 * r / n);
  }
}

TEST(FitGrid, VoxelSizeAndBoxOverrideTheDefaults) {
  const Eigen::AlignedBox3d b(Vec3(0, 0, 0), Vec3(1, 2, 3));
  const GridSpec s = fit_grid(b, {.voxel_size = 0.5});
  EXPECT_EQ(s.h, 0.5);
  EXPECT_EQ(s.dims, (std::array<int, 3>{4, 6, 8}));
  const Eigen::AlignedBox3d box(Vec3(-5, -5, -5), Vec3(5, 5, 5));
  const GridSpec t = fit_grid(b, {.resolution = 10, .box = box});
  EXPECT_DOUBLE_EQ(t.h, 1.0);
  EXPECT_EQ(t.dims, (std::array<int, 3>{12, 12, 12}));
  EXPECT_NEAR(t.world(Coord{0, 0, 0}).x(), -5.5, 1e-12);
}

TEST(FitGrid, RejectsBadOptions) {
  const Eigen::AlignedBox3d b(Vec3(0, 0, 0), Vec3(1, 1, 1));
  EXPECT_THROW(fit_grid(b, {.resolution = 0}), InvalidInput);
  EXPECT_THROW(fit_grid(b, {.voxel_size = -1.0}), InvalidInput);
  EXPECT_THROW(fit_grid(b, {.voxel_size = std::nan("")}), InvalidInput);
  EXPECT_THROW(fit_grid(b, {.voxel_size = INFINITY}), InvalidInput);
  EXPECT_THROW(fit_grid(b, {.padding = 0}), InvalidInput);
  EXPECT_THROW(fit_grid(Eigen::AlignedBox3d(), {}), InvalidInput);  // empty
  EXPECT_THROW(fit_grid(Eigen::AlignedBox3d(Vec3(1, 1, 1), Vec3(1, 1, 1)), {}), InvalidInput);
  EXPECT_THROW(fit_grid(b, {.box = Eigen::AlignedBox3d()}), InvalidInput);
  EXPECT_THROW(fit_grid(b, {.voxel_size = 1e-9}), InvalidInput);  // absurdly many voxels
}

// ---------------------------------------------------------------------------------------------
// rasterize

TEST(Rasterize, BallFollowsTheCentreRule) {
  const GridSpec s{{20, 18, 22}, Vec3(-1, -0.9, -1.1), 0.1};
  const Vec3 c(0.05, 0.02, -0.03);
  const double r = 0.71;
  const Mask m = rasterize(make_ball(c, r), s);
  std::size_t in = 0;
  for (std::size_t v = 0; v < m.size(); ++v) {
    const double d = (s.world(s.coord(v)) - c).norm();
    if (std::abs(d - r) > 1e-9) {  // away from rounding ties
      EXPECT_EQ(m[v] != 0, d < r) << v;
    }
    in += d < r;
  }
  EXPECT_GT(in, 1000u);
}

TEST(Rasterize, HalfSpaceCoversTheWholeGrid) {
  const GridSpec s{{6, 7, 8}, Vec3::Zero(), 1.0};
  const Mask m = rasterize(make_halfspace(Vec3(0, 0, 3.5), Vec3(0, 0, 1)), s);
  for (std::size_t v = 0; v < m.size(); ++v) EXPECT_EQ(m[v] != 0, s.coord(v).k <= 3);
}

TEST(Rasterize, IcosphereDiffersFromBallOnlyNearTheSphere) {
  const GridSpec s{{40, 40, 40}, Vec3(-1, -1, -1), 0.05};
  const Vec3 c(0.013, -0.021, 0.008);
  const double r = 0.8;
  const Mask ball = rasterize(make_ball(c, r), s);
  const Mask mesh = voxelize_mesh(icosphere(c, r, 4), s);
  std::size_t differ = 0;
  for (std::size_t v = 0; v < ball.size(); ++v) {
    if ((ball[v] != 0) == (mesh[v] != 0)) continue;
    ++differ;
    const double d = (s.world(s.coord(v)) - c).norm();
    EXPECT_LE(std::abs(d - r), s.h) << "voxel " << v;
  }
  EXPECT_LT(differ, count(ball) / 20);  // the inscribed mesh loses a thin shell only
  EXPECT_GT(count(mesh), 0u);
}

// ---------------------------------------------------------------------------------------------
// components6

/// Brute force: union-find over every pair of 6-adjacent mask voxels, found by comparing all
/// pairs of coordinates.
std::vector<std::size_t> brute_force_roots(const Mask& m) {
  std::vector<std::size_t> parent(m.size());
  std::iota(parent.begin(), parent.end(), 0);
  const auto find = [&](std::size_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  for (std::size_t a = 0; a < m.size(); ++a)
    for (std::size_t b = a + 1; b < m.size(); ++b)
      if (m[a] && m[b] && adjacent(m.spec().coord(a), m.spec().coord(b), Connectivity::Six))
        parent[find(b)] = find(a);
  for (std::size_t a = 0; a < m.size(); ++a) parent[a] = find(a);
  return parent;
}

TEST(Components6, MatchesBruteForceUnionFindOnRandomMasks) {
  std::mt19937 g(2024);
  for (int trial = 0; trial < 40; ++trial) {
    const GridSpec s{{3 + trial % 5, 2 + trial % 4, 4 + trial % 3}, Vec3::Zero(), 1.0};
    const double density = 0.2 + 0.15 * (trial % 4);
    std::bernoulli_distribution on(density);
    Mask m(s, 0);
    for (auto& v : m.data()) v = on(g);
    const auto [labels, n] = components6(m);
    const std::vector<std::size_t> roots = brute_force_roots(m);
    // Same partition, numbered 1..n by first voxel in linear order.
    std::map<std::size_t, std::uint32_t> number_of_root;
    for (std::size_t v = 0; v < m.size(); ++v) {
      if (!m[v]) {
        EXPECT_EQ(labels[v], 0u);
        continue;
      }
      auto [it, fresh] =
          number_of_root.emplace(roots[v], static_cast<std::uint32_t>(number_of_root.size() + 1));
      EXPECT_EQ(labels[v], it->second) << "trial " << trial << " voxel " << v;
    }
    EXPECT_EQ(n, number_of_root.size()) << "trial " << trial;
  }
}

TEST(Components6, DiagonalNeighboursAreSeparate) {
  const GridSpec s{{3, 3, 3}, Vec3::Zero(), 1.0};
  Mask m(s, 0);
  m.at({0, 0, 0}) = m.at({1, 1, 0}) = m.at({2, 2, 2}) = m.at({2, 1, 2}) = 1;
  const auto [labels, n] = components6(m);
  EXPECT_EQ(n, 3u);
  EXPECT_EQ(labels.at({0, 0, 0}), 1u);
  EXPECT_EQ(labels.at({1, 1, 0}), 2u);
  EXPECT_EQ(labels.at({2, 1, 2}), 3u);
  EXPECT_EQ(labels.at({2, 2, 2}), 3u);
  EXPECT_EQ(components6(Mask(s, 0)).second, 0u);
}

// ---------------------------------------------------------------------------------------------
// voxelize_scene

/// Two disjoint boxes in one mesh: 4×4×4 voxel centres and 3×3×3.
TriangleMesh two_boxes() {
  return concatenate({box_mesh(Vec3(3.5, 3.5, 3.5), Vec3(1.6, 1.6, 1.6)),
                      box_mesh(Vec3(10, 10, 10), Vec3(1.2, 1.2, 1.2))});
}
const GridSpec kSceneSpec{{14, 14, 14}, Vec3::Zero(), 1.0};

TEST(VoxelizeScene, KeepAllMakesEachComponentAnObject) {
  VoxelizeReport report;
  auto vz1 = voxelize_scene({{"boxes.obj", two_boxes()}, {"ball", make_ball(Vec3(10, 3, 3), 1.5)}},
                            kSceneSpec, {});
  report = std::move(vz1.report);
  const Scene scene = std::move(vz1.scene);
  ASSERT_EQ(scene.objects.size(), 3u);
  EXPECT_EQ(scene.objects[0].id, 1);
  EXPECT_EQ(scene.objects[0].name, "boxes.obj");
  EXPECT_EQ(scene.objects[0].voxels, 64u);
  EXPECT_EQ(scene.objects[1].id, 2);
  EXPECT_EQ(scene.objects[1].name, "boxes.obj#2");
  EXPECT_EQ(scene.objects[1].voxels, 27u);
  EXPECT_EQ(scene.objects[2].id, 3);
  EXPECT_EQ(scene.objects[2].name, "ball");
  EXPECT_EQ(scene.ids.at({3, 3, 3}), 1);
  EXPECT_EQ(scene.ids.at({10, 10, 10}), 2);
  EXPECT_EQ(scene.ids.at({10, 3, 3}), 3);
  EXPECT_EQ(scene.ids.at({7, 7, 7}), 0);
  ASSERT_EQ(report.inputs.size(), 2u);
  EXPECT_EQ(report.inputs[0].voxels, 91u);
  EXPECT_EQ(report.inputs[0].components, 2u);
  EXPECT_EQ(report.inputs[0].objects, (std::vector<ObjectId>{1, 2}));
  EXPECT_EQ(report.inputs[1].objects, (std::vector<ObjectId>{3}));
  EXPECT_NE(report.summary().find("boxes.obj"), std::string::npos);
  // Recounting the grid agrees with the reported sizes.
  Scene copy = scene;
  copy.recount();
  for (std::size_t n = 0; n < scene.objects.size(); ++n)
    EXPECT_EQ(copy.objects[n].voxels, scene.objects[n].voxels);
}

TEST(VoxelizeScene, KeepLargestDropsTheSmallerComponent) {
  VoxelizeReport report;
  auto vz2 = voxelize_scene({{"boxes.obj", two_boxes()}}, kSceneSpec,
                            {.components = ComponentPolicy::KeepLargest});
  report = std::move(vz2.report);
  const Scene scene = std::move(vz2.scene);
  ASSERT_EQ(scene.objects.size(), 1u);
  EXPECT_EQ(scene.objects[0].voxels, 64u);
  EXPECT_EQ(scene.ids.at({10, 10, 10}), 0);
  EXPECT_EQ(report.inputs[0].dropped_voxels, 27u);
  EXPECT_EQ(report.inputs[0].components, 2u);
}

TEST(VoxelizeScene, FailPolicyRejectsSeveralComponents) {
  EXPECT_THROW(voxelize_scene({{"boxes.obj", two_boxes()}}, kSceneSpec,
                              {.components = ComponentPolicy::Fail}),
               InvalidInput);
  const Scene one = voxelize_scene({{"ball", make_ball(Vec3(7, 7, 7), 3)}}, kSceneSpec,
                                   {.components = ComponentPolicy::Fail})
                        .scene;
  EXPECT_EQ(one.objects.size(), 1u);
}

TEST(VoxelizeScene, OverlapNamesBothInputsAndAVoxel) {
  try {
    voxelize_scene({{"left.obj", box_mesh(Vec3(5, 5, 5), Vec3(2, 2, 2))},
                    {"right ball", make_ball(Vec3(8, 5, 5), 1.2)}},
                   kSceneSpec);
    FAIL() << "no exception";
  } catch (const InvalidInput& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("left.obj"), std::string::npos) << what;
    EXPECT_NE(what.find("right ball"), std::string::npos) << what;
    EXPECT_NE(what.find("(7,5,5)"), std::string::npos) << what;  // the only shared voxel
  }
}

TEST(VoxelizeScene, InputWithoutVoxelIsAnError) {
  try {
    voxelize_scene({{"tiny", make_ball(Vec3(5.5, 5.5, 5.5), 0.2)}}, kSceneSpec);
    FAIL() << "no exception";
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("tiny: no voxel centre inside"), std::string::npos);
  }
  EXPECT_THROW(voxelize_scene({}, kSceneSpec), InvalidInput);
}

TEST(VoxelizeScene, BoundsAreTheUnion) {
  const Eigen::AlignedBox3d b =
      bounds({{"a", box_mesh(Vec3(1, 1, 1), Vec3(1, 1, 1))}, {"b", make_ball(Vec3(5, 0, 0), 1)}});
  EXPECT_TRUE(b.min().isApprox(Vec3(0, -1, -1)));
  EXPECT_TRUE(b.max().isApprox(Vec3(6, 2, 2)));
}

}  // namespace
}  // namespace vox
