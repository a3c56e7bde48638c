// SPDX-License-Identifier: GPL-3.0-or-later
// Voxelization throughput: exact column stabbing vs the per-voxel Side_of_triangle_mesh oracle
// on an 81 920-face icosphere (subdivision 6) filling an n^3 grid. items_per_second = voxels/s.
// Arguments: n (grid n × n × n), threads (TBB max_allowed_parallelism). The AABB tree build and
// the index-space mapping are inside the timed region: they are part of voxelizing a mesh.
//
//   build-vox/experiments/vox_bench --benchmark_filter=Voxelize
#include <benchmark/benchmark.h>
#include <tbb/global_control.h>

#include <cstdint>

#include "detail/cgal_types.hpp"
#include "vox/voxelize/voxelize.hpp"

namespace {

const vox::TriangleMesh& sphere_mesh() {
  static const vox::TriangleMesh mesh = vox::icosphere(vox::Vec3(0.01, -0.02, 0.03), 1.0, 6);
  return mesh;
}

/// n^3 grid around the sphere (n − 2 voxels across the ball plus one empty voxel each side).
vox::GridSpec grid_for(int n) {
  return vox::fit_grid(vox::bounding_box(sphere_mesh()), {.resolution = n - 2, .padding = 1});
}

void run(benchmark::State& state, vox::VoxelizeMethod method) {
  const int n = static_cast<int>(state.range(0));
  const int threads = static_cast<int>(state.range(1));
  const tbb::global_control limit(tbb::global_control::max_allowed_parallelism,
                                  static_cast<std::size_t>(threads));
  const vox::TriangleMesh& mesh = sphere_mesh();
  const vox::GridSpec spec = grid_for(n);
  vox::Grid3<std::uint8_t> mask;
  for (auto _ : state) {
    mask = vox::voxelize_mesh(mesh, spec, method);
    benchmark::DoNotOptimize(mask.data().data());
  }
  std::size_t inside = 0;
  for (auto v : mask.data()) inside += v;
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) *
                          static_cast<std::int64_t>(spec.size()));
  state.counters["faces"] = static_cast<double>(mesh.num_faces());
  state.counters["fill"] = static_cast<double>(inside) / static_cast<double>(spec.size());
}

// What producing an n^3 output mask costs by itself (allocation, zeroing, first-touch page
// faults): part of every voxelization above, listed apart so the geometric work can be read off.
void BM_AllocateMask(benchmark::State& state) {
  const vox::GridSpec spec = grid_for(static_cast<int>(state.range(0)));
  for (auto _ : state) {
    vox::Grid3<std::uint8_t> mask(spec, 0);
    benchmark::DoNotOptimize(mask.data().data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) *
                          static_cast<std::int64_t>(spec.size()));
}

// The set-up inside BM_VoxelizeStabbing, apart: the CGAL AABB tree over the index-space
// triangles (the grid size only scales the coordinates). items_per_second = triangles/s.
void BM_AabbTreeBuild(benchmark::State& state) {
  const vox::GridSpec spec = grid_for(static_cast<int>(state.range(0)));
  vox::TriangleMesh mesh_is = sphere_mesh();
  for (Eigen::Index v = 0; v < mesh_is.V.rows(); ++v)
    mesh_is.V.row(v) = spec.index(mesh_is.V.row(v).transpose()).transpose();
  for (auto _ : state) {
    const vox::detail::TriangleList triangles = vox::detail::to_triangles(mesh_is);
    vox::detail::TriangleTree tree(triangles.begin(), triangles.end());
    tree.build();
    benchmark::DoNotOptimize(tree.size());
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) *
                          static_cast<std::int64_t>(mesh_is.num_faces()));
}

void BM_VoxelizeStabbing(benchmark::State& state) {
  run(state, vox::VoxelizeMethod::Stabbing);
}
void BM_VoxelizePerVoxel(benchmark::State& state) {
  run(state, vox::VoxelizeMethod::PerVoxel);
}

}  // namespace

BENCHMARK(BM_AllocateMask)->Arg(128)->Arg(256)->Arg(512)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_AabbTreeBuild)->Arg(256)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_VoxelizeStabbing)
    ->ArgNames({"", "threads"})
    ->ArgsProduct({{128, 256, 512}, {1, 2}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_VoxelizePerVoxel)
    ->ArgNames({"", "threads"})
    ->Args({128, 1})
    ->Iterations(2)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
// Full grid, every one of the 16.8 M voxels queried once (no subsampling).
BENCHMARK(BM_VoxelizePerVoxel)
    ->ArgNames({"", "threads"})
    ->Args({256, 1})
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
