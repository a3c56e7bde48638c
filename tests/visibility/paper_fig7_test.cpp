// SPDX-License-Identifier: GPL-3.0-or-later
// The paper's Fig. 7 on the built-in scene paper:two-cuboids (vox::paper_two_cuboids, the
// function `vox visible paper:two-cuboids` and `vox run paper-fig7` use), at the harness's
// 50^3 with `true` normals and the halfspace criterion: 26-connected rays fail along the left
// edge of the near cuboid, where 6-connected rays do not; head-on the two agree.

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "vox/exact/exact.hpp"
#include "vox/mesh/primitive.hpp"
#include "vox/normals/normals.hpp"
#include "vox/surface/surface.hpp"
#include "vox/visibility/visibility.hpp"
#include "vox/voxelize/voxelize.hpp"

namespace vox {
namespace {

/// The scene as the harness builds a built-in at `grid.resolution: 50` (padding 1).
struct Fig7 {
  std::vector<SceneInput> inputs;
  SceneGeometry geometry;
  ClassifiedScene scene;
  SurfacePoints points;
  std::vector<Vec3> normals;
  ObjectId far_id = 0;
  Eigen::AlignedBox3d near_box;

  Fig7() {
    const std::vector<Primitive> prims = paper_two_cuboids();
    for (const auto& p : prims) inputs.push_back({p.name, p});
    near_box = prims[1].bounds();
    FitOptions fit;
    fit.resolution = 50;
    const GridSpec g = fit_grid(bounds(inputs), fit);
    VoxelizeReport report;
    auto vz1 = voxelize_scene(inputs, g, {});
    report = std::move(vz1.report);
    Scene s = std::move(vz1.scene);
    geometry = SceneGeometry::from(inputs, report);
    far_id = report.inputs[0].objects.at(0);
    scene = classify(std::move(s), Border::Six);
    points = surface_points(scene);
    normals = estimate_normals(scene, points, NormalSpec::parse("true"), &geometry);
  }

  std::vector<PointVisibility> decide(const Camera& cam, const std::string& rays) const {
    VisibilityOptions o;
    o.criterion = Criterion::parse("halfspace");
    o.rays = parse_ray_options(rays);
    return compute_visibility(scene, points, normals, cam, o);
  }

  /// Signed offset, along x, from the near cuboid's lower left edge {x = near.min.x,
  /// z = near.min.z, y in [near.min.y, near.max.y]} to the point where p's projection ray (from
  /// p's centre along r̃_p) crosses the plane z = near.min.z of the near cuboid's bottom face:
  /// > 0 when the ray enters the near cuboid through its bottom face, < 0 when it passes left
  /// of it; NaN when it crosses that plane beside the edge's y extent. Every point of a
  /// projection ray projects to the same image point, so a small offset means: in the image, p
  /// lies on the projection of that edge, i.e. along the near cuboid's left edge (the lower
  /// left edge is the left silhouette of the near cuboid's image for rays leaning to −x).
  double left_edge_offset(const Camera& cam, std::size_t n) const {
    const Vec3 p = scene.spec().world(points.points[n]);
    const Vec3 r = cam.to_viewer(p);
    const Vec3 a = near_box.min();
    const Vec3 q = p + ((a.z() - p.z()) / r.z()) * r;
    if (q.y() < near_box.min().y() || q.y() > near_box.max().y()) return std::nan("");
    return q.x() - a.x();
  }
};

const Fig7& fig7() {
  static const Fig7 f;
  return f;
}

/// Far-cuboid points visible with 26-rays whose 6-ray is stopped.
std::vector<std::size_t> leaks(const Fig7& f, const std::vector<PointVisibility>& v26,
                               const std::vector<PointVisibility>& v6) {
  std::vector<std::size_t> out;
  for (std::size_t n = 0; n < f.points.size(); ++n)
    if (f.points.objects[n] == f.far_id && v26[n].state == PointState::Visible &&
        v6[n].state != PointState::Visible)
      out.push_back(n);
  return out;
}

// A leak along the left edge: the projection ray enters the near cuboid through its bottom
// face within 2 h of the lower left edge (0 <= offset < 2 h). Reason for the bound: the near
// cuboid's voxel centres lie within h/2 of its faces and a 6-ray visits only voxels whose cube
// the ray crosses, so a 6-ray stopped at the edge voxel and a 26-ray (within h/2 of the line in
// its non-driving axes) that steps diagonally past it both run within about 1.5 h of the edge.
// Such a ray meets the near cuboid, so the exact references hide the point.
void expect_fig7_failure(const Camera& cam, const char* view) {
  SCOPED_TRACE(view);
  const Fig7& f = fig7();
  const GridSpec& g = f.scene.spec();
  const double h = g.h;
  const auto v26 = f.decide(cam, "26"), v6 = f.decide(cam, "6");
  const std::vector<std::size_t> pts = leaks(f, v26, v6);
  const auto mesh = MeshReference(f.geometry).exact_visible(f.scene, f.points, cam);
  const auto cubes = cube_visible(f.scene, f.points, cam);
  std::size_t along_edge = 0;
  for (std::size_t n : pts) {
    const Coord& c = f.points.points[n];
    SCOPED_TRACE("point (" + std::to_string(c[0]) + "," + std::to_string(c[1]) + "," +
                 std::to_string(c[2]) + ")");
    const Coord& b = v6[n].blocker;
    ASSERT_TRUE(g.contains(b));
    const bool by_near = f.scene.scene.ids.at(b) != f.far_id;
    const double offset = f.left_edge_offset(cam, n);
    if (offset >= 0 && offset < 2.0 * h) {
      // The paper's failure: the 26-ray slips past the near cuboid's left edge that the
      // projection ray cuts. Both exact references hide the point: 26 is wrong, 6 right.
      ++along_edge;
      EXPECT_FALSE(mesh[n]) << "mesh reference";
      EXPECT_FALSE(cubes[n]) << "cube reference";
    } else {
      // Any other difference is not an occlusion by the near cuboid at all (the projection
      // ray passes left of it, or far from its edge): the 6-ray was stopped by the far
      // cuboid itself (grazing along its own face, at its own edge).
      EXPECT_FALSE(by_near) << "stopped by the near cuboid away from its left edge";
    }
  }
  // The set of far-cuboid points the 26-rays show through the near cuboid's left edge is
  // not empty: the failure the paper reports.
  EXPECT_GT(along_edge, 0u);
}

TEST(PaperFig7, TwentySixRaysFailAlongNearLeftEdgeOblique) {
  expect_fig7_failure(Camera::orthographic(Vec3(0.3, 0.2, -1), Vec3(0, 1, 0)),
                      "oblique ortho (0.3,0.2,-1)");
}

TEST(PaperFig7, TwentySixRaysFailAlongNearLeftEdgePerspective) {
  expect_fig7_failure(
      Camera::perspective(Vec3(0.5, 0.5, 3.0), Vec3(0.5, 0.5, 0.5), Vec3(0, 1, 0), 40.0),
      "persp (0.5,0.5,3)");
}

// Head-on (d = (0,0,−1)) every projection ray is r̃ = (0,0,1): from p's centre the segment runs
// along the grid line through the voxel centres (i, j, k+1), (i, j, k+2), ... and never
// through a voxel edge or corner, so the 26-ray (one voxel per z-slice, x and y unchanged) and
// the 6-ray (every voxel whose cube the segment crosses) visit the same voxels: same state,
// blocker and steps for every point.
TEST(PaperFig7, HeadOnSixAndTwentySixAgree) {
  const Fig7& f = fig7();
  const Camera cam = Camera::orthographic(Vec3(0, 0, -1), Vec3(0, 1, 0));
  const auto v26 = f.decide(cam, "26"), v6 = f.decide(cam, "6");
  ASSERT_EQ(v26.size(), v6.size());
  std::size_t visible = 0;
  for (std::size_t n = 0; n < v26.size(); ++n) {
    EXPECT_EQ(v26[n].state, v6[n].state) << n;
    EXPECT_EQ(v26[n].blocker, v6[n].blocker) << n;
    EXPECT_EQ(v26[n].steps, v6[n].steps) << n;
    visible += v26[n].state == PointState::Visible;
  }
  EXPECT_GT(visible, 0u);
  EXPECT_TRUE(leaks(f, v26, v6).empty());
}

}  // namespace
}  // namespace vox
