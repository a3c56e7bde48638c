// SPDX-License-Identifier: GPL-3.0-or-later
// Exact depth images: frames, pixel rays, a ball's analytic depth, cubes against brute force.

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <optional>
#include <random>

#include "vox/exact/exact.hpp"
#include "vox/mesh/primitive.hpp"
#include "vox/surface/surface.hpp"
#include "vox/voxelize/voxelize.hpp"

namespace vox {
namespace {

TEST(ImageFrame, PixelCentresAndLookupAgree) {
  const ImageFrame f{7, 5, -1.0, 2.0, 0.25};
  for (int y = 0; y < f.height; ++y)
    for (int x = 0; x < f.width; ++x) {
      const auto [u, v] = f.centre(x, y);
      const auto pix = f.pixel_of(u, v);
      ASSERT_TRUE(pix);
      EXPECT_EQ(pix->first, x);
      EXPECT_EQ(pix->second, y);
    }
  EXPECT_FALSE(f.pixel_of(-1.01, 1.9));
  EXPECT_FALSE(f.pixel_of(0.0, 2.01));
  EXPECT_FALSE(f.pixel_of(-1.0 + 7 * 0.25, 1.9));  // right edge is open
  const ImageFrame g = f.refined(2);
  EXPECT_EQ(g.width, 14);
  EXPECT_EQ(g.height, 10);
  EXPECT_DOUBLE_EQ(g.pixel, 0.125);
}

TEST(ImageFrame, DefaultOrthographicFramePutsVoxelCentresOnPixelCentres) {
  const GridSpec spec{{10, 8, 6}, Vec3(0.3, -0.2, 0.1), 0.125};
  const Camera cam = Camera::orthographic(Vec3(0, 0, -1));
  const ImageFrame f = default_frame(spec, cam);
  EXPECT_EQ(f.width, 10);
  EXPECT_EQ(f.height, 8);
  EXPECT_DOUBLE_EQ(f.pixel, 0.125);
  for (int k = 0; k < 6; k += 5)
    for (int j = 0; j < 8; ++j)
      for (int i = 0; i < 10; ++i) {
        const Vec3 p = cam.project(spec.world(Coord{i, j, k}));
        const auto pix = f.pixel_of(p.x(), p.y());
        ASSERT_TRUE(pix);
        const auto [u, v] = f.centre(pix->first, pix->second);
        EXPECT_NEAR(u, p.x(), 1e-12);
        EXPECT_NEAR(v, p.y(), 1e-12);
      }
  EXPECT_EQ(default_frame(spec, cam, 2.0).width, 20);
}

TEST(ImageFrame, PixelRaysProjectToTheirPixelCentres) {
  const Eigen::AlignedBox3d box(Vec3(0, 0, 0), Vec3(1, 1, 1));
  const GridSpec spec{{20, 20, 20}, Vec3(0.025, 0.025, 0.025), 0.05};
  for (const Camera& cam : {Camera::orthographic(Vec3(0.2, -0.4, -1)),
                            Camera::perspective(Vec3(0.4, 0.7, 2.5), Vec3(0.5, 0.5, 0.5))}) {
    const ImageFrame f = default_frame(spec, cam);
    ASSERT_GT(f.width, 10);
    for (int y = 0; y < f.height; y += 3)
      for (int x = 0; x < f.width; x += 3) {
        const auto [o, d] = pixel_ray(cam, f, x, y, box);
        EXPECT_NEAR(d.norm(), 1.0, 1e-12);
        const auto [u, v] = f.centre(x, y);
        for (double t : {0.5, 1.0, 3.0}) {
          const Vec3 p = cam.project(o + t * d);
          EXPECT_NEAR(p.x(), u, 1e-9);
          EXPECT_NEAR(p.y(), v, 1e-9);
        }
        if (!cam.is_perspective()) {  // starts in front of the box
          for (int c = 0; c < 8; ++c) {
            const auto corner = box.corner(static_cast<Eigen::AlignedBox3d::CornerType>(c));
            EXPECT_LT(cam.project(o).z(), cam.project(corner).z());
          }
        }
      }
  }
}

/// Depth of the first hit of the pixel's ray with the analytic ball (nullopt: miss).
std::optional<double> ball_depth(const Camera& cam, const ImageFrame& f, int x, int y,
                                 const Eigen::AlignedBox3d& box, const Vec3& c, double r) {
  const auto [o, d] = pixel_ray(cam, f, x, y, box);
  const double b = d.dot(o - c), disc = b * b - ((o - c).squaredNorm() - r * r);
  if (disc < 0) return std::nullopt;
  return cam.project(o + (-b - std::sqrt(disc)) * d).z();
}

TEST(DepthImage, BallCentrePixelHasTheAnalyticDepth) {
  const Vec3 c(0.5, 0.45, 0.55);
  const double r = 0.3;
  const std::vector<SceneInput> in{{"ball", make_ball(c, r)}};
  const GridSpec spec = fit_grid(bounds(in), {.resolution = 40});
  SceneGeometry g;
  g.solids = in;
  g.solid_of = {-1, 0};
  const MeshReference ref(g);
  for (const Camera& cam :
       {Camera::orthographic(Vec3(0, 0, -1)), Camera::orthographic(Vec3(0.3, 0.2, -1)),
        Camera::perspective(Vec3(0.6, 0.5, 2.0), c)}) {
    const ImageFrame f = default_frame(spec, cam);
    const DepthImage img = render_depth_mesh(ref, cam, f);
    ASSERT_EQ(img.depth.size(), f.size());
    const Vec3 pc = cam.project(c);
    const auto pix = f.pixel_of(pc.x(), pc.y());
    ASSERT_TRUE(pix);
    const auto want = ball_depth(cam, f, pix->first, pix->second, ref.bounds(), c, r);
    ASSERT_TRUE(want);
    const std::size_t k = f.index(pix->first, pix->second);
    EXPECT_EQ(img.object[k], 1);
    // Icosphere level 6 lies inside the ball by at most ≈ 4e-5 r.
    EXPECT_NEAR(img.depth[k], *want, 1e-4 * r);
    EXPECT_GE(img.depth[k], *want - 1e-6);
    // Whole image: hit iff the analytic ball is hit, away from the silhouette.
    std::size_t fg = 0;
    for (int y = 0; y < f.height; ++y)
      for (int x = 0; x < f.width; ++x) {
        const auto a = ball_depth(cam, f, x, y, ref.bounds(), c, r);
        const auto a_in = ball_depth(cam, f, x, y, ref.bounds(), c, r * 0.999);
        const auto a_out = ball_depth(cam, f, x, y, ref.bounds(), c, r * 1.001);
        const std::size_t i = f.index(x, y);
        if (a_in) {
          EXPECT_EQ(img.object[i], 1);
          EXPECT_NEAR(img.depth[i], *a, 0.02 * r);
        }
        if (!a_out) {
          EXPECT_EQ(img.object[i], 0);
        }
        fg += img.object[i] != 0;
      }
    EXPECT_GT(fg, 100u);
  }
}

TEST(DepthImage, CubesMatchBruteForce) {
  std::mt19937 rng(5);
  std::bernoulli_distribution fill(0.1);
  Scene s;
  s.ids = IdGrid(GridSpec{{9, 8, 7}, Vec3(0.1, 0.2, -0.3), 0.1});
  for (std::size_t i = 0; i < s.ids.size(); ++i) s.ids[i] = fill(rng) ? (i % 3 ? 1 : 2) : 0;
  s.recount();
  const GridSpec& spec = s.spec();
  const Eigen::AlignedBox3d box(spec.world(Vec3(-0.5, -0.5, -0.5)),
                                spec.world(Vec3(8.5, 7.5, 6.5)));
  for (const Camera& cam :
       {Camera::orthographic(Vec3(0.3, -0.1, -1)),
        Camera::perspective(spec.world(Vec3(4, 3, 20)), spec.world(Vec3(4, 3.5, 3)))}) {
    const ImageFrame f = default_frame(spec, cam, 1.5);
    const DepthImage img = render_depth_cubes(s, cam, f);
    std::size_t fg = 0;
    for (int y = 0; y < f.height; ++y)
      for (int x = 0; x < f.width; ++x) {
        const auto [o, d] = pixel_ray(cam, f, x, y, box);
        // Brute force in world space: every object voxel's closed cube, slab test.
        double best = std::numeric_limits<double>::infinity();
        ObjectId obj = 0;
        for (std::size_t i = 0; i < s.ids.size(); ++i) {
          if (!s.ids[i]) continue;
          const Vec3 lo = spec.world(Vec3(spec.coord(i).vec().array() - 0.5));
          const Vec3 hi = spec.world(Vec3(spec.coord(i).vec().array() + 0.5));
          double t0 = 0, t1 = std::numeric_limits<double>::infinity();
          for (int a = 0; a < 3; ++a) {
            double ta = (lo[a] - o[a]) / d[a], tb = (hi[a] - o[a]) / d[a];
            if (ta > tb) std::swap(ta, tb);
            t0 = std::max(t0, ta);
            t1 = std::min(t1, tb);
          }
          if (t0 <= t1 && t0 < best) best = t0, obj = s.ids[i];
        }
        const std::size_t k = f.index(x, y);
        if (!obj) {
          EXPECT_EQ(img.object[k], 0);
          EXPECT_TRUE(std::isinf(img.depth[k]));
          continue;
        }
        ++fg;
        EXPECT_EQ(img.object[k], obj);
        EXPECT_NEAR(img.depth[k], cam.project(o + best * d).z(), 1e-5);
      }
    EXPECT_GT(fg, 50u);
  }
}

}  // namespace
}  // namespace vox
