// SPDX-License-Identifier: GPL-3.0-or-later
// Many views of one scene: the visibility structure, the normals of an estimator and the exact
// references are built once per scene (the stage counts say so) and every view gives what a
// fresh per-view computation gives (the plain visibility implementation, a fresh normal
// estimate and a fresh ExactReference).
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <thread>
#include <vector>

#include "vox/core/error.hpp"
#include "vox/scene/load.hpp"
#include "vox/scene/reference.hpp"

using namespace vox;

namespace {

constexpr int kViews = 8;

/// Orthographic views on a Fibonacci sphere, and every other one a perspective view from
/// outside the grid toward its centre.
std::vector<Camera> views(const GridSpec& g) {
  std::vector<Camera> out;
  const Vec3 centre =
      g.world(Vec3(0.5 * (g.dims[0] - 1), 0.5 * (g.dims[1] - 1), 0.5 * (g.dims[2] - 1)));
  const double radius = 2.0 * g.h * Vec3(g.dims[0], g.dims[1], g.dims[2]).norm();
  const double golden = M_PI * (3.0 - std::sqrt(5.0));
  for (int n = 0; n < kViews; ++n) {
    const double z = 1.0 - (2.0 * n + 1.0) / kViews;
    const double r = std::sqrt(1.0 - z * z);
    const Vec3 d(r * std::cos(golden * n), r * std::sin(golden * n), z);
    out.push_back(n % 2 ? Camera::perspective(centre - radius * d, centre)
                        : Camera::orthographic(d));
  }
  return out;
}

LoadedScene two_spheres(Storage storage) {
  LoadOptions o;
  o.resolution = 24;
  o.storage = storage;
  return load_scene(std::vector<std::string>{"paper:two-spheres"}, o);
}

void expect_same(const std::vector<PointVisibility>& a, const std::vector<PointVisibility>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t n = 0; n < a.size(); ++n) {
    EXPECT_EQ(a[n].state, b[n].state) << n;
    EXPECT_EQ(a[n].blocker, b[n].blocker) << n;
    EXPECT_EQ(a[n].steps, b[n].steps) << n;
  }
}

const MeshReferenceOptions kCoarse{.primitive_detail = 3};

}  // namespace

TEST(SceneReuse, ManyViewsBuildEachPartOnceAndMatchFreshComputation) {
  for (Storage storage : {Storage::Packed, Storage::Dense}) {
    const LoadedScene ls = two_spheres(storage);
    const NormalSpec spec = ls.normal_spec("tw:r=2");
    const std::vector<Camera> cams = views(ls.spec());
    const std::vector<Vec3>* first = nullptr;
    for (const RayModel model : {RayModel::Six, RayModel::TwentySix}) {
      VisibilityOptions o;
      o.rays.model = model;
      for (const Camera& cam : cams) {
        const std::vector<Vec3>& nrm = ls.shared_normals(spec);
        if (!first) first = &nrm;
        EXPECT_EQ(&nrm, first);  // the same array for every view
        const auto vis = ls.visibility(nrm, cam, o);
        const auto mesh = ls.reference(ReferenceKind::Mesh, kCoarse).visible(cam);
        const auto cubes = ls.reference(ReferenceKind::Cubes).visible(cam);
        // Fresh per view: the normals again, the plain implementation (no structure), a new
        // reference each.
        const std::vector<Vec3> fresh_normals = ls.normals(spec);
        EXPECT_EQ(nrm, fresh_normals);
        VisibilityOptions plain = o;
        plain.reference = true;
        expect_same(vis, compute_visibility(ls.dense(), ls.points(), fresh_normals, cam, plain));
        EXPECT_EQ(mesh, ExactReference(ls, ReferenceKind::Mesh, kCoarse).visible(cam));
        EXPECT_EQ(cubes, ExactReference(ls, ReferenceKind::Cubes).visible(cam));
      }
    }
    const std::size_t views_run = 2 * cams.size();
    EXPECT_EQ(ls.count("accel"), 1u) << to_string(storage);
    EXPECT_EQ(ls.count("visibility"), views_run);
    // One shared computation, plus the fresh one per view above.
    EXPECT_EQ(ls.count("normals"), 1 + views_run);
    // Two shared references (mesh, cubes), plus two fresh ones per view.
    EXPECT_EQ(ls.count("reference"), 2 + 2 * views_run);
  }
}

TEST(SceneReuse, OneNormalArrayPerEstimatorAndOneReferencePerKindAndOptions) {
  const LoadedScene ls = two_spheres(Storage::Packed);
  NormalStats tw_stats, again;
  const auto& tw = ls.shared_normals(ls.normal_spec("tw:r=2"), &tw_stats);
  const auto& zh = ls.shared_normals(ls.normal_spec("zh"));
  EXPECT_EQ(ls.count("normals"), 2u);
  // The same estimator by another spelling (canonical name) is the same array; the statistics
  // of its computation come back.
  EXPECT_EQ(&ls.shared_normals(ls.normal_spec("tw:r=2,win=cube,w=one"), &again), &tw);
  EXPECT_EQ(&ls.shared_normals(ls.normal_spec("zh")), &zh);
  EXPECT_EQ(ls.count("normals"), 2u);
  EXPECT_EQ(again.points, tw_stats.points);
  EXPECT_EQ(again.fallbacks, tw_stats.fallbacks);
  NormalStats fresh;
  EXPECT_EQ(tw, ls.normals(ls.normal_spec("tw:r=2"), &fresh));
  EXPECT_EQ(fresh.fallbacks, tw_stats.fallbacks);
  EXPECT_EQ(zh, ls.normals(ls.normal_spec("zh")));

  const ExactReference& a = ls.reference(ReferenceKind::Mesh, kCoarse);
  EXPECT_EQ(&ls.reference(ReferenceKind::Mesh, kCoarse), &a);
  const ExactReference& b = ls.reference(ReferenceKind::Mesh, {.primitive_detail = 2});
  EXPECT_NE(&b, &a);  // other options, another reference
  const ExactReference& c = ls.reference(ReferenceKind::Cubes);
  // The cube reference has no options: any give the same one.
  EXPECT_EQ(&ls.reference(ReferenceKind::Cubes, kCoarse), &c);
  EXPECT_EQ(c.kind(), ReferenceKind::Cubes);
  EXPECT_EQ(a.kind(), ReferenceKind::Mesh);
  EXPECT_EQ(ls.count("reference"), 3u);
}

TEST(SceneReuse, MixedRaysRebuildTheStructureOnceThenEveryModelSharesIt) {
  const LoadedScene ls = two_spheres(Storage::Packed);
  const auto& nrm = ls.shared_normals(ls.normal_spec("tw:r=2"));
  const std::vector<Camera> cams = views(ls.spec());
  for (const RayModel model : {RayModel::Six, RayModel::Mixed, RayModel::TwentySix}) {
    VisibilityOptions o;
    o.rays.model = model;
    VisibilityOptions plain = o;
    plain.reference = true;
    for (const Camera& cam : cams)
      expect_same(ls.visibility(nrm, cam, o),
                  compute_visibility(ls.dense(), ls.points(), nrm, cam, plain));
  }
  EXPECT_EQ(ls.count("accel"), 2u);  // without, then with mixed rays
  EXPECT_EQ(ls.count("visibility"), 3 * cams.size());
}

TEST(SceneReuse, KeptReferencesAndNormalsSurviveMovingTheScene) {
  LoadedScene ls = two_spheres(Storage::Packed);
  const Camera cam = views(ls.spec())[1];  // perspective
  const auto& nrm = ls.shared_normals(ls.normal_spec("tw:r=2"));
  const auto cubes = ls.reference(ReferenceKind::Cubes).visible(cam);
  const ExactReference own(ls, ReferenceKind::Cubes);
  const LoadedScene moved = std::move(ls);
  EXPECT_EQ(&moved.shared_normals(moved.normal_spec("tw:r=2")), &nrm);
  EXPECT_EQ(moved.reference(ReferenceKind::Cubes).visible(cam), cubes);
  EXPECT_EQ(own.visible(cam), cubes);  // made before the move
  EXPECT_EQ(moved.count("normals"), 1u);
  EXPECT_EQ(moved.count("reference"), 2u);
}

TEST(SceneReuse, AReferenceTheSceneCannotHaveIsRefusedEachTime) {
  // A scene without its solids (as a volume file): no mesh reference, every time (nothing
  // half-built is kept).
  LoadedScene src = two_spheres(Storage::Dense);
  const LoadedScene ls = load_scene(src.dense().scene, SceneGeometry{});
  EXPECT_THROW(ls.reference(ReferenceKind::Mesh), InvalidInput);
  EXPECT_THROW(ls.reference(ReferenceKind::Mesh), InvalidInput);
  EXPECT_EQ(ls.count("reference"), 0u);
  EXPECT_NO_THROW(ls.reference(ReferenceKind::Cubes));
  EXPECT_EQ(ls.count("reference"), 1u);
}

TEST(SceneReuse, ExactViewsShareTheClosestPointsAndGiveThePerPointDecision) {
  // ExactReference::visible computes m(p) and N once (closest_points) and decides every view
  // from them. Oracles: the fused per-point path (MeshReference::exact_visible on the grid and
  // the points) and query_point per point, for every view; the first views run on two threads
  // at once (one computes the shared half, the other waits for it).
  const LoadedScene ls = two_spheres(Storage::Packed);
  const std::vector<Camera> cams = views(ls.spec());
  const ExactReference& ref = ls.reference(ReferenceKind::Mesh, kCoarse);
  const MeshReference& mesh = *ref.mesh();
  std::vector<std::uint8_t> first[2];
  std::thread other([&] { first[1] = ref.visible(cams[1]); });
  first[0] = ref.visible(cams[0]);
  other.join();
  for (std::size_t v = 0; v < cams.size(); ++v) {
    const auto shared = v < 2 ? first[v] : ref.visible(cams[v]);
    EXPECT_EQ(shared, mesh.exact_visible(ls.spec(), ls.points(), cams[v])) << "view " << v;
    std::size_t visible = 0;
    for (std::size_t n = 0; n < ls.points().size(); n += 7) {
      const auto q =
          mesh.query_point(ls.points().objects[n], ls.spec().world(ls.points().points[n]), cams[v]);
      EXPECT_EQ(shared[n], q.is_visible() ? 1 : 0) << "view " << v << " point " << n;
    }
    for (const auto b : shared) visible += b;
    EXPECT_GT(visible, 0u) << "view " << v;
  }
  const auto cp = mesh.closest_points(ls.spec(), ls.points());
  ASSERT_EQ(cp.closest.size(), ls.points().size());
  const auto q0 =
      mesh.query_point(ls.points().objects[0], ls.spec().world(ls.points().points[0]), cams[0]);
  EXPECT_EQ(cp.closest[0], q0.closest);
  EXPECT_EQ(cp.normal[0], q0.normal);
  MeshReference::ClosestPoints bad = cp;
  bad.normal.pop_back();
  EXPECT_THROW((void)mesh.exact_visible(bad, cams[0]), InvalidInput);
}
