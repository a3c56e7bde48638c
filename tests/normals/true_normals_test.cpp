// SPDX-License-Identifier: GPL-3.0-or-later
// `true` normals: closest point on the mesh with angle-weighted pseudo-normals, checked
// against analytic balls and boxes.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "vox/mesh/primitive.hpp"
#include "vox/normals/normals.hpp"
#include "vox/surface/surface.hpp"
#include "vox/voxelize/voxelize.hpp"

namespace vox {
namespace {

double angle_deg(const Vec3& a, const Vec3& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b)) * 180.0 / M_PI;
}
double max_abs_diff(const Vec3& a, const Vec3& b) {
  return (a - b).cwiseAbs().maxCoeff();
}

SceneGeometry single_solid(SceneInput in) {
  SceneGeometry g;
  g.solids.push_back(std::move(in));
  g.solid_of = {-1, 0};
  return g;
}

struct Voxelized {
  std::vector<SceneInput> inputs;
  ClassifiedScene scene;
  SceneGeometry geometry;
  SurfacePoints points;
};

Voxelized voxelize_inputs(std::vector<SceneInput> inputs, int resolution) {
  Voxelized v;
  v.inputs = std::move(inputs);
  const GridSpec spec = fit_grid(bounds(v.inputs), {.resolution = resolution});
  VoxelizeReport report;
  auto vz1 = voxelize_scene(v.inputs, spec, {});
  report = std::move(vz1.report);
  v.scene = classify(std::move(vz1.scene));
  v.geometry = SceneGeometry::from(v.inputs, report);
  v.points = surface_points(v.scene);
  return v;
}

TEST(TrueNormals, IcosphereAgreesWithBallGradient) {
  const Vec3 c(0.1, -0.2, 0.05);
  const double R = 1.0;
  auto v = voxelize_inputs({{"icosphere", icosphere(c, R, 4)}}, 40);
  ASSERT_GT(v.points.size(), 1000u);
  const auto N = estimate_normals(v.scene, v.points, NormalSpec::parse("true"), &v.geometry);
  ASSERT_EQ(N.size(), v.points.size());
  double sum = 0, worst = 0;
  for (std::size_t n = 0; n < N.size(); ++n) {
    EXPECT_NEAR(N[n].norm(), 1.0, 1e-12);
    const double a = angle_deg(N[n], v.scene.spec().world(v.points.points[n]) - c);
    sum += a;
    worst = std::max(worst, a);
  }
  // Subdivision 4: adjacent face normals differ by about 4°, so a face normal is within
  // about 2.5° of the radial direction anywhere over its face.
  EXPECT_LT(worst, 3.0);
  EXPECT_LT(sum / N.size(), 1.5);
}

TEST(TrueNormals, PrimitiveBallIsItsGradient) {
  const Vec3 c(0.1, -0.2, 0.05);
  auto v = voxelize_inputs({{"ball", make_ball(c, 1.0)}}, 32);
  const auto N = estimate_normals(v.scene, v.points, NormalSpec::parse("true"), &v.geometry);
  for (std::size_t n = 0; n < N.size(); ++n)
    EXPECT_LT(angle_deg(N[n], v.scene.spec().world(v.points.points[n]) - c), 1e-9);
}

TEST(TrueNormals, BoxMeshFeaturesAndPseudoNormals) {
  const TrueNormals tn(single_solid({"box", box_mesh(Vec3(1, 1, 1), Vec3(1, 1, 1))}));
  using F = TrueNormals::Feature;
  const Vec3 edge = Vec3(1, 1, 0).normalized(), corner = Vec3(1, 1, 1).normalized();

  auto q = tn.query(0, Vec3(2, 2, 1.3));  // on an edge
  EXPECT_EQ(q.feature, F::Edge);
  EXPECT_LT(max_abs_diff(q.normal, edge), 1e-12);
  EXPECT_LT(q.distance, 1e-12);

  q = tn.query(0, Vec3(2.5, 2.5, 0.7));  // outside, nearest to that edge
  EXPECT_EQ(q.feature, F::Edge);
  EXPECT_LT(max_abs_diff(q.normal, edge), 1e-12);
  EXPECT_LT(max_abs_diff(q.closest, Vec3(2, 2, 0.7)), 1e-12);
  EXPECT_NEAR(q.distance, std::sqrt(0.5), 1e-12);

  // Corner: every face meets it with a total angle of π/2 however the squares are split, so
  // the angle-weighted pseudo-normal is the diagonal (a plain average over the incident
  // triangles would not be).
  for (const Vec3& p : {Vec3(2, 2, 2), Vec3(3, 2.5, 4)}) {
    q = tn.query(0, p);
    EXPECT_EQ(q.feature, F::Vertex);
    EXPECT_LT(max_abs_diff(q.normal, corner), 1e-12) << q.normal.transpose();
  }
  q = tn.query(0, Vec3(0, 0, 0));
  EXPECT_LT(max_abs_diff(q.normal, -corner), 1e-12);

  q = tn.query(0, Vec3(1.9, 1.0, 1.3));  // inside, nearest to the face x = 2
  EXPECT_EQ(q.feature, F::Face);
  EXPECT_EQ(q.ties, 1);
  EXPECT_LT(max_abs_diff(q.normal, Vec3(1, 0, 0)), 1e-12);
  EXPECT_NEAR(q.distance, 0.1, 1e-12);

  q = tn.query(0, Vec3(1.8, 1.8, 1.3));  // inside, on the bisector: two faces tie
  EXPECT_EQ(q.ties, 2);
  EXPECT_LT(max_abs_diff(q.normal, edge), 1e-12);
}

TEST(TrueNormals, BoxMeshMatchesAnalyticBox) {
  // Oracle: the analytic box (distance to the boundary; inside, the nearest face's normal).
  const Vec3 c(0.3, -0.1, 0.2), half(1.0, 0.7, 0.5);
  const Primitive box = make_box(c, half);
  const TrueNormals tn(single_solid({"box", box_mesh(c, half)}));
  std::mt19937 rng(99);
  std::uniform_real_distribution<double> u(-1.5, 1.5);
  int inside = 0;
  for (int t = 0; t < 2000; ++t) {
    const Vec3 p = c + Vec3(u(rng), u(rng), u(rng));
    const Vec3 q = (p - c).cwiseAbs() - half;
    const double dist =
        box.contains(p) ? -q.maxCoeff() : q.cwiseMax(0.0).norm();  // distance to the boundary
    const auto r = tn.query(0, p);
    EXPECT_NEAR(r.distance, dist, 1e-12);
    EXPECT_NEAR(r.normal.norm(), 1.0, 1e-12);
    if (box.contains(p)) {
      ++inside;
      EXPECT_LT(max_abs_diff(r.normal, box.normal(p)), 1e-12) << p.transpose();
    } else {
      // Outside, p − closest lies in the normal cone of the closest feature, which for a
      // box is within 55° of the feature's pseudo-normal (a corner: acos(1/√3)).
      EXPECT_GT(r.normal.dot(p - r.closest), 0.57 * (p - r.closest).norm());
      if (r.feature == TrueNormals::Feature::Face) {
        EXPECT_LT(angle_deg(r.normal, p - r.closest), 1e-6);
      }
    }
  }
  EXPECT_GT(inside, 100);
}

TEST(TrueNormals, VoxelCentreOnBoxEdgeGetsPseudoNormal) {
  // Box [2,6]^3 on a unit grid: voxel centres 2..6 are in the closed box, and the centres
  // on its edges and corners lie exactly on the mesh.
  GridSpec g;
  g.dims = {10, 10, 10};
  Scene s;
  s.ids = IdGrid(g, 0);
  for (std::size_t v = 0; v < g.size(); ++v) {
    const Coord c = g.coord(v);
    s.ids[v] = (c.i >= 2 && c.i <= 6 && c.j >= 2 && c.j <= 6 && c.k >= 2 && c.k <= 6) ? 1 : 0;
  }
  s.recount();
  const ClassifiedScene cs = classify(std::move(s));
  const SceneGeometry geo = single_solid({"box", box_mesh(Vec3(4, 4, 4), Vec3(2, 2, 2))});
  const SurfacePoints sp = surface_points(cs);
  ASSERT_EQ(sp.size(), 125u - 27u);
  const auto N = estimate_normals(cs, sp, NormalSpec::parse("true"), &geo);
  for (std::size_t n = 0; n < sp.size(); ++n) {
    const Coord c = sp.points[n];
    Vec3 expected = Vec3::Zero();  // the sum of the normals of the faces through the centre
    for (int a = 0; a < 3; ++a) expected[a] = c[a] == 6 ? 1 : (c[a] == 2 ? -1 : 0);
    EXPECT_LT(max_abs_diff(N[n], expected.normalized()), 1e-12)
        << c.i << "," << c.j << "," << c.k << ": " << N[n].transpose();
  }
  // Serial queries agree bit for bit with the parallel pass.
  const TrueNormals tn(geo);
  for (std::size_t n = 0; n < sp.size(); ++n)
    EXPECT_EQ(tn.normal(0, cs.spec().world(sp.points[n])), N[n]);
}

TEST(TrueNormals, EachObjectUsesItsOwnSolid) {
  const Vec3 a(-1.5, 0, 0), b(1.5, 0.2, 0);
  auto v = voxelize_inputs({{"a", make_ball(a, 1.0)}, {"b", icosphere(b, 1.0, 4)}}, 48);
  ASSERT_EQ(v.geometry.solid_of.size(), 3u);
  const auto N = estimate_normals(v.scene, v.points, NormalSpec::parse("true"), &v.geometry);
  for (std::size_t n = 0; n < N.size(); ++n) {
    const Vec3 c = v.points.objects[n] == 1 ? a : b;
    EXPECT_LT(angle_deg(N[n], v.scene.spec().world(v.points.points[n]) - c), 3.0);
  }
}

TEST(TrueNormals, MissingGeometryIsAnError) {
  auto v = voxelize_inputs({{"a", make_ball(Vec3::Zero(), 1.0)}}, 12);
  SceneGeometry none;
  none.solid_of = {-1, -1};
  for (const SceneGeometry* g : std::vector<const SceneGeometry*>{nullptr, &none}) {
    try {
      estimate_normals(v.scene, v.points, NormalSpec::parse("true"), g);
      ADD_FAILURE();
    } catch (const InvalidInput& e) {
      EXPECT_NE(std::string(e.what()).find(
                    "normals 'true' need the source mesh or primitive of object 1"),
                std::string::npos)
          << e.what();
    }
  }
  TriangleMesh empty;
  EXPECT_THROW(TrueNormals(single_solid({"empty.off", empty})), InvalidInput);
}

TEST(TrueNormals, TrueIsTheReferenceForTw) {
  // The pipeline as the experiments use it: tw against true on an icosphere.
  auto v = voxelize_inputs({{"icosphere", icosphere(Vec3::Zero(), 1.0, 4)}}, 48);
  const auto truth = estimate_normals(v.scene, v.points, NormalSpec::parse("true"), &v.geometry);
  const auto zh =
      angular_error(estimate_normals(v.scene, v.points, NormalSpec::parse("zh")), truth);
  const auto tw = angular_error(
      estimate_normals(v.scene, v.points, NormalSpec::parse("tw:r=3,win=ball,w=gauss")), truth);
  EXPECT_LT(tw.mean, zh.mean);
  EXPECT_LT(tw.mean, 6.0);
}

}  // namespace
}  // namespace vox
