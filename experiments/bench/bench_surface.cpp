// SPDX-License-Identifier: GPL-3.0-or-later
// Surface classification and topology checks on the paper's two-sphere scene at n^3:
// classify (parallel, dense ids), classify_reference (the plain serial one), classify_packed
// (bit boxes -> 2-bit labels) and check_object with 1 and 2 threads. items_per_second =
// voxels/s (classification) or object voxels/s (checks). Set-up (voxelization) is outside the
// timed loop. Arguments: n, threads.
//
//   build-fvox/experiments/vox_bench --benchmark_filter='Classify|Checks'
#include <benchmark/benchmark.h>
#include <tbb/global_control.h>

#include <map>
#include <memory>
#include <optional>

#include "vox/mesh/primitive.hpp"
#include "vox/surface/surface.hpp"
#include "vox/voxelize/voxelize.hpp"

namespace {

struct Prepared {
  vox::Scene dense;
  vox::PackedScene packed;
};

const Prepared& two_spheres(int res) {
  static std::map<int, std::unique_ptr<Prepared>> cache;
  auto& slot = cache[res];
  if (!slot) {
    slot = std::make_unique<Prepared>();
    std::vector<vox::SceneInput> in;
    for (auto& p : vox::paper_two_spheres()) in.push_back({p.name, p});
    const vox::GridSpec spec = vox::fit_grid(vox::bounds(in), {.resolution = res});
    slot->dense = vox::voxelize_scene(in, spec);
    slot->packed = vox::voxelize_scene_packed(in, spec);
  }
  return *slot;
}

void limit_threads(benchmark::State& state, std::optional<tbb::global_control>& g) {
  g.emplace(tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(state.range(1)));
}

void BM_ClassifyDense(benchmark::State& state) {
  std::optional<tbb::global_control> g;
  limit_threads(state, g);
  const Prepared& p = two_spheres(static_cast<int>(state.range(0)));
  for (auto _ : state) {
    vox::ClassifiedScene cs = vox::classify(p.dense);
    benchmark::DoNotOptimize(cs.labels.data().data());
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * p.dense.ids.size()));
}

void BM_ClassifyReference(benchmark::State& state) {
  const Prepared& p = two_spheres(static_cast<int>(state.range(0)));
  for (auto _ : state) {
    vox::ClassifiedScene cs = vox::classify_reference(p.dense);
    benchmark::DoNotOptimize(cs.labels.data().data());
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * p.dense.ids.size()));
}

void BM_ClassifyPacked(benchmark::State& state) {
  std::optional<tbb::global_control> g;
  limit_threads(state, g);
  const Prepared& p = two_spheres(static_cast<int>(state.range(0)));
  for (auto _ : state) {
    vox::LabelGrid2 labels = vox::classify_packed(p.packed);
    benchmark::DoNotOptimize(labels.words().data());
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * p.dense.ids.size()));
}

void BM_ChecksFarSphere(benchmark::State& state) {
  std::optional<tbb::global_control> g;
  limit_threads(state, g);
  const Prepared& p = two_spheres(static_cast<int>(state.range(0)));
  static std::map<int, std::unique_ptr<vox::ClassifiedScene>> cache;
  auto& cs = cache[static_cast<int>(state.range(0))];
  if (!cs) cs = std::make_unique<vox::ClassifiedScene>(vox::classify(p.dense));
  for (auto _ : state) {
    auto results = vox::check_object(*cs, 1);
    benchmark::DoNotOptimize(results.data());
  }
  state.SetItemsProcessed(
      static_cast<std::int64_t>(state.iterations() * cs->scene.objects[0].voxels));
}

}  // namespace

BENCHMARK(BM_ClassifyDense)
    ->ArgNames({"", "threads"})
    ->ArgsProduct({{256, 512}, {1, 2}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_ClassifyReference)
    ->ArgNames({"", "threads"})
    ->ArgsProduct({{256, 512}, {1}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_ClassifyPacked)
    ->ArgNames({"", "threads"})
    ->ArgsProduct({{256, 512}, {1, 2}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_ChecksFarSphere)
    ->ArgNames({"", "threads"})
    ->ArgsProduct({{256, 512}, {1, 2}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
