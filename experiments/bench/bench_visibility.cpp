// SPDX-License-Identifier: GPL-3.0-or-later
// Visibility of the paper's two-sphere scene (Fig. 6): halfspace criterion, 6- and 26-rays,
// orthographic and perspective, at 256^3 and 512^3. Scene set-up (rasterization,
// classification, normals) is done once per resolution and not timed in the visibility
// benchmarks; BM_NormalsTwoSpheres times the tw estimator on the same scene.

#include <benchmark/benchmark.h>

#include <map>
#include <memory>

#include "vox/mesh/primitive.hpp"
#include "vox/surface/surface.hpp"
#include "vox/visibility/visibility.hpp"
#include "vox/voxelize/voxelize.hpp"

namespace {

struct Prepared {
  vox::ClassifiedScene scene;
  vox::SurfacePoints points;
  std::vector<vox::Vec3> normals;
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
    p->scene = vox::classify(vox::voxelize_scene(in, spec), vox::Border::Six);
    p->points = vox::surface_points(p->scene);
    p->normals = vox::estimate_normals(p->scene, p->points, vox::NormalSpec::parse("tw:r=2"));
  }
  return *p;
}

// Args: resolution, rays (6 or 26), perspective (0/1).
void BM_VisibilityHalfspace(benchmark::State& state) {
  const auto& p = two_spheres(static_cast<int>(state.range(0)));
  vox::VisibilityOptions opt;
  opt.criterion = vox::Criterion::parse("halfspace");
  opt.rays = vox::parse_ray_options(state.range(1) == 6 ? "6" : "26");
  const auto& spec = p.scene.spec();
  const vox::Vec3 mid = spec.world(
      vox::Vec3(spec.dims[0] / 2.0, spec.dims[1] / 2.0, spec.dims[2] / 2.0));
  const vox::Camera cam =
      state.range(2) ? vox::Camera::perspective(mid + vox::Vec3(0, 0, 2.5), mid)
                     : vox::Camera::orthographic(vox::Vec3(0, 0, -1));
  std::size_t rays = 0, steps = 0;
  for (auto _ : state) {
    auto res = vox::compute_visibility(p.scene, p.points, p.normals, cam, opt);
    for (const auto& r : res) {
      rays += r.state != vox::PointState::BackFacing;
      steps += static_cast<std::size_t>(r.steps);
    }
    benchmark::DoNotOptimize(res.data());
  }
  state.counters["rays_per_s"] = benchmark::Counter(double(rays), benchmark::Counter::kIsRate);
  state.counters["steps_per_s"] = benchmark::Counter(double(steps), benchmark::Counter::kIsRate);
  state.counters["points"] = double(p.points.size());
  state.SetLabel(std::string(state.range(1) == 6 ? "6-rays " : "26-rays ") +
                 (state.range(2) ? "perspective" : "orthographic"));
}
BENCHMARK(BM_VisibilityHalfspace)
    ->ArgsProduct({{256, 512}, {6, 26}, {0, 1}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(3);

void BM_NormalsTwoSpheres(benchmark::State& state) {
  const auto& p = two_spheres(static_cast<int>(state.range(0)));
  const auto spec = vox::NormalSpec::parse("tw:r=2");
  for (auto _ : state) {
    auto n = vox::estimate_normals(p.scene, p.points, spec);
    benchmark::DoNotOptimize(n.data());
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations() * p.points.size()));
}
BENCHMARK(BM_NormalsTwoSpheres)->Arg(256)->Arg(512)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(3);

}  // namespace
