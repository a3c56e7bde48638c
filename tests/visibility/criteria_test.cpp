// SPDX-License-Identifier: GPL-3.0-or-later
// The paper's figures as hand-made volumes, the half-space test against an explicit
// construction of the plane T, and invariants on random scenes.

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <functional>
#include <map>
#include <memory>
#include <random>

#include "vox/mesh/primitive.hpp"
#include "vox/surface/surface.hpp"
#include "vox/normals/normals.hpp"
#include "vox/visibility/visibility.hpp"
#include "vox/voxelize/voxelize.hpp"

namespace vox {
namespace {

using Pred = std::function<ObjectId(int, int, int)>;

ClassifiedScene make_scene(std::array<int, 3> dims, const Pred& f) {
  Scene s;
  s.ids = IdGrid(GridSpec{dims, Vec3::Zero(), 1.0});
  for (int k = 0; k < dims[2]; ++k)
    for (int j = 0; j < dims[1]; ++j)
      for (int i = 0; i < dims[0]; ++i) s.ids.at({i, j, k}) = f(i, j, k);
  s.recount();
  return classify(std::move(s), Border::Six);
}

struct Fixture {
  ClassifiedScene scene;
  SurfacePoints points;
  std::vector<Vec3> normals;
  std::unique_ptr<VisibilityIndex> index;
  std::int32_t find(Coord c) const { return index->find(scene.spec().linear(c)); }
};

Fixture prepare(ClassifiedScene scene, const std::vector<Vec3>* normals = nullptr) {
  Fixture f{std::move(scene), {}, {}, {}};
  f.points = surface_points(f.scene);
  f.normals = normals ? *normals : estimate_normals(f.scene, f.points, NormalSpec::parse("tw:r=2"));
  f.index = std::make_unique<VisibilityIndex>(f.scene, f.points);
  return f;
}

PointVisibility decide(const Fixture& f, Coord p, const Camera& cam, const std::string& crit,
                       const std::string& rays = "26") {
  const std::int32_t n = f.find(p);
  EXPECT_GE(n, 0) << "not a surface point";
  VisibilityOptions opt;
  opt.criterion = Criterion::parse(crit);
  opt.rays = parse_ray_options(rays);
  return point_visibility(f.scene, static_cast<std::size_t>(n), f.points, f.normals, *f.index, cam,
                          opt);
}

// Fig. 1: projection rays that graze a flat surface run through its own surface points.
// `strict` then hides the whole face; `tangent` and `halfspace` keep it (the exact answer).
TEST(PaperFig1, GrazingRaysOverAFlatFaceOrthographic) {
  // Slab 0 <= z <= 5 over a 40x40 floor; top face z = 5 with normal (0,0,1).
  auto f = prepare(make_scene({44, 44, 12}, [](int i, int j, int k) -> ObjectId {
    return (i >= 2 && i < 42 && j >= 2 && j < 42 && k >= 1 && k <= 5) ? 1 : 0;
  }));
  const Camera cam = Camera::orthographic(Vec3(-1.0, -0.3, -0.12));  // shallow, from +x
  int tested = 0;
  for (int j = 6; j < 38; ++j)
    for (int i = 6; i < 30; ++i) {
      const Coord p{i, j, 5};
      ASSERT_TRUE(f.normals[f.find(p)].isApprox(Vec3(0, 0, 1), 1e-12));
      EXPECT_EQ(decide(f, p, cam, "halfspace").state, PointState::Visible) << i << "," << j;
      EXPECT_EQ(decide(f, p, cam, "tangent").state, PointState::Visible);
      const auto s = decide(f, p, cam, "strict");
      EXPECT_EQ(s.state, PointState::OccludedSurface);
      EXPECT_EQ(s.blocker.k, 5);  // blocked by its own face
      ++tested;
    }
  EXPECT_GT(tested, 500);
}

TEST(PaperFig1, GrazingRaysOverAFlatFacePerspective) {
  auto f = prepare(make_scene({44, 44, 12}, [](int i, int j, int k) -> ObjectId {
    return (i >= 2 && i < 42 && j >= 2 && j < 42 && k >= 1 && k <= 5) ? 1 : 0;
  }));
  // Centre of projection far out at +x, slightly above the face: every ray grazes it.
  const Camera cam = Camera::perspective(Vec3(300, 20, 40), Vec3(20, 20, 5));
  for (int j = 10; j < 34; ++j)
    for (int i = 6; i < 30; ++i) {
      const Coord p{i, j, 5};
      EXPECT_EQ(decide(f, p, cam, "halfspace").state, PointState::Visible);
      EXPECT_EQ(decide(f, p, cam, "strict").state, PointState::OccludedSurface);
    }
}

// Fig. 2(a): a thin part (two-voxel 6-connected digital plane c <= x+y+z <= c+1) in front of
// a block. A 26-ray along (1,1,1) steps the sum x+y+z by 3 and slips through where a 6-ray
// cannot (it changes the sum by 1 per step).
TEST(PaperFig2a, TwentySixRaySlipsThroughThinPartSixRayDoesNot) {
  const int c = 36;
  auto f = prepare(make_scene({30, 30, 30}, [&](int i, int j, int k) -> ObjectId {
    if (i >= 2 && j >= 2 && k >= 2 && i < 28 && j < 28 && k < 28 && i + j + k >= c &&
        i + j + k <= c + 1)
      return 1;                                                              // the thin wall
    if (i >= 3 && j >= 3 && k >= 3 && i <= 8 && j <= 8 && k <= 8) return 2;  // block behind
    return 0;
  }));
  const Camera cam = Camera::orthographic(-Vec3(1, 1, 1));
  // A point whose coordinate sum is ≡ c + 2 (mod 3) has a 26-ray visiting sums c−1, c+2: it
  // never meets the wall.
  int leaks = 0, checked = 0;
  for (std::size_t n = 0; n < f.points.size(); ++n) {
    if (f.points.objects[n] != 2) continue;
    const Coord p = f.points.points[n];
    const int sum = p.i + p.j + p.k;
    if (f.normals[n].dot(Vec3(1, 1, 1)) <= 0) continue;
    // Points whose (1,1,1)-line meets the wall's footprint.
    const int t = (c - sum) / 3 + 1;
    const Coord hit{p.i + t, p.j + t, p.k + t};
    if (hit.i >= 27 || hit.j >= 27 || hit.k >= 27) continue;
    ++checked;
    // The 26-ray meets no wall voxel at all (visible under any criterion); the 6-ray meets the
    // wall (the wall's own normals are ill-defined for a two-voxel plate, so test `strict`).
    const auto v26 = decide(f, p, cam, "halfspace", "26");
    const auto v6 = decide(f, p, cam, "strict", "6");
    EXPECT_NE(v6.state, PointState::Visible) << "6-ray must meet the wall";
    if ((sum - c - 2) % 3 == 0) {
      EXPECT_EQ(v26.state, PointState::Visible) << "26-ray slips through at sum " << sum;
      ++leaks;
    } else {
      EXPECT_NE(v26.state, PointState::Visible);
    }
  }
  EXPECT_GT(leaks, 0);
  EXPECT_GT(checked, leaks);
}

// Fig. 3: an outline point p of the far object right below the side face of the near
// object. Its ray runs up the near object's side face through surface points only:
// `tangent` keeps p (wrong), `halfspace` (and `strict`) reject it.
TEST(PaperFig3, OutlinePointKeptByTangentRejectedByHalfspace) {
  auto f = prepare(make_scene({32, 20, 30}, [](int i, int j, int k) -> ObjectId {
    if (i >= 2 && i < 30 && j >= 2 && j < 18 && k >= 2 && k <= 6) return 1;     // far slab
    if (i >= 14 && i < 28 && j >= 2 && j < 18 && k >= 12 && k <= 20) return 2;  // near box
    return 0;
  }));
  const Camera cam = Camera::orthographic(Vec3(0, 0, -1));
  for (int j = 5; j < 15; ++j) {
    const Coord p{14, j, 6};  // directly below the near box's side face x = 14
    EXPECT_EQ(decide(f, p, cam, "tangent").state, PointState::Visible);
    const auto h = decide(f, p, cam, "halfspace");
    EXPECT_EQ(h.state, PointState::OccludedSurface);
    EXPECT_EQ(h.blocker.i, 14);
    EXPECT_EQ(h.blocker.k, 12);
    EXPECT_NE(decide(f, p, cam, "strict").state, PointState::Visible);
    // One column further out the far slab is really visible to every criterion.
    EXPECT_EQ(decide(f, {13, j, 6}, cam, "halfspace").state, PointState::Visible);
    EXPECT_EQ(decide(f, {13, j, 6}, cam, "strict").state, PointState::Visible);
  }
}

/// Independent construction of the paper's plane T (Sect. 3.4): T contains p's projection
/// ray and is orthogonal to the plane T̂ spanned by r̃ and N_q. q occludes p iff q lies on T or
/// on the same side of T as p + N_q, or if N_q is parallel to r̃.
bool plane_T_occludes(const Vec3& p, const Vec3& q, const Vec3& r, const Vec3& nq) {
  const Vec3 that_normal = r.cross(nq);  // normal of T̂
  if (that_normal.norm() < 1e-9) return true;
  const Vec3 t_normal = that_normal.cross(r);  // in T̂, orthogonal to r: normal of T
  const double side_q = t_normal.dot(q - p);
  const double side_n = t_normal.dot(nq);  // side of p + N_q
  return side_q == 0.0 || (side_q > 0) == (side_n > 0);
}

// Fig. 4(b)/(c) and the parallel case, on a two-voxel scene with hand-set normals.
TEST(PaperFig4, HalfspaceDecisionMatchesExplicitPlaneT) {
  // p at (5,5,3) (object 1), q at (5,5,5) (object 2). The view direction (0.2,0,1) makes the
  // 26-ray visit (5,5,4), (5,5,5) = q while the continuous ray passes x = 5.4 at z = 5, so
  // q − p is not parallel to r̃ and the decision depends on N_q.
  auto scene = make_scene({11, 11, 12}, [](int i, int j, int k) -> ObjectId {
    if (i == 5 && j == 5 && k == 3) return 1;
    if (i == 5 && j == 5 && k == 5) return 2;
    return 0;
  });
  std::mt19937 rng(7);
  std::normal_distribution<double> g;
  const Camera cam = Camera::orthographic(Vec3(-0.2, 0, -1));
  const Vec3 r = cam.to_viewer(Vec3(5, 5, 3));
  int occluded = 0, passed = 0;
  for (int trial = 0; trial < 400; ++trial) {
    Vec3 nq(g(rng), g(rng), g(rng));
    nq.normalize();
    std::vector<Vec3> normals = {Vec3(0, 0, 1), nq};  // linear order: p first, then q
    auto f = prepare(scene, &normals);
    const auto v = decide(f, {5, 5, 3}, cam, "halfspace");
    const bool expect = plane_T_occludes(Vec3(5, 5, 3), Vec3(5, 5, 5), r, nq);
    EXPECT_EQ(v.state == PointState::OccludedSurface, expect) << nq.transpose();
    if (v.state == PointState::OccludedSurface)
      EXPECT_EQ(v.blocker, (Coord{5, 5, 5}));
    else
      EXPECT_EQ(v.state, PointState::Visible);
    (expect ? occluded : passed)++;
  }
  EXPECT_GT(occluded, 50);
  EXPECT_GT(passed, 50);
}

TEST(PaperFig4, NotOccludedWhenRayPassesOnOuterSideOfQ) {
  // Fig. 4(b): q leans away from p (its normal points along +x while p's ray runs up the
  // plane x = 5 ... offset so that q − p has a −x component): the ray passes outside q.
  // p = (6,5,3), q = (5,5,7); the centre of projection (4.3,5,11.5) makes the 26-ray visit
  // (6,5,4), (6,5,5), (5,5,6), (5,5,7) = q, the continuous ray passing x = 5.2 at z = 7: on
  // the +x side of q's centre. With N_q = (1,0,1)/√2 that is q's outer side.
  auto scene = make_scene({12, 11, 12}, [](int i, int j, int k) -> ObjectId {
    if (i == 6 && j == 5 && k == 3) return 1;
    if (i == 5 && j == 5 && k == 7) return 2;
    return 0;
  });
  std::vector<Vec3> normals = {Vec3(0, 0, 1), Vec3(1, 0, 1).normalized()};
  auto f = prepare(scene, &normals);  // linear order: p = index 0, q = index 1
  const Camera cam = Camera::perspective(Vec3(4.3, 5, 11.5), Vec3(6, 5, 3));
  const auto v26 = decide(f, {6, 5, 3}, cam, "strict");
  ASSERT_EQ(v26.state, PointState::OccludedSurface);
  ASSERT_EQ(v26.blocker, (Coord{5, 5, 7}));
  EXPECT_EQ(decide(f, {6, 5, 3}, cam, "halfspace").state, PointState::Visible);
  // Fig. 4(c): the same q turned toward p occludes it.
  normals[1] = Vec3(-1, 0, 0.2).normalized();
  auto f2 = prepare(scene, &normals);
  EXPECT_EQ(decide(f2, {6, 5, 3}, cam, "halfspace").state, PointState::OccludedSurface);
}

TEST(PaperFig4, ParallelNormalOccludes) {
  auto scene = make_scene({11, 11, 12}, [](int i, int j, int k) -> ObjectId {
    if (i == 5 && j == 5 && k == 3) return 1;
    if (i == 5 && j == 5 && k == 7) return 2;
    return 0;
  });
  const Camera cam = Camera::orthographic(Vec3(0, 0, -1));
  for (const Vec3& nq : {Vec3(0, 0, 1), Vec3(0, 0, -1)}) {
    std::vector<Vec3> normals = {Vec3(0, 0, 1), nq};
    auto f = prepare(scene, &normals);
    EXPECT_EQ(decide(f, {5, 5, 3}, cam, "halfspace").state, PointState::OccludedSurface);
    EXPECT_EQ(decide(f, {5, 5, 3}, cam, "tangent").state, PointState::Visible);
  }
}

TEST(Criteria, InsidePointOccludesUnderEveryCriterion) {
  auto f = prepare(make_scene({16, 16, 24}, [](int i, int j, int k) -> ObjectId {
    if (i >= 3 && i <= 12 && j >= 3 && j <= 12 && k >= 1 && k <= 3) return 1;
    if (i >= 4 && i <= 11 && j >= 4 && j <= 11 && k >= 10 && k <= 16) return 2;
    return 0;
  }));
  const Camera cam = Camera::orthographic(Vec3(0, 0, -1));
  for (const char* crit : {"strict", "tangent", "halfspace"}) {
    const auto v = decide(f, {7, 7, 3}, cam, crit);
    if (std::string(crit) == "tangent") {
      EXPECT_EQ(v.state, PointState::OccludedInside);
      EXPECT_EQ(v.blocker, (Coord{7, 7, 11}));
    } else {
      EXPECT_EQ(v.state, PointState::OccludedSurface);
      EXPECT_EQ(v.blocker, (Coord{7, 7, 10}));
    }
  }
}

TEST(Criteria, SkipIgnoresTheFirstKVoxels) {
  auto scene = make_scene({10, 10, 20}, [](int i, int j, int k) -> ObjectId {
    if (i == 5 && j == 5 && k == 2) return 1;
    if (i >= 3 && i <= 7 && j >= 3 && j <= 7 && k == 4) return 2;  // thin sheet 2 above
    return 0;
  });
  std::vector<Vec3> normals(26, Vec3(0, 0, -1));  // p first (linear order), then the sheet
  normals[0] = Vec3(0, 0, 1);
  auto f = prepare(std::move(scene), &normals);
  const Camera cam = Camera::orthographic(Vec3(0, 0, -1));
  EXPECT_EQ(decide(f, {5, 5, 2}, cam, "skip:1").state, PointState::OccludedSurface);
  EXPECT_EQ(decide(f, {5, 5, 2}, cam, "skip:2").state, PointState::Visible);
  EXPECT_EQ(Criterion::parse("skip:3").name(), "skip:3");
  EXPECT_THROW(Criterion::parse("skip:-1"), InvalidInput);
  EXPECT_THROW(Criterion::parse("halfspaces"), InvalidInput);
}

TEST(Visibility, CameraInsideObjectIsAnError) {
  auto f = prepare(make_scene({10, 10, 10}, [](int i, int j, int k) -> ObjectId {
    return (i >= 2 && i <= 7 && j >= 2 && j <= 7 && k >= 2 && k <= 7) ? 1 : 0;
  }));
  VisibilityOptions opt;
  EXPECT_THROW(compute_visibility(f.scene, f.points, f.normals,
                                  Camera::perspective(Vec3(4.5, 4.5, 4.5), Vec3(0, 0, 0)), opt),
               InvalidInput);
  EXPECT_NO_THROW(compute_visibility(f.scene, f.points, f.normals,
                                     Camera::perspective(Vec3(4.5, 4.5, 9), Vec3(4, 4, 4)), opt));
}

ClassifiedScene random_scene(unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<Primitive> prims;
  const int n = 2 + static_cast<int>(rng() % 3);
  for (int m = 0; m < n; ++m) {
    const Vec3 c(6 + 20 * u(rng), 6 + 20 * u(rng), 6 + 20 * u(rng));
    if (m % 2 == 0)
      prims.push_back(make_ball(c, 2.5 + 4 * u(rng)));
    else
      prims.push_back(make_box(c, Vec3(1 + 4 * u(rng), 1 + 4 * u(rng), 1 + 4 * u(rng)),
                               random_rotation(seed * 31 + m)));
  }
  Scene s;
  s.ids = IdGrid(GridSpec{{32, 32, 32}, Vec3::Zero(), 1.0});
  ObjectId next = 1;
  for (const auto& p : prims) {
    const auto mask = rasterize(p, s.ids.spec());
    bool overlap = false;
    for (std::size_t v = 0; v < mask.size(); ++v) overlap |= mask[v] && s.ids[v];
    if (overlap) continue;
    const auto [comp, count] = components6(mask);
    for (std::size_t v = 0; v < mask.size(); ++v)
      if (comp[v]) s.ids[v] = static_cast<ObjectId>(next + comp[v] - 1);
    next = static_cast<ObjectId>(next + count);
  }
  s.recount();
  return classify(std::move(s), Border::Six);
}

TEST(Invariants, StrictSubsetHalfspaceSubsetTangentOnRandomScenes) {
  for (unsigned seed = 1; seed <= 6; ++seed) {
    auto f = prepare(random_scene(seed));
    std::mt19937 rng(seed);
    std::normal_distribution<double> g;
    for (int view = 0; view < 4; ++view) {
      const Vec3 d(g(rng), g(rng), g(rng));
      const Camera cam =
          view % 2 ? Camera::orthographic(d)
                   : Camera::perspective(Vec3(16, 16, 16) + 40 * d.normalized(), Vec3(16, 16, 16));
      for (const char* rays : {"26", "6", "mixed"}) {
        std::vector<std::vector<PointVisibility>> res;
        for (const char* crit : {"strict", "halfspace", "tangent"}) {
          VisibilityOptions opt;
          opt.criterion = Criterion::parse(crit);
          opt.rays = parse_ray_options(rays);
          res.push_back(compute_visibility(f.scene, f.points, f.normals, cam, opt));
        }
        for (std::size_t n = 0; n < f.points.size(); ++n) {
          const bool s = res[0][n].state == PointState::Visible;
          const bool h = res[1][n].state == PointState::Visible;
          const bool t = res[2][n].state == PointState::Visible;
          EXPECT_TRUE(!s || h) << "strict visible but halfspace not, seed " << seed;
          EXPECT_TRUE(!h || t) << "halfspace visible but tangent not, seed " << seed;
          const bool back = f.normals[n].dot(cam.to_viewer(f.points.points[n].vec())) <= 0;
          for (const auto& r : res) {
            EXPECT_EQ(r[n].state == PointState::BackFacing, back);
            if (r[n].state == PointState::Visible || r[n].state == PointState::BackFacing) {
              EXPECT_EQ(r[n].blocker, (Coord{-1, -1, -1}));
            }
          }
        }
      }
    }
  }
}

TEST(Invariants, OutputDoesNotDependOnThreadCount) {
  auto f = prepare(random_scene(11));
  VisibilityOptions opt;
  const Camera cam = Camera::orthographic(Vec3(0.3, -0.5, -0.8));
  std::vector<std::vector<PointVisibility>> runs;
  for (int threads : {1, 2, 3}) {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads);
    runs.push_back(compute_visibility(f.scene, f.points, f.normals, cam, opt));
  }
  std::vector<PointVisibility> serial(f.points.size());
  for (std::size_t n = 0; n < f.points.size(); ++n)
    serial[n] = point_visibility(f.scene, n, f.points, f.normals, *f.index, cam, opt);
  runs.push_back(serial);
  for (const auto& r : runs)
    for (std::size_t n = 0; n < r.size(); ++n) {
      EXPECT_EQ(r[n].state, runs[0][n].state);
      EXPECT_EQ(r[n].blocker, runs[0][n].blocker);
      EXPECT_EQ(r[n].steps, runs[0][n].steps);
    }
}

// Mixed rays leave out only voxels whose 26-neighbourhood is empty, so they meet the same
// object voxels as 6-rays: identical states and blockers, never more steps.
TEST(Invariants, MixedRaysDecideAsSixRays) {
  for (unsigned seed = 20; seed < 24; ++seed) {
    auto f = prepare(random_scene(seed));
    std::mt19937 rng(seed);
    std::normal_distribution<double> g;
    const Vec3 d(g(rng), g(rng), g(rng));
    for (const Camera& cam :
         {Camera::orthographic(d),
          Camera::perspective(Vec3(16, 16, 16) + 30 * d.normalized(), Vec3(16, 16, 16))}) {
      VisibilityOptions o6, om;
      o6.rays = parse_ray_options("6");
      om.rays = parse_ray_options("mixed");
      const auto a = compute_visibility(f.scene, f.points, f.normals, cam, o6);
      const auto b = compute_visibility(f.scene, f.points, f.normals, cam, om);
      std::size_t fewer = 0;
      for (std::size_t n = 0; n < a.size(); ++n) {
        EXPECT_EQ(a[n].state, b[n].state);
        EXPECT_EQ(a[n].blocker, b[n].blocker);
        EXPECT_LE(b[n].steps, a[n].steps);
        fewer += b[n].steps < a[n].steps;
      }
      EXPECT_GT(fewer, 0u) << "mixed rays never skipped anything";
    }
  }
}

// A single ball seen orthographically: every visible point lies within one voxel of the
// exact front hemisphere, and the topmost voxel of each inner column is visible.
TEST(Invariants, ConvexBallOrthographicIsFrontHemisphere) {
  const Vec3 c(20.3, 19.7, 20.1);
  const double r = 14.2;
  const Primitive ball = make_ball(c, r);
  Scene s;
  s.ids = IdGrid(GridSpec{{42, 42, 42}, Vec3::Zero(), 1.0});
  const auto mask = rasterize(ball, s.ids.spec());
  for (std::size_t v = 0; v < mask.size(); ++v) s.ids[v] = mask[v];
  s.recount();
  auto f0 = classify(std::move(s), Border::Six);
  auto pts = surface_points(f0);
  std::vector<Vec3> normals;
  for (const Coord& p : pts.points) normals.push_back(ball.normal(p.vec()));
  auto f = prepare(std::move(f0), &normals);
  for (const char* rays : {"26", "6"}) {
    VisibilityOptions opt;
    opt.rays = parse_ray_options(rays);
    const auto res =
        compute_visibility(f.scene, f.points, f.normals, Camera::orthographic(Vec3(0, 0, -1)), opt);
    std::map<std::pair<int, int>, int> top;
    for (const Coord& p : f.points.points) {
      auto [it, fresh] = top.emplace(std::make_pair(p.i, p.j), p.k);
      if (!fresh) it->second = std::max(it->second, p.k);
    }
    for (std::size_t n = 0; n < f.points.size(); ++n) {
      const Vec3 x = f.points.points[n].vec();
      if (res[n].state == PointState::Visible) {
        // distance to the front hemisphere {|y − c| = r, y_z >= c_z}
        Vec3 y = c + r * (x - c).normalized();
        if (y.z() < c.z()) {
          Vec3 e = x - c;
          e.z() = 0;
          y = c + r * e.normalized();
        }
        EXPECT_LE((x - y).norm(), 1.0 + 1e-9) << rays << " " << x.transpose();
      }
      const Coord p = f.points.points[n];
      const double rho = std::hypot(p.i - c.x(), p.j - c.y());
      if (rho < r - 2 && top[{p.i, p.j}] == p.k) {
        EXPECT_EQ(res[n].state, PointState::Visible) << rays << " " << x.transpose();
      }
    }
  }
}

}  // namespace
}  // namespace vox
