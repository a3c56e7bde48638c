// SPDX-License-Identifier: GPL-3.0-or-later
// Visibility of the paper's two-sphere scene (Fig. 6) at 512^3 (and 256^3): halfspace
// criterion, 6- and 26-rays, orthographic (0,0,−1) and perspective. Three ways to decide the
// same points, in one run so that ratios are meaningful on a noisy machine:
//  - BM_VisFast:      the fast path on a prebuilt VisibilityAccel, all threads (2 cores);
//    BM_VisFastOneThread the same on one thread, in CPU time (steadier on a shared machine);
//  - BM_VisReference: the plain walk (VisibilityOptions::reference), one thread;
//  - BM_VisExactMesh: exact mesh visibility (MeshReference, certified backend), all threads
//    (its CGAL-backend twin, the in-run baseline: BM_ExactVisibleMeshCgal/512, bench_exact.cpp).
// BM_VisFast's counter eff_steps_per_s is the number of voxels the plain reference walks (the
// steps of every ray, identical in both paths) divided by the fast path's time.
// BM_VisAccelBuild times the structure's construction (once per scene, not per view), and
// BM_VisibilityHalfspace compute_visibility(ClassifiedScene) (build + query) as callers see it.
// BM_VisCriterion: the fast path per criterion (strict, tangent, halfspace, skip:2) and per
// ray model (26, 6, 6s), orthographic and perspective, at 256^3.
// Scene set-up (rasterization, classification, normals, mesh reference) is done once per
// resolution and not timed.

#include <benchmark/benchmark.h>
#include <tbb/global_control.h>

#include <map>
#include <memory>

#include "visibility/accel.hpp"
#include "vox/exact/exact.hpp"
#include "vox/mesh/primitive.hpp"
#include "vox/normals/normals.hpp"
#include "vox/surface/surface.hpp"
#include "vox/visibility/visibility.hpp"
#include "vox/voxelize/voxelize.hpp"

namespace {

struct Prepared {
  vox::ClassifiedScene scene;
  vox::SurfacePoints points;
  std::vector<vox::Vec3> normals;
  vox::SceneGeometry geometry;
  std::unique_ptr<vox::VisibilityAccel> accel;
  std::unique_ptr<vox::MeshReference> mesh;
};

const Prepared& two_spheres(int res) {
  static std::map<int, std::unique_ptr<Prepared>> cache;
  auto& p = cache[res];
  if (!p) {
    p = std::make_unique<Prepared>();
    std::vector<vox::SceneInput> in;
    for (auto& prim : vox::paper_two_spheres()) in.push_back({prim.name, prim});
    vox::FitOptions fit;
    fit.resolution = res;
    const auto spec = vox::fit_grid(vox::bounds(in), fit);
    vox::VoxelizeReport rep;
    auto vz1 = vox::voxelize_scene(in, spec, {});
    rep = std::move(vz1.report);
    p->scene = vox::classify(std::move(vz1.scene), vox::Border::Six);
    p->points = vox::surface_points(p->scene);
    p->normals = vox::estimate_normals(p->scene, p->points, vox::NormalSpec::parse("tw:r=2"));
    p->geometry = vox::SceneGeometry::from(in, rep);
    p->accel = std::make_unique<vox::VisibilityAccel>(p->scene, p->points);
  }
  return *p;
}

const vox::MeshReference& mesh_of(int res) {
  const auto& p = two_spheres(res);
  auto& m = const_cast<Prepared&>(p).mesh;
  if (!m) m = std::make_unique<vox::MeshReference>(p.geometry);
  return *m;
}

vox::Camera camera(const Prepared& p, bool persp) {
  const auto& spec = p.scene.spec();
  const vox::Vec3 mid =
      spec.world(vox::Vec3(spec.dims[0] / 2.0, spec.dims[1] / 2.0, spec.dims[2] / 2.0));
  return persp ? vox::Camera::perspective(mid + vox::Vec3(0, 0, 2.5), mid)
               : vox::Camera::orthographic(vox::Vec3(0, 0, -1));
}

vox::VisibilityOptions halfspace(int rays) {
  vox::VisibilityOptions opt;
  opt.criterion = vox::Criterion::parse("halfspace");
  opt.rays = vox::parse_ray_options(rays == 6 ? "6" : "26");
  return opt;
}

std::string label(int rays, bool persp) {
  return std::string(rays == 6 ? "6-rays " : "26-rays ") + (persp ? "perspective" : "orthographic");
}

void count(benchmark::State& state, const std::vector<vox::PointVisibility>& res,
           const Prepared& p) {
  std::size_t rays = 0, steps = 0;
  for (const auto& r : res) {
    rays += r.state != vox::PointState::BackFacing;
    steps += static_cast<std::size_t>(r.steps);
  }
  const double it = static_cast<double>(state.iterations());
  state.counters["rays_per_s"] = benchmark::Counter(it * double(rays), benchmark::Counter::kIsRate);
  // The reference walks exactly these steps (the paths agree on steps, tested).
  state.counters["eff_steps_per_s"] =
      benchmark::Counter(it * double(steps), benchmark::Counter::kIsRate);
  state.counters["steps_per_ray"] = double(steps) / double(std::max<std::size_t>(rays, 1));
  state.counters["points"] = double(p.points.size());
}

// Args: resolution, rays (6 or 26), perspective (0/1).
/// The timed loop of the fast path on the prebuilt structure, with the counters.
void time_fast(benchmark::State& state, const Prepared& p, const vox::Camera& cam,
               const vox::VisibilityOptions& opt) {
  std::vector<vox::PointVisibility> res;
  for (auto _ : state) {
    res = vox::compute_visibility(*p.accel, p.points, p.normals, cam, opt);
    benchmark::DoNotOptimize(res.data());
  }
  count(state, res, p);
}

void BM_VisFast(benchmark::State& state) {
  const auto& p = two_spheres(static_cast<int>(state.range(0)));
  time_fast(state, p, camera(p, state.range(2) != 0), halfspace(static_cast<int>(state.range(1))));
  state.SetLabel(label(static_cast<int>(state.range(1)), state.range(2) != 0) + ", 2 threads");
}

// Same arguments, one thread, timed in CPU time (rates per CPU second): steadier than
// BM_VisFast's wall time on a shared machine, for comparing versions of the walk.
void BM_VisFastOneThread(benchmark::State& state) {
  const auto& p = two_spheres(static_cast<int>(state.range(0)));
  tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
  auto& shortcuts = vox::detail::fast_path_counts();
  const std::uint64_t jumps0 = shortcuts.jumps, long0 = shortcuts.long_jumps,
                      past0 = shortcuts.past_objects, jumped0 = shortcuts.jumped_voxels,
                      counted0 = shortcuts.counted_voxels;
  time_fast(state, p, camera(p, state.range(2) != 0), halfspace(static_cast<int>(state.range(1))));
  // Shortcuts per ray (the fast path's own counts, see detail::FastPathCounts).
  const double rays = state.counters["rays_per_s"].value;  // not yet a rate: rays x iterations
  state.counters["jumps_per_ray"] = double(shortcuts.jumps - jumps0) / rays;
  state.counters["long_jumps_per_ray"] = double(shortcuts.long_jumps - long0) / rays;
  state.counters["past_objects_per_ray"] = double(shortcuts.past_objects - past0) / rays;
  state.counters["jumped_per_ray"] = double(shortcuts.jumped_voxels - jumped0) / rays;
  // Steps per ray the fast path visited one by one (neither jumped nor counted at the end).
  const double steps = state.counters["steps_per_ray"].value * rays;
  state.counters["visited_per_ray"] = (steps - double(shortcuts.jumped_voxels - jumped0) -
                                       double(shortcuts.counted_voxels - counted0)) /
                                      rays;
  state.SetLabel(label(static_cast<int>(state.range(1)), state.range(2) != 0) + ", 1 thread");
}

void BM_VisReference(benchmark::State& state) {
  const auto& p = two_spheres(static_cast<int>(state.range(0)));
  auto opt = halfspace(static_cast<int>(state.range(1)));
  opt.reference = true;
  const auto cam = camera(p, state.range(2) != 0);
  tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
  std::vector<vox::PointVisibility> res;
  for (auto _ : state) {
    res = vox::compute_visibility(p.scene, p.points, p.normals, cam, opt);
    benchmark::DoNotOptimize(res.data());
  }
  count(state, res, p);
  state.SetLabel(label(static_cast<int>(state.range(1)), state.range(2) != 0) + ", 1 thread");
}

// Args: resolution, perspective (0/1). Exact visibility of the same surface points.
void BM_VisExactMesh(benchmark::State& state) {
  const int res = static_cast<int>(state.range(0));
  const auto& p = two_spheres(res);
  const auto& mesh = mesh_of(res);
  const auto cam = camera(p, state.range(1) != 0);
  for (auto _ : state) {
    auto v = mesh.exact_visible(p.scene, p.points, cam);
    benchmark::DoNotOptimize(v.data());
  }
  state.counters["points_per_s"] = benchmark::Counter(
      double(state.iterations()) * double(p.points.size()), benchmark::Counter::kIsRate);
  state.SetLabel(std::string(state.range(1) ? "perspective" : "orthographic") + ", 2 threads");
}

void BM_VisAccelBuild(benchmark::State& state) {
  const auto& p = two_spheres(static_cast<int>(state.range(0)));
  std::size_t bytes = 0;
  for (auto _ : state) {
    vox::VisibilityAccel a(p.scene, p.points);
    bytes = a.memory_bytes();
    benchmark::DoNotOptimize(bytes);
  }
  state.counters["bytes"] = double(bytes);
  state.counters["bytes_per_point"] = double(bytes) / double(p.points.size());
}

void BM_VisibilityHalfspace(benchmark::State& state) {
  const auto& p = two_spheres(static_cast<int>(state.range(0)));
  const auto opt = halfspace(static_cast<int>(state.range(1)));
  const auto cam = camera(p, state.range(2) != 0);
  std::vector<vox::PointVisibility> res;
  for (auto _ : state) {
    res = vox::compute_visibility(p.scene, p.points, p.normals, cam, opt);
    benchmark::DoNotOptimize(res.data());
  }
  count(state, res, p);
  state.SetLabel(label(static_cast<int>(state.range(1)), state.range(2) != 0) +
                 ", with accel build");
}

BENCHMARK(BM_VisFast)
    ->ArgsProduct({{512}, {6, 26}, {0, 1}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->MinTime(0.5);
BENCHMARK(BM_VisFastOneThread)
    ->ArgsProduct({{512}, {6, 26}, {0, 1}})
    ->Unit(benchmark::kMillisecond)
    ->MinTime(0.5);
BENCHMARK(BM_VisReference)
    ->ArgsProduct({{512}, {6, 26}, {0, 1}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(2);
BENCHMARK(BM_VisExactMesh)
    ->ArgsProduct({{512}, {0, 1}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(2);
BENCHMARK(BM_VisAccelBuild)->Arg(512)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(3);
BENCHMARK(BM_VisibilityHalfspace)
    ->ArgsProduct({{256, 512}, {6, 26}, {0, 1}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(3);

// Args: resolution, criterion (0 strict, 1 tangent, 2 halfspace, 3 skip:2), rays (0: 26,
// 1: 6, 2: 6s), perspective (0/1).
void BM_VisCriterion(benchmark::State& state) {
  const auto& p = two_spheres(static_cast<int>(state.range(0)));
  const char* const criteria[] = {"strict", "tangent", "halfspace", "skip:2"};
  const char* const rays[] = {"26", "6", "6s"};
  vox::VisibilityOptions opt;
  opt.criterion = vox::Criterion::parse(criteria[state.range(1)]);
  opt.rays = vox::parse_ray_options(rays[state.range(2)]);
  time_fast(state, p, camera(p, state.range(3) != 0), opt);
  state.SetLabel(std::string(criteria[state.range(1)]) + ", " + rays[state.range(2)] + "-rays " +
                 (state.range(3) ? "perspective" : "orthographic"));
}
BENCHMARK(BM_VisCriterion)
    ->ArgsProduct({{256}, {0, 1, 2, 3}, {0, 1, 2}, {0, 1}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

void BM_NormalsTwoSpheres(benchmark::State& state) {
  const auto& p = two_spheres(static_cast<int>(state.range(0)));
  const auto spec = vox::NormalSpec::parse("tw:r=2");
  for (auto _ : state) {
    auto n = vox::estimate_normals(p.scene, p.points, spec);
    benchmark::DoNotOptimize(n.data());
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations() * p.points.size()));
}
BENCHMARK(BM_NormalsTwoSpheres)
    ->Arg(256)
    ->Arg(512)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(3);

}  // namespace
