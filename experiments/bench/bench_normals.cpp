// SPDX-License-Identifier: GPL-3.0-or-later
// Normal estimators on a rasterized ball: items_per_second = surface points per second.
// Set-up (rasterization, classification, the AABB tree of `true`) is outside the timed loop.
// Real time: the estimators run on TBB worker threads.
#include <benchmark/benchmark.h>

#include <map>
#include <memory>

#include "vox/mesh/primitive.hpp"
#include "vox/normals/normals.hpp"
#include "vox/surface/surface.hpp"
#include "vox/voxelize/voxelize.hpp"

namespace {

struct BallScene {
  std::vector<vox::SceneInput> inputs;
  vox::ClassifiedScene scene;
  vox::SurfacePoints points;
};

/// The unit ball at `res` voxels across, built once per resolution.
const BallScene& ball_scene(int res) {
  static std::map<int, std::unique_ptr<BallScene>> cache;
  auto& slot = cache[res];
  if (!slot) {
    slot = std::make_unique<BallScene>();
    slot->inputs = {{"ball", vox::make_ball(vox::Vec3::Zero(), 1.0)}};
    const vox::GridSpec spec = vox::fit_grid(vox::bounds(slot->inputs), {.resolution = res});
    slot->scene = vox::classify(vox::voxelize_scene(slot->inputs, spec).scene);
    slot->points = vox::surface_points(slot->scene);
  }
  return *slot;
}

void run_estimator(benchmark::State& state, const char* spec_text) {
  const BallScene& b = ball_scene(static_cast<int>(state.range(0)));
  const vox::NormalSpec spec = vox::NormalSpec::parse(spec_text);
  for (auto _ : state) {
    auto normals = vox::estimate_normals(b.scene, b.points, spec);
    benchmark::DoNotOptimize(normals.data());
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) *
                          static_cast<std::int64_t>(b.points.size()));
  state.counters["points"] = static_cast<double>(b.points.size());
}

void BM_NormalsTW(benchmark::State& state) {
  run_estimator(state, "tw:r=2,win=cube,w=one");
}
void BM_NormalsTWBallGauss3(benchmark::State& state) {
  run_estimator(state, "tw:r=3,win=ball,w=gauss");
}
void BM_NormalsZH(benchmark::State& state) {
  run_estimator(state, "zh");
}
void BM_NormalsPCA(benchmark::State& state) {
  run_estimator(state, "pca:r=3");
}
void BM_NormalsCD(benchmark::State& state) {
  run_estimator(state, "cd:r=2");
}

/// `true` from an icosphere (20·4^5 faces) standing for the ball: closest-point queries only.
void BM_NormalsTrue(benchmark::State& state) {
  const BallScene& b = ball_scene(static_cast<int>(state.range(0)));
  vox::SceneGeometry geometry;
  geometry.solids = {{"icosphere", vox::icosphere(vox::Vec3::Zero(), 1.0, 5)}};
  geometry.solid_of = {-1, 0};
  const vox::TrueNormals tn(geometry);  // tree build: not timed
  for (auto _ : state) {
    auto normals = tn.normals(b.scene, b.points);
    benchmark::DoNotOptimize(normals.data());
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) *
                          static_cast<std::int64_t>(b.points.size()));
  state.counters["points"] = static_cast<double>(b.points.size());
}

}  // namespace

BENCHMARK(BM_NormalsTW)->Arg(128)->Arg(256)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_NormalsTWBallGauss3)->Arg(128)->Arg(256)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_NormalsZH)->Arg(128)->Arg(256)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_NormalsPCA)->Arg(128)->Arg(256)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_NormalsCD)->Arg(128)->Arg(256)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_NormalsTrue)->Arg(128)->Arg(256)->Unit(benchmark::kMillisecond)->UseRealTime();
