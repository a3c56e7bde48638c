// SPDX-License-Identifier: GPL-3.0-or-later
// The intrusion test (classify_intrusions) on hand-made scenes whose answers follow from the
// construction: two boxes with an occluder (cross-object, grazing), a folded sheet and a torus
// (hidden sheet), a ball seen with the halfspace decision (nothing), for both exact solids
// (voxel cubes and meshes). Every number in a comment is worked out from the coordinates.

#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "vox/exact/exact.hpp"
#include "vox/mesh/primitive.hpp"
#include "vox/metrics/metrics.hpp"
#include "vox/normals/normals.hpp"
#include "vox/surface/surface.hpp"
#include "vox/visibility/visibility.hpp"
#include "vox/voxelize/voxelize.hpp"

namespace vox {
namespace {

PointVisibility visible() {
  PointVisibility v;
  v.state = PointState::Visible;
  return v;
}

/// A scene of hand-placed voxel boxes (inclusive index ranges) and points declared visible.
struct Boxes {
  ClassifiedScene scene;
  SurfacePoints pts;
  std::vector<PointVisibility> d;
  explicit Boxes(GridSpec spec) {
    scene.scene.ids = IdGrid(spec);
    scene.labels = Grid3<Label>(spec, Label::Empty);
  }
  void box(ObjectId id, Coord lo, Coord hi) {
    for (int k = lo.k; k <= hi.k; ++k)
      for (int j = lo.j; j <= hi.j; ++j)
        for (int i = lo.i; i <= hi.i; ++i) scene.scene.ids.at(Coord{i, j, k}) = id;
  }
  void point(Coord c) {
    pts.points.push_back(c);
    pts.objects.push_back(scene.scene.ids.at(c));
    d.push_back(visible());
  }
};

// Far box (object 1): x, y ∈ [3, 15], z ∈ [2, 4]; near box (object 2): x, y ∈ [5, 9],
// z ∈ [12, 14], i.e. cubes [4.5, 9.5]² × [11.5, 14.5]. Orthographic view along
// d = (0.45, 0, −1): from a top voxel (x0, 7, 4) the ray to the camera is x = x0 − 0.45 (z − 4),
// length factor √(1 + 0.45²) = 1.0966 per unit of z.
//  - A = (9, 7, 4): inside the near box for z ∈ [11.5, 14] (x ≥ 4.5 ⇔ z ≤ 14): 2.74 ≥ √3/2,
//    the ray from the camera enters it at z = 14 (x = 4.5), 10 × 1.0966 = 11.0 nearer than A
//    → cross-object.
//  - B = (8, 7, 4): inside for z ∈ [11.5, 11.78]: 0.30 < √3/2 (a graze); the first hit
//    (z = 11.78) is 8.5 nearer, more than τ_depth, and the way back into the far box stays inside
//    it → a band exceedance, not an intrusion.
//  - C = (15, 7, 4): at z = 14.5, x = 10.28 > 9.5: the near box is missed → nothing.
const Vec3 kOblique(0.45, 0, -1);

Boxes two_boxes() {
  Boxes b(GridSpec{{20, 20, 20}, Vec3::Zero(), 1.0});
  b.box(1, {3, 3, 2}, {15, 15, 4});
  b.box(2, {5, 5, 12}, {9, 9, 14});
  b.point({9, 7, 4});
  b.point({8, 7, 4});
  b.point({15, 7, 4});
  return b;
}

TEST(Intrusions, TwoBoxesCubeReference) {
  const Boxes b = two_boxes();
  const CubeSolids solids(b.scene.scene);
  const Camera cam = Camera::orthographic(kOblique);
  const auto k = classify_intrusions(b.scene, b.pts, b.d, solids, cam);
  ASSERT_EQ(k.size(), 3u);
  EXPECT_EQ(k[0], IntrusionKind::CrossObject);
  EXPECT_EQ(k[1], IntrusionKind::DepthBand);
  EXPECT_EQ(k[2], IntrusionKind::None);

  // The same through compute_metrics (a depth image of the cubes for the image metrics).
  const DepthImage img = render_depth_cubes(b.scene.scene, cam, default_frame(b.scene.spec(), cam));
  const std::vector<std::uint8_t> exact(3, 1);
  const Metrics m = compute_metrics(b.scene, b.pts, b.d, exact, img, solids, cam);
  EXPECT_EQ(m.intrusions_cross_object, 1u);
  EXPECT_EQ(m.intrusions_hidden_sheet, 0u);
  EXPECT_EQ(m.intrusions, 1u);
  EXPECT_EQ(m.depth_band_exceedances, 1u);

  // The tolerances are named and act as defined: A's ray runs 2.74 inside the near box.
  MetricsOptions deep;
  deep.min_inside_voxels = 3.0;
  EXPECT_EQ(classify_intrusions(b.scene, b.pts, b.d, solids, cam, deep)[0],
            IntrusionKind::DepthBand);
  MetricsOptions shallow;
  shallow.min_inside_voxels = 0.25;  // B's 0.30 graze now counts
  EXPECT_EQ(classify_intrusions(b.scene, b.pts, b.d, solids, cam, shallow)[1],
            IntrusionKind::CrossObject);
  MetricsOptions far;
  far.tau_cross_voxels = 11.5;  // A's hit is 11.0 nearer
  EXPECT_EQ(classify_intrusions(b.scene, b.pts, b.d, solids, cam, far)[0],
            IntrusionKind::DepthBand);
  MetricsOptions bad;
  bad.sheet_band_voxels = -1;
  EXPECT_THROW(classify_intrusions(b.scene, b.pts, b.d, solids, cam, bad), InvalidInput);
}

TEST(Intrusions, TwoBoxesMeshReference) {
  // The same two boxes as meshes: far [2.5, 15.5]² × [1.5, 4.5], near [4.5, 9.5]² × [11.5, 14.5].
  const Boxes b = two_boxes();
  SceneGeometry geo;
  geo.solids.push_back({"far", make_box(Vec3(9, 9, 3), Vec3(6.5, 6.5, 1.5))});
  geo.solids.push_back({"near", make_box(Vec3(7, 7, 13), Vec3(2.5, 2.5, 1.5))});
  geo.solid_of = {-1, 0, 1};
  const MeshReference ref(geo);
  const auto k = classify_intrusions(b.scene, b.pts, b.d, ref, Camera::orthographic(kOblique));
  ASSERT_EQ(k.size(), 3u);
  EXPECT_EQ(k[0], IntrusionKind::CrossObject);
  EXPECT_EQ(k[1], IntrusionKind::DepthBand);
  EXPECT_EQ(k[2], IntrusionKind::None);
  // Perspective from above the far box, through the near box: centre (7, 7, 40). The ray from
  // (7, 7, 4) runs vertically through the whole near box (3 voxels): cross-object; from
  // (14, 14, 4) it stays outside x, y ≤ 9.5 above z = 11.5 (x = 14 − 7 (z − 4)/36 ≥ 12.2).
  Boxes p = two_boxes();
  p.pts = {};
  p.d.clear();
  p.point({7, 7, 4});
  p.point({14, 14, 4});
  const auto kp = classify_intrusions(p.scene, p.pts, p.d, ref,
                                      Camera::perspective(Vec3(7, 7, 40), Vec3(7, 7, 0)));
  EXPECT_EQ(kp[0], IntrusionKind::CrossObject);
  EXPECT_EQ(kp[1], IntrusionKind::None);
}

// A folded sheet (object 1): top slab z ∈ [10, 11], bottom slab z ∈ [2, 3], joined by a wall
// x ∈ [3, 4], all over y ∈ [3, 15], x ∈ [3, 15]. Seen along −z, the bottom slab's top voxel
// (8, 8, 3) declared visible: its ray enters the object at z = 11.5, leaves the top slab at
// z = 9.5 and crosses the empty fold down to z = 3.5; at z = 6.5 it is 3 voxels from both
// slabs and 3.5 from the wall, beyond √3/2 → hidden sheet. The top slab's (12, 12, 11) is
// seen directly → nothing. With a one-voxel fold (slabs z ∈ [5, 6] and [2, 3]) the empty
// layer z ∈ [3.5, 4.5] is at most 0.5 from the object: within the band, and the first hit is
// 3.5 > τ_depth nearer → band exceedance.
TEST(Intrusions, HiddenSheetOfAFold) {
  const auto fold = [](int top_lo, int top_hi) {
    Boxes b(GridSpec{{20, 20, 20}, Vec3::Zero(), 1.0});
    b.box(1, {3, 3, top_lo}, {15, 15, top_hi});
    b.box(1, {3, 3, 2}, {15, 15, 3});
    b.box(1, {3, 3, 2}, {4, 15, top_hi});
    b.point({8, 8, 3});
    b.point({12, 12, top_hi});
    return b;
  };
  const Camera cam = Camera::orthographic(Vec3(0, 0, -1));
  const Boxes wide = fold(10, 11);
  const auto k =
      classify_intrusions(wide.scene, wide.pts, wide.d, CubeSolids(wide.scene.scene), cam);
  EXPECT_EQ(k[0], IntrusionKind::HiddenSheet);
  EXPECT_EQ(k[1], IntrusionKind::None);
  MetricsOptions wide_band;
  wide_band.sheet_band_voxels = 3.1;  // 3 from the slabs at z = 6.5: now within the band
  EXPECT_EQ(classify_intrusions(wide.scene, wide.pts, wide.d, CubeSolids(wide.scene.scene), cam,
                                wide_band)[0],
            IntrusionKind::DepthBand);
  const Boxes thin = fold(5, 6);
  const auto kt =
      classify_intrusions(thin.scene, thin.pts, thin.d, CubeSolids(thin.scene.scene), cam);
  EXPECT_EQ(kt[0], IntrusionKind::DepthBand);
  EXPECT_EQ(kt[1], IntrusionKind::None);
}

// A torus (R = 6, r = 2) whose axis is world y, seen along −z: the ray at x = y = 0 meets the
// upper tube (z ∈ [4, 8]), crosses the hole (|z| < 4, up to 4 from the tube) and enters the
// lower tube (z ∈ [−8, −4]). The lower tube's point (0, 0, −4.5) declared visible → hidden
// sheet; the upper tube's (0, 0, 7.5) is seen directly → nothing. Mesh reference (the torus
// mesh's chord error is far below the 4 − √3/2 margin).
TEST(Intrusions, HiddenSheetOfATorus) {
  Eigen::Matrix3d R;
  R << 1, 0, 0, 0, 0, 1, 0, -1, 0;  // local z (the torus axis) → world y
  SceneGeometry geo;
  geo.solids.push_back({"torus", make_torus(Vec3::Zero(), 6, 2, R)});
  geo.solid_of = {-1, 0};
  const MeshReference ref(geo);
  Boxes b(GridSpec{{21, 21, 21}, Vec3(-10, -10, -10.5), 1.0});
  // Points only (the cube ids are not used by the mesh reference).
  for (const Coord c : {Coord{10, 10, 6}, Coord{10, 10, 18}}) {
    b.pts.points.push_back(c);
    b.pts.objects.push_back(1);
    b.d.push_back(visible());
  }
  ASSERT_EQ(b.scene.spec().world(Coord{10, 10, 6}), Vec3(0, 0, -4.5));
  const auto k = classify_intrusions(b.scene, b.pts, b.d, ref, Camera::orthographic({0, 0, -1}));
  EXPECT_EQ(k[0], IntrusionKind::HiddenSheet);
  EXPECT_EQ(k[1], IntrusionKind::None);
  // Perspective from (0, 0, 30) looking down: the same two verdicts (the rays are the z axis).
  const auto kp = classify_intrusions(b.scene, b.pts, b.d, ref,
                                      Camera::perspective(Vec3(0, 0, 30), Vec3::Zero()));
  EXPECT_EQ(kp[0], IntrusionKind::HiddenSheet);
  EXPECT_EQ(kp[1], IntrusionKind::None);
}

// A ball of radius 10 voxels seen head-on with the halfspace decision: every visible point's
// ray enters the ball once and reaches its centre voxel inside the ball (convex) → no
// intrusion of either kind, orthographic and perspective, mesh and cube references.
TEST(Intrusions, BallHeadOnHalfspaceHasNone) {
  std::vector<SceneInput> in{{"ball", make_ball(Vec3::Zero(), 1.0)}};
  const GridSpec spec = fit_grid(bounds(in), {.resolution = 24});
  VoxelizeReport rep;
  auto vz1 = voxelize_scene(in, spec, {});
  rep = std::move(vz1.report);
  const ClassifiedScene scene = classify(std::move(vz1.scene), Border::Six);
  const SurfacePoints pts = surface_points(scene);
  const SceneGeometry geo = SceneGeometry::from(in, rep);
  const auto normals = estimate_normals(scene, pts, NormalSpec::parse("true"), &geo);
  const MeshReference ref(geo);
  const CubeSolids cubes(scene.scene);
  for (const Camera& cam :
       {Camera::orthographic(Vec3(0, 0, -1)), Camera::perspective(Vec3(0, 0, 4), Vec3::Zero())}) {
    VisibilityOptions opt;
    opt.criterion = Criterion::parse("halfspace");
    const auto vis = compute_visibility(scene, pts, normals, cam, opt);
    std::size_t shown = 0;
    for (const auto& v : vis) shown += v.state == PointState::Visible;
    ASSERT_GT(shown, 100u);
    for (const ExactSolids* s :
         {static_cast<const ExactSolids*>(&ref), static_cast<const ExactSolids*>(&cubes)})
      for (const IntrusionKind k : classify_intrusions(scene, pts, vis, *s, cam)) {
        EXPECT_NE(k, IntrusionKind::CrossObject);
        EXPECT_NE(k, IntrusionKind::HiddenSheet);
      }
  }
}

TEST(Intrusions, VisiblePointWithoutSolidIsRefused) {
  const Boxes b = two_boxes();
  SceneGeometry geo;
  geo.solids.push_back({"far", make_box(Vec3(9, 9, 3), Vec3(6.5, 6.5, 1.5))});
  geo.solid_of = {-1, 0};  // object 2 has no solid
  const MeshReference ref(geo);
  Boxes c = b;
  c.pts.objects[0] = 2;
  EXPECT_THROW(classify_intrusions(c.scene, c.pts, c.d, ref, Camera::orthographic(kOblique)),
               InvalidInput);
}

TEST(MetricFields, OneListNamesEveryOutput) {
  std::set<std::string> names, columns;
  for (const MetricField& f : metric_fields()) {
    EXPECT_TRUE(names.insert(f.name).second) << "duplicate " << f.name;
    EXPECT_TRUE(columns.insert(f.column()).second) << "duplicate column " << f.column();
    EXPECT_FALSE(f.description.empty()) << f.name;
    ASSERT_NE(f.value, nullptr) << f.name;
  }
  for (const char* n : {"intrusions", "intrusions_cross_object", "intrusions_hidden_sheet",
                        "depth_band_exceedances", "tau_cross_voxels", "min_inside_voxels",
                        "sheet_band_voxels", "gaps_within_tau", "coverage.median"})
    EXPECT_TRUE(names.count(n)) << n;
  EXPECT_TRUE(columns.count("coverage_same_object_beyond_1"));
  // to_lines writes every field of the list, once, in list order.
  Metrics m;
  m.intrusions_hidden_sheet = 7;
  const std::string lines = m.to_lines();
  std::size_t at = 0;
  for (const MetricField& f : metric_fields()) {
    const std::size_t p = lines.find(f.name + " " + f.format(m) + "\n", at);
    ASSERT_NE(p, std::string::npos) << f.name;
    at = p;
  }
  EXPECT_NE(lines.find("intrusions_hidden_sheet 7\n"), std::string::npos);
}

}  // namespace
}  // namespace vox
