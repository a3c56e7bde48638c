// SPDX-License-Identifier: GPL-3.0-or-later
// Surface classification and topology checks on the paper's two-sphere scene at n^3:
// classify (parallel, dense ids), classify with `reference` (the plain serial one),
// classify_packed (bit boxes -> 2-bit labels) and check_object with 1 and 2 threads.
// items_per_second = voxels/s (classification) or object voxels/s (checks). Set-up
// (voxelization) is outside the timed loop. Arguments: n, threads.
// CheckMeshDense / CheckMeshPacked: check_object on a shared mesh (0 = bunny, 1 = armadillo)
// voxelized at n^3 (voxelize_scene<PackedScene>), dense (classify(to_scene(...))) vs packed
// (classify_packed); all threads. Meshes from $VOX_SHARED_MESHES or ../shared/meshes next to
// the checkout; skipped when absent.
//
//   build/experiments/vox_bench --benchmark_filter='Classify|Checks|CheckMesh'
#include <benchmark/benchmark.h>
#include <tbb/global_control.h>

#include <cstdlib>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <utility>

#include "vox/mesh/mesh.hpp"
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
    slot->dense = vox::voxelize_scene(in, spec).scene;
    slot->packed = vox::voxelize_scene<vox::PackedScene>(in, spec).scene;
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
    vox::ClassifiedScene cs = vox::classify(p.dense, vox::Border::Six, {.reference = true});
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

std::filesystem::path shared_meshes() {
  if (const char* env = std::getenv("VOX_SHARED_MESHES")) return env;
  return std::filesystem::path(__FILE__).parent_path() / ".." / ".." / ".." / "shared" / "meshes";
}

/// A shared mesh voxelized (packed) at res^3 and classified both ways (the dense form on
/// request: 3 bytes per grid voxel). nullptr when the mesh is absent.
struct MeshScene {
  vox::PackedScene packed;
  vox::LabelGrid2 labels;
  std::unique_ptr<vox::ClassifiedScene> dense;
};

MeshScene* mesh_scene(int which, int res, bool dense) {
  static std::map<std::pair<int, int>, std::unique_ptr<MeshScene>> cache;
  const char* file = which == 0 ? "bunny.obj" : "armadillo.obj";
  auto& slot = cache[{which, res}];
  if (!slot) {
    const std::filesystem::path path = shared_meshes() / file;
    if (!std::filesystem::exists(path)) return nullptr;
    const std::vector<vox::SceneInput> in{{file, vox::read_mesh(path)}};
    const vox::GridSpec spec =
        vox::fit_grid(vox::bounds(in), {.resolution = res, .max_voxels = std::size_t{1} << 36});
    slot = std::make_unique<MeshScene>();
    slot->packed = vox::voxelize_scene<vox::PackedScene>(in, spec).scene;
    slot->labels = vox::classify_packed(slot->packed);
  }
  if (dense && !slot->dense)
    slot->dense =
        std::make_unique<vox::ClassifiedScene>(vox::classify(vox::to_scene(slot->packed)));
  return slot.get();
}

void BM_CheckMeshDense(benchmark::State& state) {
  MeshScene* m =
      mesh_scene(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)), true);
  if (!m) return state.SkipWithError("shared meshes not found");
  for (auto _ : state) {
    auto results = vox::check_object(*m->dense, 1);
    benchmark::DoNotOptimize(results.data());
  }
  state.SetLabel(m->packed.objects[0].info.name);
  state.SetItemsProcessed(
      static_cast<std::int64_t>(state.iterations() * m->packed.objects[0].info.voxels));
}

void BM_CheckMeshPacked(benchmark::State& state) {
  MeshScene* m =
      mesh_scene(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)), false);
  if (!m) return state.SkipWithError("shared meshes not found");
  for (auto _ : state) {
    auto results = vox::check_object(m->packed, m->labels, 1);
    benchmark::DoNotOptimize(results.data());
  }
  state.SetLabel(m->packed.objects[0].info.name);
  state.SetItemsProcessed(
      static_cast<std::int64_t>(state.iterations() * m->packed.objects[0].info.voxels));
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
BENCHMARK(BM_CheckMeshDense)
    ->ArgNames({"mesh", ""})
    ->ArgsProduct({{0, 1}, {256, 512}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_CheckMeshPacked)
    ->ArgNames({"mesh", ""})
    ->ArgsProduct({{0, 1}, {256, 512}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
