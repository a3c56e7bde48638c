// SPDX-License-Identifier: GPL-3.0-or-later
// Cube reference: the DDA against a brute-force ray-versus-every-cube oracle (slab test written
// here), the grazing rule, and the per-point reference against a brute-force per-face oracle.

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <optional>
#include <random>

#include "vox/exact/exact.hpp"
#include "vox/surface/surface.hpp"

namespace vox {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

/// Oracle: parameter interval of o + t·d inside the closed box [lo, hi], clipped to [0, tmax],
/// by intersecting the three slabs (near and far planes chosen by the direction's sign).
std::optional<double> oracle_cube(const Vec3& o, const Vec3& d, double tmax, Coord v) {
  double enter = 0, leave = tmax;
  for (int a = 0; a < 3; ++a) {
    const double lo = v[a] - 0.5, hi = v[a] + 0.5;
    if (d[a] == 0.0) {
      if (!(lo <= o[a] && o[a] <= hi)) return std::nullopt;
    } else {
      const double near = (d[a] > 0 ? lo : hi) - o[a], far = (d[a] > 0 ? hi : lo) - o[a];
      enter = std::max(enter, near / d[a]);
      leave = std::min(leave, far / d[a]);
    }
  }
  if (enter <= leave) return enter;
  return std::nullopt;
}

struct OracleHit {
  double t;
  Coord v;
};
std::optional<OracleHit> oracle_closest(const Scene& s, const Vec3& o, const Vec3& d, double tmax,
                                        std::optional<Coord> skip = std::nullopt) {
  std::optional<OracleHit> best;
  const auto& dims = s.spec().dims;
  for (int k = 0; k < dims[2]; ++k)
    for (int j = 0; j < dims[1]; ++j)
      for (int i = 0; i < dims[0]; ++i) {
        const Coord v{i, j, k};
        if (s.ids.at(v) == 0 || (skip && *skip == v)) continue;
        if (const auto t = oracle_cube(o, d, tmax, v); t && (!best || *t < best->t))
          best = OracleHit{*t, v};
      }
  return best;
}

Scene random_volume(std::array<int, 3> dims, double density, unsigned seed, int objects = 2) {
  std::mt19937 rng(seed);
  std::bernoulli_distribution fill(density);
  std::uniform_int_distribution<int> id(1, objects);
  Scene s;
  s.ids = IdGrid(GridSpec{dims, Vec3::Zero(), 1.0});
  for (auto& v : s.ids.data()) v = fill(rng) ? static_cast<ObjectId>(id(rng)) : 0;
  s.recount();
  return s;
}

TEST(CubeReference, AnyHitAndClosestHitMatchBruteForce) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> pos(-3.0, 11.0), len(0.5, 12.0);
  std::normal_distribution<double> gauss;
  int hits = 0, misses = 0;
  for (unsigned vol = 0; vol < 6; ++vol) {
    const Scene s = random_volume({8, 7, 9}, 0.04 + 0.03 * vol, 100 + vol);
    for (int n = 0; n < 1500; ++n) {
      const Vec3 o(pos(rng), pos(rng), pos(rng));
      Vec3 d(gauss(rng), gauss(rng), gauss(rng));
      if (n % 10 == 0) d[n % 3] = 0;  // axis-parallel planes
      const double tmax = (n % 2) ? kInf : len(rng);
      const auto brute = oracle_closest(s, o, d, tmax);
      ASSERT_EQ(cube_any_hit(s, o, d, tmax), brute.has_value()) << vol << " ray " << n;
      const auto hit = cube_closest_hit(s, o, d, tmax);
      ASSERT_EQ(hit.has_value(), brute.has_value()) << vol << " ray " << n;
      if (!brute) {
        ++misses;
        continue;
      }
      ++hits;
      EXPECT_NEAR(hit->t, brute->t, 1e-9 * (1 + brute->t)) << vol << " ray " << n;
      EXPECT_EQ(hit->object, s.ids.at(hit->voxel));
      EXPECT_TRUE(oracle_cube(o, d, tmax, hit->voxel).has_value());
    }
  }
  EXPECT_GT(hits, 1000);
  EXPECT_GT(misses, 1000);
}

// Grazing rule: closed cubes. The ray from (1, 1, 1.5) along (1, 0, 2) passes from cube
// (1,1,2) into cube (2,1,3) exactly through their shared edge x = 1.5, z = 2.5, touching
// cubes (2,1,2) and (1,1,3) only along that edge: each of them alone blocks it.
TEST(CubeReference, RayTouchingACubeEdgeIsBlocked) {
  const Vec3 o(1, 1, 1.5), d(1, 0, 2);
  for (const Coord blocker : {Coord{2, 1, 2}, Coord{1, 1, 3}}) {
    Scene s;
    s.ids = IdGrid(GridSpec{{5, 3, 6}, Vec3::Zero(), 1.0});
    s.ids.at(blocker) = 1;
    EXPECT_TRUE(cube_any_hit(s, o, d)) << blocker.i << "," << blocker.k;
    const auto h = cube_closest_hit(s, o, d);
    ASSERT_TRUE(h);
    EXPECT_DOUBLE_EQ(h->t, 0.5);
    EXPECT_EQ(h->voxel, blocker);
    EXPECT_TRUE(cube_any_hit(s, o, d.normalized()));  // the same with the unit direction
  }
  // One cube further away in x is missed: the ray leaves the grid over it.
  Scene s;
  s.ids = IdGrid(GridSpec{{5, 3, 6}, Vec3::Zero(), 1.0});
  s.ids.at({3, 1, 2}) = 1;
  EXPECT_FALSE(cube_any_hit(s, o, d));
}

TEST(CubeReference, RayTouchingACubeCornerOrRunningAlongAFaceIsBlocked) {
  Scene s;
  s.ids = IdGrid(GridSpec{{6, 6, 6}, Vec3::Zero(), 1.0});
  s.ids.at({3, 3, 3}) = 1;
  // From (1, 1, 0.5) along (1, 1, 2) the ray meets cube (3,3,3) = [2.5, 3.5]^3 only at its
  // corner (2.5, 2.5, 3.5), at t = 1.5 (before: x < 2.5; after: z > 3.5).
  const Vec3 o(1, 1, 0.5), d(1, 1, 2);
  EXPECT_TRUE(cube_any_hit(s, o, d));
  EXPECT_DOUBLE_EQ(cube_closest_hit(s, o, d)->t, 1.5);
  EXPECT_FALSE(cube_any_hit(s, o, d, 1.49));
  // Along the face x = 2.5 of cube (3,3,3): closed, so blocked; half a voxel off, free.
  EXPECT_TRUE(cube_any_hit(s, Vec3(2.5, 3.0, 0.0), Vec3(0, 0, 1)));
  EXPECT_FALSE(cube_any_hit(s, Vec3(2.4, 3.0, 0.0), Vec3(0, 0, 1)));
  // Skipping the only cube.
  EXPECT_FALSE(cube_any_hit(s, Vec3(2.5, 3.0, 0.0), Vec3(0, 0, 1), kInf, Coord{3, 3, 3}));
}

/// Brute-force cube reference: every exposed, front-facing face, its centre's ray against
/// every other object cube.
std::vector<std::uint8_t> oracle_visible(const ClassifiedScene& cs, const SurfacePoints& pts,
                                         const Camera& cam) {
  const Scene& s = cs.scene;
  std::vector<std::uint8_t> out(pts.size(), 0);
  for (std::size_t n = 0; n < pts.size(); ++n) {
    const Coord p = pts.points[n];
    for (int a = 0; a < 3 && !out[n]; ++a)
      for (int sign : {1, -1}) {
        Coord q = p;
        q[a] += sign;
        if (s.ids.get(q) != 0) continue;
        Vec3 f = p.vec();
        f[a] += 0.5 * sign;
        const Vec3 r = cam.to_viewer(s.spec().world(f));
        if (!(sign * r[a] > 0)) continue;
        const double tmax = cam.is_perspective() ? (s.spec().index(cam.centre()) - f).norm() : kInf;
        if (!oracle_closest(s, f, r, tmax, p)) {
          out[n] = 1;
          break;
        }
      }
  }
  return out;
}

TEST(CubeReference, VisibleMatchesBruteForceOnRandomVolumes) {
  std::mt19937 rng(99);
  std::normal_distribution<double> gauss;
  std::size_t visible = 0, hidden = 0;
  for (unsigned vol = 0; vol < 8; ++vol) {
    const ClassifiedScene cs = classify(random_volume({7, 6, 7}, 0.25 + 0.05 * vol, 300 + vol));
    const SurfacePoints pts = surface_points(cs);
    for (int view = 0; view < 3; ++view) {
      const Vec3 d(gauss(rng), gauss(rng), gauss(rng));
      Camera cam = Camera::orthographic(d);
      if (view == 2) {  // perspective centre outside the grid
        cam = Camera::perspective(Vec3(3, 2.5, 3) + 9.0 * d.normalized(), Vec3(3, 2.5, 3));
      }
      const auto got = cube_visible(cs, pts, cam);
      const auto want = oracle_visible(cs, pts, cam);
      ASSERT_EQ(got.size(), want.size());
      for (std::size_t n = 0; n < got.size(); ++n) {
        EXPECT_EQ(got[n], want[n])
            << "volume " << vol << " view " << view << " point " << pts.points[n].i << ","
            << pts.points[n].j << "," << pts.points[n].k;
        (got[n] ? visible : hidden) += 1;
      }
    }
  }
  EXPECT_GT(visible, 500u);
  EXPECT_GT(hidden, 500u);
}

TEST(CubeReference, AxisViewSeesTheTopOfEveryColumn) {
  // A staircase: column (i, j) has height i + 1; seen from +z, each column's top is visible and
  // nothing below it is (its +z face is covered, its side faces are back facing or hidden).
  Scene s;
  s.ids = IdGrid(GridSpec{{5, 3, 7}, Vec3::Zero(), 1.0});
  for (int i = 0; i < 5; ++i)
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k <= i; ++k) s.ids.at({i, j, k}) = 1;
  s.recount();
  const ClassifiedScene cs = classify(std::move(s));
  const SurfacePoints pts = surface_points(cs);
  const auto vis = cube_visible(cs, pts, Camera::orthographic(Vec3(0, 0, -1)));
  for (std::size_t n = 0; n < pts.size(); ++n)
    EXPECT_EQ(vis[n] != 0, pts.points[n].k == pts.points[n].i) << n;
}

TEST(CubeReference, PerspectiveCentreInAnObjectIsAnError) {
  Scene s;
  s.ids = IdGrid(GridSpec{{4, 4, 4}, Vec3::Zero(), 1.0});
  s.ids.at({1, 1, 1}) = 1;
  s.ids.at({2, 2, 2}) = 1;
  s.recount();
  const ClassifiedScene cs = classify(std::move(s));
  const SurfacePoints pts = surface_points(cs);
  EXPECT_THROW(cube_visible(cs, pts, Camera::perspective(Vec3(2.5, 2.2, 2.1), Vec3(0, 0, 0))),
               InvalidInput);
  EXPECT_NO_THROW(cube_visible(cs, pts, Camera::perspective(Vec3(3.4, 3.2, 3.1), Vec3(0, 0, 0))));
}

}  // namespace
}  // namespace vox
