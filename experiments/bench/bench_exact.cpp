// SPDX-License-Identifier: GPL-3.0-or-later
// Exact references on the paper's two-sphere scene (Fig. 6), orthographic along −z, at 128^3
// and 256^3: mesh-reference build, per-point exact visibility (mesh and cube references) and
// exact depth images, next to the discrete method (halfspace, 26-rays) on the same points.
// Scene set-up (rasterization, classification, `true` normals) is done once per resolution and
// not timed; BM_MeshReferenceBuild times the reference's construction apart from its queries.
// The mesh benchmarks use the default (Certified) backend and report its counters: `tests`
// (triangle decisions per iteration) and `fallbacks` (those that needed CGAL's exact
// predicate); the *Cgal variants run the same queries on ExactBackend::Cgal (the oracle).

#include <benchmark/benchmark.h>

#include <map>
#include <memory>

#include "vox/exact/exact.hpp"
#include "vox/mesh/primitive.hpp"
#include "vox/normals/normals.hpp"
#include "vox/surface/surface.hpp"
#include "vox/visibility/visibility.hpp"
#include "vox/voxelize/voxelize.hpp"

namespace {

struct ExactPrepared {
  vox::ClassifiedScene scene;
  vox::SurfacePoints points;
  vox::SceneGeometry geometry;
  std::vector<vox::Vec3> normals;
  std::unique_ptr<vox::MeshReference> reference;
  std::unique_ptr<vox::MeshReference> cgal;  ///< ExactBackend::Cgal, built on first use

  const vox::MeshReference& backend(bool use_cgal) {
    if (!use_cgal) return *reference;
    if (!cgal)
      cgal = std::make_unique<vox::MeshReference>(
          geometry, vox::MeshReferenceOptions{.backend = vox::ExactBackend::Cgal});
    return *cgal;
  }
};

ExactPrepared& exact_two_spheres(int res) {
  static std::map<int, std::unique_ptr<ExactPrepared>> cache;
  auto& p = cache[res];
  if (!p) {
    p = std::make_unique<ExactPrepared>();
    std::vector<vox::SceneInput> in;
    for (auto& prim : vox::paper_two_spheres()) in.push_back({prim.name, prim});
    const auto spec = vox::fit_grid(vox::bounds(in), {.resolution = res});
    vox::VoxelizeReport rep;
    auto vz1 = vox::voxelize_scene(in, spec, {});
    rep = std::move(vz1.report);
    p->scene = vox::classify(std::move(vz1.scene), vox::Border::Six);
    p->points = vox::surface_points(p->scene);
    p->geometry = vox::SceneGeometry::from(in, rep);
    p->normals =
        vox::estimate_normals(p->scene, p->points, vox::NormalSpec::parse("true"), &p->geometry);
    p->reference = std::make_unique<vox::MeshReference>(p->geometry);
  }
  return *p;
}

const vox::Camera& ortho() {
  static const vox::Camera cam = vox::Camera::orthographic(vox::Vec3(0, 0, -1));
  return cam;
}

void BM_MeshReferenceBuild(benchmark::State& state) {
  const auto& p = exact_two_spheres(static_cast<int>(state.range(0)));
  for (auto _ : state) {
    vox::MeshReference ref(p.geometry);
    benchmark::DoNotOptimize(ref.num_triangles());
  }
  state.counters["triangles"] = double(p.reference->num_triangles());
}
BENCHMARK(BM_MeshReferenceBuild)->Arg(128)->Unit(benchmark::kMillisecond)->Iterations(3);

void certified_counters(benchmark::State& state, const vox::MeshReference& ref) {
  const auto st = ref.certified_stats();
  const double it = static_cast<double>(state.iterations());
  state.counters["tests"] = static_cast<double>(st.tests) / it;
  state.counters["fallbacks"] = static_cast<double>(st.fallbacks) / it;
}

// items = surface points decided (closest point + normal for all, a shadow ray for the
// front-facing ones); queries_per_s counts the shadow rays.
void exact_visible_mesh(benchmark::State& state, bool use_cgal) {
  auto& p = exact_two_spheres(static_cast<int>(state.range(0)));
  const vox::MeshReference& ref = p.backend(use_cgal);
  std::size_t front = 0;
  ref.reset_certified_stats();
  for (auto _ : state) {
    auto v = ref.exact_visible(p.scene, p.points, ortho());
    benchmark::DoNotOptimize(v.data());
  }
  certified_counters(state, ref);
  for (std::size_t n = 0; n < p.points.size(); ++n)
    front += vox::Vec3(p.normals[n]).dot(-ortho().forward()) > 0;
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations() * p.points.size()));
  state.counters["points_per_s"] =
      benchmark::Counter(double(state.iterations() * p.points.size()), benchmark::Counter::kIsRate);
  state.counters["points"] = double(p.points.size());
  state.counters["front_facing"] = double(front);
}
void BM_ExactVisibleMesh(benchmark::State& state) {
  exact_visible_mesh(state, false);
}
void BM_ExactVisibleMeshCgal(benchmark::State& state) {
  exact_visible_mesh(state, true);
}
// At 512 the workload is BM_VisExactMesh/512's (same scene, points and camera); the Cgal twin
// is the in-run baseline of issue #19's exact-reference target.
BENCHMARK(BM_ExactVisibleMesh)
    ->Arg(128)
    ->Arg(256)
    ->Arg(512)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(3);
BENCHMARK(BM_ExactVisibleMeshCgal)
    ->Arg(128)
    ->Arg(256)
    ->Arg(512)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(3);

void BM_ExactVisibleCubes(benchmark::State& state) {
  const auto& p = exact_two_spheres(static_cast<int>(state.range(0)));
  for (auto _ : state) {
    auto v = vox::cube_visible(p.scene, p.points, ortho());
    benchmark::DoNotOptimize(v.data());
  }
  state.counters["points_per_s"] =
      benchmark::Counter(double(state.iterations() * p.points.size()), benchmark::Counter::kIsRate);
  state.counters["points"] = double(p.points.size());
}
BENCHMARK(BM_ExactVisibleCubes)
    ->Arg(128)
    ->Arg(256)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(3);

// items = pixel centre rays (closest hit each).
void depth_image_mesh(benchmark::State& state, bool use_cgal) {
  auto& p = exact_two_spheres(static_cast<int>(state.range(0)));
  const vox::MeshReference& ref = p.backend(use_cgal);
  const auto frame = vox::default_frame(p.scene.spec(), ortho());
  ref.reset_certified_stats();
  for (auto _ : state) {
    auto img = vox::render_depth_mesh(ref, ortho(), frame);
    benchmark::DoNotOptimize(img.depth.data());
  }
  certified_counters(state, ref);
  state.counters["rays_per_s"] =
      benchmark::Counter(double(state.iterations() * frame.size()), benchmark::Counter::kIsRate);
  state.counters["pixels"] = double(frame.size());
}
void BM_DepthImageMesh(benchmark::State& state) {
  depth_image_mesh(state, false);
}
void BM_DepthImageMeshCgal(benchmark::State& state) {
  depth_image_mesh(state, true);
}
BENCHMARK(BM_DepthImageMesh)
    ->Arg(128)
    ->Arg(256)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(3);
BENCHMARK(BM_DepthImageMeshCgal)
    ->Arg(128)
    ->Arg(256)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(3);

void BM_DepthImageCubes(benchmark::State& state) {
  const auto& p = exact_two_spheres(static_cast<int>(state.range(0)));
  const auto frame = vox::default_frame(p.scene.spec(), ortho());
  for (auto _ : state) {
    auto img = vox::render_depth_cubes(p.scene.scene, ortho(), frame);
    benchmark::DoNotOptimize(img.depth.data());
  }
  state.counters["rays_per_s"] =
      benchmark::Counter(double(state.iterations() * frame.size()), benchmark::Counter::kIsRate);
  state.counters["pixels"] = double(frame.size());
}
BENCHMARK(BM_DepthImageCubes)
    ->Arg(128)
    ->Arg(256)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(3);

// The discrete method on the same points and normals, for the ratio.
void BM_DiscreteHalfspace26(benchmark::State& state) {
  const auto& p = exact_two_spheres(static_cast<int>(state.range(0)));
  vox::VisibilityOptions opt;
  opt.criterion = vox::Criterion::parse("halfspace");
  opt.rays = vox::parse_ray_options("26");
  for (auto _ : state) {
    auto v = vox::compute_visibility(p.scene, p.points, p.normals, ortho(), opt);
    benchmark::DoNotOptimize(v.data());
  }
  state.counters["points_per_s"] =
      benchmark::Counter(double(state.iterations() * p.points.size()), benchmark::Counter::kIsRate);
  state.counters["points"] = double(p.points.size());
}
BENCHMARK(BM_DiscreteHalfspace26)
    ->Arg(128)
    ->Arg(256)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(3);

}  // namespace
