// SPDX-License-Identifier: GPL-3.0-or-later
// Mesh reference: any-hit / closest-hit against brute force over all triangles (Möller–Trumbore
// written here), and the exact visible set of a single ball against its analytic answer.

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

constexpr double kInf = std::numeric_limits<double>::infinity();

struct Tri {
  Vec3 a, b, c;
  int solid;
};

/// Möller–Trumbore: t of the hit of o + t·d with the closed triangle, if any (no culling).
std::optional<double> moller_trumbore(const Vec3& o, const Vec3& d, const Tri& tri) {
  const Vec3 e1 = tri.b - tri.a, e2 = tri.c - tri.a;
  const Vec3 pv = d.cross(e2);
  const double det = e1.dot(pv);
  if (std::abs(det) < 1e-300) return std::nullopt;  // parallel: measure zero for random rays
  const double inv = 1.0 / det;
  const Vec3 tv = o - tri.a;
  const double u = tv.dot(pv) * inv;
  if (u < 0 || u > 1) return std::nullopt;
  const Vec3 qv = tv.cross(e1);
  const double v = d.dot(qv) * inv;
  if (v < 0 || u + v > 1) return std::nullopt;
  const double t = e2.dot(qv) * inv;
  if (t < 0) return std::nullopt;
  return t;
}

struct BruteHit {
  double t;
  int solid;
};
std::optional<BruteHit> brute_closest(const std::vector<Tri>& tris, const Vec3& o, const Vec3& d,
                                      double tmax) {
  std::optional<BruteHit> best;
  for (const Tri& tri : tris)
    if (const auto t = moller_trumbore(o, d, tri); t && *t <= tmax && (!best || *t < best->t))
      best = BruteHit{*t, tri.solid};
  return best;
}

std::vector<Tri> triangles_of(const std::vector<SceneInput>& solids) {
  std::vector<Tri> out;
  for (std::size_t s = 0; s < solids.size(); ++s) {
    const auto& m = std::get<TriangleMesh>(solids[s].solid);
    for (Eigen::Index f = 0; f < m.F.rows(); ++f)
      out.push_back({m.V.row(m.F(f, 0)).transpose(), m.V.row(m.F(f, 1)).transpose(),
                     m.V.row(m.F(f, 2)).transpose(), static_cast<int>(s)});
  }
  return out;
}

SceneGeometry mesh_scene() {
  SceneGeometry g;
  g.solids.push_back({"sphere", icosphere(Vec3(0.3, 0.4, 0.5), 0.2, 2)});
  g.solids.push_back(
      {"box", box_mesh(Vec3(0.7, 0.6, 0.4), Vec3(0.1, 0.2, 0.15), rotation(Vec3(1, 2, 3), 0.7))});
  g.solids.push_back({"torus", torus_mesh(Vec3(0.5, 0.5, 0.8), 0.2, 0.06, 12, 8)});
  g.solid_of = {-1, 0, 1, 2};
  return g;
}

TEST(MeshReference, AnyHitAndClosestHitMatchBruteForce) {
  const SceneGeometry g = mesh_scene();
  const std::vector<Tri> tris = triangles_of(g.solids);
  const MeshReference ref(g);
  ASSERT_EQ(ref.num_triangles(), tris.size());
  std::mt19937 rng(12345);
  std::uniform_real_distribution<double> pos(-0.2, 1.2), len(0.05, 1.5);
  std::normal_distribution<double> gauss;
  int hits = 0, misses = 0;
  for (int n = 0; n < 3000; ++n) {
    const Vec3 o(pos(rng), pos(rng), pos(rng));
    Vec3 d(gauss(rng), gauss(rng), gauss(rng));
    if (n % 2) d = Vec3(0.5, 0.5, 0.5) + 0.3 * d - o;  // aimed near the objects
    d *= len(rng) / d.norm();                          // not unit: t is in units of |d|
    const double tmax = (n % 3 == 0) ? kInf : len(rng);
    const auto brute = brute_closest(tris, o, d, tmax);
    EXPECT_EQ(ref.any_hit(o, d, tmax), brute.has_value()) << "ray " << n;
    const auto hit = ref.closest_hit(o, d, tmax);
    ASSERT_EQ(hit.has_value(), brute.has_value()) << "ray " << n;
    if (!brute) {
      ++misses;
      continue;
    }
    ++hits;
    EXPECT_NEAR(hit->t, brute->t, 1e-9) << "ray " << n;
    EXPECT_EQ(hit->solid, brute->solid) << "ray " << n;
    EXPECT_EQ(hit->object, static_cast<ObjectId>(brute->solid + 1));
    EXPECT_LT((hit->point - (o + brute->t * d)).norm(), 1e-9);
    EXPECT_NEAR(hit->normal.norm(), 1.0, 1e-12);
  }
  EXPECT_GT(hits, 600);
  EXPECT_GT(misses, 600);
}

TEST(MeshReference, SegmentEndingBeforeTheSurfaceMisses) {
  SceneGeometry g;
  g.solids.push_back({"box", box_mesh(Vec3(0, 0, 0), Vec3(1, 1, 1))});
  g.solid_of = {-1, 0};
  const MeshReference ref(g);
  const Vec3 o(0.25, 0.125, 3), d(0, 0, -1);
  EXPECT_FALSE(ref.any_hit(o, d, 1.5));
  EXPECT_TRUE(ref.any_hit(o, d, 2.0));  // touches the top face z = 1 exactly: closed
  const auto h = ref.closest_hit(o, d);
  ASSERT_TRUE(h);
  EXPECT_DOUBLE_EQ(h->t, 2.0);
  EXPECT_TRUE(h->normal.isApprox(Vec3(0, 0, 1), 1e-12));
  EXPECT_FALSE(ref.closest_hit(o, d, 1.999));
  EXPECT_FALSE(ref.any_hit(o, -d));
}

struct BallScene {
  std::vector<SceneInput> inputs;
  ClassifiedScene scene;
  SurfacePoints points;
  SceneGeometry geometry;
};

BallScene ball_scene(const std::vector<Primitive>& prims, int res) {
  BallScene b;
  for (const auto& p : prims) b.inputs.push_back({p.name, p});
  const GridSpec spec = fit_grid(bounds(b.inputs), {.resolution = res});
  VoxelizeReport rep;
  auto vz1 = voxelize_scene(b.inputs, spec, {});
  rep = std::move(vz1.report);
  b.scene = classify(std::move(vz1.scene), Border::Six);
  b.points = surface_points(b.scene);
  b.geometry = SceneGeometry::from(b.inputs, rep);
  return b;
}

// Nothing occludes a convex ball: its exact visible set is the set of points whose true normal
// faces the viewer. Away from the terminator (|n·r̃| ≥ 0.02) the icosphere's normal agrees with
// the analytic one; near it, visibility must still equal the mesh normal's front-facing test.
void expect_front_hemisphere(const Camera& cam) {
  const Vec3 c(0.5, 0.5, 0.5);
  const double r = 0.3;
  const BallScene b = ball_scene({make_ball(c, r)}, 40);
  const MeshReference ref(b.geometry);
  const auto vis = ref.exact_visible(b.scene, b.points, cam);
  ASSERT_EQ(vis.size(), b.points.size());
  std::size_t front = 0, back = 0, ambiguous = 0;
  for (std::size_t n = 0; n < b.points.size(); ++n) {
    const Vec3 p = b.scene.spec().world(b.points.points[n]);
    const Vec3 normal = (p - c).normalized();
    const Vec3 on_ball = c + r * normal;
    const double cosine = normal.dot(cam.to_viewer(on_ball));
    const auto q = ref.query_point(b.points.objects[n], p, cam);
    EXPECT_EQ(vis[n] != 0, q.is_front_facing) << "occluded point on a convex ball";
    EXPECT_LT((q.closest - on_ball).norm(), 1e-3 * r);
    if (cosine >= 0.02) {
      EXPECT_EQ(vis[n], 1) << n;
      ++front;
    } else if (cosine <= -0.02) {
      EXPECT_EQ(vis[n], 0) << n;
      ++back;
    } else {
      ++ambiguous;
    }
  }
  EXPECT_GT(front, 500u);
  EXPECT_GT(back, 500u);
  EXPECT_LT(ambiguous, (front + back) / 10);
}

TEST(MeshReference, SingleBallOrthographicSeesTheFrontHemisphere) {
  expect_front_hemisphere(Camera::orthographic(Vec3(0, 0, -1)));
  expect_front_hemisphere(Camera::orthographic(Vec3(0.3, -0.5, -0.8)));
}

TEST(MeshReference, SingleBallPerspectiveSeesTheCapInsideTheTangentCone) {
  expect_front_hemisphere(Camera::perspective(Vec3(0.6, 0.3, 1.4), Vec3(0.5, 0.5, 0.5)));
}

TEST(MeshReference, FarBallBehindNearBallIsOccluded) {
  const BallScene b =
      ball_scene({make_ball(Vec3(0.5, 0.5, 0.3), 0.2), make_ball(Vec3(0.5, 0.5, 0.75), 0.15)}, 40);
  const MeshReference ref(b.geometry);
  const Camera cam = Camera::orthographic(Vec3(0, 0, -1));
  // The top of the far ball lies straight below the near ball.
  const auto top = ref.query_point(1, Vec3(0.5, 0.5, 0.5), cam);
  EXPECT_TRUE(top.is_front_facing);
  EXPECT_TRUE(top.is_occluded);
  // Its rim at x = 0.68 is outside the near ball's silhouette (radius 0.15 around x = 0.5).
  const auto rim = ref.query_point(1, Vec3(0.5 + 0.18, 0.5, 0.3 + 0.08), cam);
  EXPECT_TRUE(rim.is_front_facing);
  EXPECT_FALSE(rim.is_occluded);
  EXPECT_GT(ref.epsilon(), 0.0);
  EXPECT_LT(ref.epsilon(), 1e-5);
}

TEST(MeshReference, ObjectWithoutSolidIsAnError) {
  BallScene b = ball_scene({make_ball(Vec3(0.5, 0.5, 0.5), 0.3)}, 16);
  b.geometry.solid_of.assign(2, -1);
  b.geometry.solid_of[0] = -1;
  const MeshReference ref(b.geometry);
  EXPECT_THROW(ref.exact_visible(b.scene, b.points, Camera::orthographic(Vec3(0, 0, -1))),
               InvalidInput);
}

TEST(MeshReference, HalfSpaceCannotBeMeshed) {
  SceneGeometry g;
  g.solids.push_back({"floor", make_halfspace(Vec3::Zero(), Vec3(0, 0, 1))});
  g.solid_of = {-1, 0};
  EXPECT_THROW(MeshReference{g}, InvalidInput);
}

}  // namespace
}  // namespace vox
