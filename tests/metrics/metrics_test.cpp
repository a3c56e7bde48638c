// SPDX-License-Identifier: GPL-3.0-or-later
// Metrics: confusion and image metrics on hand-made inputs, nearest-neighbour coverage against
// brute force, and the paper's orderings (Fig. 6) measured on the two-sphere scene.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <map>
#include <random>

#include "vox/exact/exact.hpp"
#include "vox/mesh/primitive.hpp"
#include "vox/metrics/metrics.hpp"
#include "vox/normals/normals.hpp"
#include "vox/surface/surface.hpp"
#include "vox/visibility/visibility.hpp"
#include "vox/voxelize/voxelize.hpp"

namespace vox {
namespace {

PointVisibility state(PointState s) {
  PointVisibility v;
  v.state = s;
  return v;
}

TEST(Confusion, FourPointsWithKnownStates) {
  SurfacePoints pts;
  pts.points = {{1, 1, 1}, {2, 1, 1}, {3, 1, 1}, {4, 1, 1}, {5, 1, 1}};
  pts.objects = {1, 1, 2, 2, 2};
  const std::vector<PointVisibility> d{
      state(PointState::Visible), state(PointState::Visible), state(PointState::OccludedSurface),
      state(PointState::BackFacing), state(PointState::OccludedInside)};
  const std::vector<std::uint8_t> x{1, 0, 1, 0, 0};
  const ConfusionTable t = confusion(pts, d, x);
  ASSERT_EQ(t.objects, (std::vector<ObjectId>{1, 2}));
  EXPECT_EQ(t.per_object[0].tp, 1u);
  EXPECT_EQ(t.per_object[0].fp, 1u);
  EXPECT_EQ(t.per_object[0].fn, 0u);
  EXPECT_EQ(t.per_object[1].fn, 1u);
  EXPECT_EQ(t.per_object[1].tn, 2u);
  EXPECT_EQ(t.total.tp, 1u);
  EXPECT_EQ(t.total.fp, 1u);
  EXPECT_EQ(t.total.fn, 1u);
  EXPECT_EQ(t.total.tn, 2u);
  EXPECT_DOUBLE_EQ(t.total.precision(), 0.5);
  EXPECT_DOUBLE_EQ(t.total.recall(), 0.5);
  EXPECT_DOUBLE_EQ(t.per_object[1].precision(), 1.0);  // no discrete-visible point
  EXPECT_DOUBLE_EQ(t.per_object[1].recall(), 0.0);
  EXPECT_THROW(confusion(pts, d, {1, 0}), InvalidInput);
}

// A hand-made 12×6 image over a 12×6×4 grid (h = 1), seen along −z; every point and pixel is
// placed by hand, so each count below follows from the construction.
struct Handmade {
  ClassifiedScene scene;
  SurfacePoints pts;
  std::vector<PointVisibility> d;
  std::vector<std::uint8_t> x;
  Camera cam = Camera::orthographic(Vec3(0, 0, -1));
  DepthImage img;
  std::size_t pixel(Coord c) const {
    const Vec3 p = cam.project(scene.spec().world(c));
    const auto px = img.frame.pixel_of(p.x(), p.y());
    EXPECT_TRUE(px);
    return img.frame.index(px->first, px->second);
  }
  float depth(Coord c) const { return static_cast<float>(cam.project(scene.spec().world(c)).z()); }
};

Handmade handmade() {
  Handmade h;
  h.scene.scene.ids = IdGrid(GridSpec{{12, 6, 4}, Vec3::Zero(), 1.0});
  h.scene.labels = Grid3<Label>(h.scene.scene.spec(), Label::Empty);
  const Coord A{1, 1, 2}, B{3, 1, 2}, C{5, 1, 2}, D{1, 2, 2}, E{10, 4, 2}, F{7, 3, 2};
  h.pts.points = {A, B, C, D, E, F};
  h.pts.objects = {1, 1, 1, 1, 2, 2};
  h.d = {state(PointState::Visible),        state(PointState::Visible),
         state(PointState::Visible),        state(PointState::OccludedSurface),
         state(PointState::OccludedInside), state(PointState::BackFacing)};
  h.x = {1, 1, 0, 1, 1, 0};
  h.img.frame = default_frame(h.scene.spec(), h.cam);
  h.img.depth.assign(h.img.frame.size(), std::numeric_limits<float>::infinity());
  h.img.object.assign(h.img.frame.size(), 0);
  const auto set = [&](Coord c, float depth, ObjectId obj) {
    h.img.depth[h.pixel(c)] = depth;
    h.img.object[h.pixel(c)] = obj;
  };
  set(A, h.depth(A), 1);         // A covers its pixel
  set(B, h.depth(B) - 3.0f, 1);  // the exact surface is 3 voxels nearer: intrusion, and a gap
  // C's pixel stays background: outline.
  set(Coord{1, 4, 0}, 0.0f, 1);  // a foreground pixel 3 px from A (nearest visible): a gap
  return h;
}

TEST(Metrics, HandMadeImageCounts) {
  const Handmade h = handmade();
  ASSERT_EQ(h.img.frame.width, 12);
  ASSERT_EQ(h.img.frame.height, 6);
  const Metrics m =
      compute_metrics(h.scene, h.pts, h.d, h.x, h.img, CubeSolids(h.scene.scene), h.cam);
  EXPECT_EQ(m.visible, 3u);
  EXPECT_EQ(m.exact_visible, 4u);
  EXPECT_EQ(m.confusion.total.tp, 2u);  // A, B
  EXPECT_EQ(m.confusion.total.fp, 1u);  // C
  EXPECT_EQ(m.confusion.total.fn, 2u);  // D, E
  EXPECT_EQ(m.confusion.total.tn, 1u);  // F
  EXPECT_EQ(m.uncovered_fn, 1u);        // D is 1 px from A (≤ τ = 1); E is far from all
  // The depth image is hand-made, the solids (no object voxel) are empty: no exact ray meets
  // anything, so no intrusion and no band exceedance (B's pixel is still a gap).
  EXPECT_EQ(m.intrusions, 0u);
  EXPECT_EQ(m.depth_band_exceedances, 0u);
  EXPECT_EQ(m.outline, 1u);  // C
  EXPECT_EQ(m.foreground_pixels, 3u);
  EXPECT_EQ(m.gaps, 2u);             // B's pixel (depth mismatch) and (1,4)'s
  EXPECT_EQ(m.gaps_within_tau, 2u);  // the same: no other visible point within 1 px
  // Coverage samples: the three foreground pixel centres; distances 0 (A), 0 (B), 3 (to A).
  EXPECT_EQ(m.coverage.samples, 3u);
  EXPECT_DOUBLE_EQ(m.coverage.median, 0.0);
  EXPECT_DOUBLE_EQ(m.coverage.max, 3.0);
  EXPECT_DOUBLE_EQ(m.coverage.p99, 3.0);
  EXPECT_DOUBLE_EQ(m.coverage.beyond_1, 1.0 / 3.0);
  EXPECT_DOUBLE_EQ(m.coverage.beyond_0_5, 1.0 / 3.0);

  // Tolerances are named and change the counts as defined.
  MetricsOptions loose;
  loose.tau_depth_voxels = 3.5;
  loose.tau_image_px = 20;
  const Metrics l =
      compute_metrics(h.scene, h.pts, h.d, h.x, h.img, CubeSolids(h.scene.scene), h.cam, loose);
  EXPECT_EQ(l.intrusions, 0u);
  EXPECT_EQ(l.gaps, 1u);
  EXPECT_EQ(l.gaps_within_tau, 0u);  // (1,4) is 3 px from A, within τ = 20
  EXPECT_EQ(l.uncovered_fn, 0u);
}

TEST(Metrics, LinesAndJsonNameEveryMetric) {
  const Handmade h = handmade();
  const Metrics m =
      compute_metrics(h.scene, h.pts, h.d, h.x, h.img, CubeSolids(h.scene.scene), h.cam);
  const std::string lines = m.to_lines();
  EXPECT_NE(lines.find("intrusions 0\n"), std::string::npos) << lines;
  EXPECT_NE(lines.find("objects.2.fn 1\n"), std::string::npos) << lines;
  EXPECT_NE(lines.find("coverage.max 3\n"), std::string::npos) << lines;
  EXPECT_NE(lines.find("tau_depth_voxels 1.5\n"), std::string::npos) << lines;
  const std::string json = m.to_json();
  EXPECT_EQ(json.front(), '{');
  EXPECT_EQ(json.back(), '}');
  EXPECT_EQ(std::count(json.begin(), json.end(), '{'), std::count(json.begin(), json.end(), '}'));
  EXPECT_NE(json.find("\"intrusions\":0,"), std::string::npos) << json;
  EXPECT_NE(json.find("\"objects\":{\"1\":{\"tp\":2,"), std::string::npos) << json;
  EXPECT_NE(json.find("\"coverage\":{\"samples\":3,"), std::string::npos) << json;
  EXPECT_EQ(json.find(",,"), std::string::npos);
  EXPECT_EQ(json.find(",}"), std::string::npos);
  EXPECT_EQ(json.find("{,"), std::string::npos);
  // One JSON key per line, plus the keys of the nested objects: objects, objects.1,
  // objects.2, coverage, coverage_same_object.
  const auto lines_n = std::count(lines.begin(), lines.end(), '\n');
  EXPECT_EQ(std::count(json.begin(), json.end(), ':'), lines_n + 5);
}

TEST(Metrics, CoverageMatchesBruteForceNearestNeighbour) {
  std::mt19937 rng(2024);
  Handmade h = handmade();
  // 60 random visible points on a 40×30 grid and a random foreground.
  h.scene.scene.ids = IdGrid(GridSpec{{40, 30, 3}, Vec3::Zero(), 1.0});
  h.pts = {};
  h.d.clear();
  h.x.clear();
  std::uniform_int_distribution<int> X(0, 39), Y(0, 29);
  for (int n = 0; n < 60; ++n) {
    h.pts.points.push_back({X(rng), Y(rng), 1});
    h.pts.objects.push_back(static_cast<ObjectId>(1 + n % 2));
    h.d.push_back(state(n % 5 ? PointState::Visible : PointState::OccludedSurface));
    h.x.push_back(1);
  }
  h.img.frame = default_frame(h.scene.scene.spec(), h.cam);
  const DepthImage fine = [&] {
    DepthImage f;
    f.frame = h.img.frame.refined(2);
    f.depth.assign(f.frame.size(), 0.0f);
    f.object.assign(f.frame.size(), 0);
    std::bernoulli_distribution fg(0.3);
    for (std::size_t k = 0; k < f.frame.size(); ++k) f.object[k] = fg(rng) ? 1 + k % 2 : 0;
    return f;
  }();
  h.img.depth.assign(h.img.frame.size(), 0.0f);
  h.img.object.assign(h.img.frame.size(), 1);
  const Metrics m =
      compute_metrics(h.scene, h.pts, h.d, h.x, h.img, CubeSolids(h.scene.scene), h.cam, {}, &fine);
  std::vector<double> any, same;
  for (int y = 0; y < fine.frame.height; ++y)
    for (int x = 0; x < fine.frame.width; ++x) {
      const std::size_t k = fine.frame.index(x, y);
      if (!fine.object[k]) continue;
      const auto [u, v] = fine.frame.centre(x, y);
      double best = 1e300, best_same = 1e300;
      for (std::size_t n = 0; n < h.pts.size(); ++n) {
        if (h.d[n].state != PointState::Visible) continue;
        const Vec3 p = h.cam.project(h.scene.spec().world(h.pts.points[n]));
        const double dist = std::hypot(p.x() - u, p.y() - v) / h.img.frame.pixel;
        best = std::min(best, dist);
        if (h.pts.objects[n] == fine.object[k]) best_same = std::min(best_same, dist);
      }
      any.push_back(best);
      same.push_back(best_same);
    }
  std::sort(any.begin(), any.end());
  std::sort(same.begin(), same.end());
  ASSERT_EQ(m.coverage.samples, any.size());
  EXPECT_NEAR(m.coverage.max, any.back(), 1e-12);
  EXPECT_NEAR(m.coverage.median, any[(any.size() + 1) / 2 - 1], 1e-12);
  EXPECT_NEAR(m.coverage_same_object.max, same.back(), 1e-12);
  const double beyond =
      double(std::count_if(any.begin(), any.end(), [](double v) { return v > 1.0; })) /
      double(any.size());
  EXPECT_DOUBLE_EQ(m.coverage.beyond_1, beyond);
  // uncovered_fn by brute force.
  std::size_t unc = 0;
  for (std::size_t n = 0; n < h.pts.size(); ++n) {
    if (h.d[n].state == PointState::Visible) continue;
    const Vec3 q = h.cam.project(h.scene.spec().world(h.pts.points[n]));
    bool covered = false;
    for (std::size_t k = 0; k < h.pts.size(); ++k)
      if (h.d[k].state == PointState::Visible) {
        const Vec3 p = h.cam.project(h.scene.spec().world(h.pts.points[k]));
        covered |= std::hypot(p.x() - q.x(), p.y() - q.y()) <= 1.0;
      }
    unc += !covered;
  }
  EXPECT_EQ(m.uncovered_fn, unc);
}

// The paper's Fig. 6 scene at 75^3 with `true` normals: every criterion × ray model against the
// mesh reference, metrics printed to the log (tagged with the view).
std::map<std::string, Metrics> two_sphere_metrics(const Camera& cam, const std::string& view) {
  std::vector<SceneInput> in;
  for (const auto& p : paper_two_spheres()) in.push_back({p.name, p});
  const GridSpec spec = fit_grid(bounds(in), {.resolution = 75});
  VoxelizeReport rep;
  auto vz1 = voxelize_scene(in, spec, {});
  rep = std::move(vz1.report);
  const ClassifiedScene scene = classify(std::move(vz1.scene), Border::Six);
  const SurfacePoints pts = surface_points(scene);
  const SceneGeometry geo = SceneGeometry::from(in, rep);
  const auto normals = estimate_normals(scene, pts, NormalSpec::parse("true"), &geo);
  const MeshReference ref(geo);
  const auto exact = ref.exact_visible(scene, pts, cam);
  const ImageFrame frame = default_frame(spec, cam);
  const DepthImage img = render_depth_mesh(ref, cam, frame);
  const DepthImage fine = render_depth_mesh(ref, cam, frame.refined(2));

  std::map<std::string, Metrics> m;
  for (const char* crit : {"strict", "halfspace", "tangent"})
    for (const char* rays : {"6", "26"}) {
      VisibilityOptions opt;
      opt.criterion = Criterion::parse(crit);
      opt.rays = parse_ray_options(rays);
      const auto vis = compute_visibility(scene, pts, normals, cam, opt);
      const std::string key = std::string(crit) + "/" + rays;
      m[key] = compute_metrics(scene, pts, vis, exact, img, ref, cam, {}, &fine);
      const Metrics& r = m[key];
      std::cout << "[two-spheres 75^3 " << view << "] " << key << ": visible " << r.visible
                << " exact " << r.exact_visible << " tp " << r.confusion.total.tp << " fp "
                << r.confusion.total.fp << " fn " << r.confusion.total.fn << " precision "
                << r.confusion.total.precision() << " recall " << r.confusion.total.recall()
                << " uncovered_fn " << r.uncovered_fn << " intrusions " << r.intrusions
                << " (cross-object " << r.intrusions_cross_object << ", hidden-sheet "
                << r.intrusions_hidden_sheet << ", band " << r.depth_band_exceedances << ") gaps "
                << r.gaps << "/" << r.foreground_pixels << " (within tau " << r.gaps_within_tau
                << ") outline " << r.outline << " coverage median " << r.coverage.median << " p99 "
                << r.coverage.p99 << " max " << r.coverage.max << " >0.5 " << r.coverage.beyond_0_5
                << " >0.75 " << r.coverage.beyond_0_75 << " >1 " << r.coverage.beyond_1
                << " | same-object >1 " << r.coverage_same_object.beyond_1 << " max "
                << r.coverage_same_object.max << "\n";
    }
  return m;
}

// Fig. 6 lower row: `tangent` lets the far sphere show through the near one (view along −z).
TEST(PaperTwoSpheres, TangentIntrudesWhereHalfspaceDoesNot) {
  auto m = two_sphere_metrics(Camera::orthographic(Vec3(0, 0, -1)), "ortho -z");
  EXPECT_GT(m["tangent/26"].intrusions, 0u);
  EXPECT_GE(m["tangent/26"].intrusions, 2 * m["halfspace/26"].intrusions);
  EXPECT_GE(m["tangent/6"].intrusions, 2 * m["halfspace/6"].intrusions);
}

// Fig. 6 middle row: `strict` hides points whose rays graze their own surface, leaving holes.
// Along an axis every ray voxel q lies on p's projection ray, so N⊥·(q − p) = 0 and halfspace
// decides exactly as strict; an oblique view separates them.
TEST(PaperTwoSpheres, StrictCoverageIsWorseThanHalfspaceInAnObliqueView) {
  auto m = two_sphere_metrics(Camera::orthographic(Vec3(0.25, 0.35, -1)), "ortho (0.25,0.35,-1)");
  EXPECT_GT(m["strict/6"].coverage.beyond_1, m["halfspace/6"].coverage.beyond_1);
  EXPECT_GT(m["strict/26"].coverage.beyond_1, m["halfspace/26"].coverage.beyond_1);
  // Perspective from above, logged only: its rays are nearly axial, so strict and halfspace
  // differ in a handful of samples, too few to assert an ordering on.
  const Vec3 mid(0.5, 0.5, 0.5);
  two_sphere_metrics(Camera::perspective(mid + Vec3(0, 0, 2.5), mid), "persp z=3");
}

}  // namespace
}  // namespace vox
