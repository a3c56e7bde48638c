// SPDX-License-Identifier: GPL-3.0-or-later
// Voxelization throughput: the fast triangle rasterizer (bytes and bits) vs the exact AABB column
// stabbing vs the per-voxel Side_of_triangle_mesh oracle on an 81 920-face icosphere
// (subdivision 6) filling an n^3 grid, and a 100 000-face torus at 2048^3 into bits; analytic
// primitives (the paper's two spheres) by rows vs per voxel (RasterOptions::reference).
// items_per_second = voxels/s. Arguments: n (grid n × n × n), threads (TBB
// max_allowed_parallelism). Tree builds and the index-space mapping are inside the timed region:
// they are part of voxelizing a mesh.
//
//   build-fvox/experiments/vox_bench --benchmark_filter=Voxelize
#include <benchmark/benchmark.h>
#include <tbb/global_control.h>

#include <cstdint>
#include <map>
#include <vector>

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

void BM_VoxelizeFast(benchmark::State& state) {
  run(state, vox::VoxelizeMethod::Fast);
}

/// Fast into a BitGrid (1 bit per voxel: 16 MiB at 512^3 instead of a 128 MiB byte mask).
void run_bits(benchmark::State& state, const vox::TriangleMesh& mesh, const vox::GridSpec& spec) {
  const int threads = static_cast<int>(state.range(1));
  const tbb::global_control limit(tbb::global_control::max_allowed_parallelism,
                                  static_cast<std::size_t>(threads));
  vox::BitGrid bits;
  for (auto _ : state) {
    bits = vox::BitGrid();  // free the previous grid first (2048^3: 1 GiB)
    bits = vox::voxelize_mesh_bits(mesh, spec);
    benchmark::DoNotOptimize(bits.words().data());
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) *
                          static_cast<std::int64_t>(spec.size()));
  state.counters["faces"] = static_cast<double>(mesh.num_faces());
  state.counters["fill"] = static_cast<double>(bits.count()) / static_cast<double>(spec.size());
}

void BM_VoxelizeFastBits(benchmark::State& state) {
  run_bits(state, sphere_mesh(), grid_for(static_cast<int>(state.range(0))));
}

/// 100 000 faces (400 × 125 segments), rotated so that no column is axis-special.
const vox::TriangleMesh& torus_100k() {
  static const vox::TriangleMesh mesh =
      vox::torus_mesh(vox::Vec3(0.01, -0.02, 0.03), 1.0, 0.45, 400, 125, vox::random_rotation(5));
  return mesh;
}

void BM_VoxelizeFastBitsTorus(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  run_bits(state, torus_100k(),
           vox::fit_grid(vox::bounding_box(torus_100k()),
                         {.resolution = n - 2, .padding = 1, .max_voxels = std::size_t{1} << 36}));
}

void BM_VoxelizeStabbing(benchmark::State& state) {
  run(state, vox::VoxelizeMethod::Stabbing);
}
void BM_VoxelizePerVoxel(benchmark::State& state) {
  run(state, vox::VoxelizeMethod::PerVoxel);
}

/// The paper's two spheres (Fig. 6) on the scene grid fitted at n voxels along its longest axis
/// (z; 2048: 1734 × 1636 × 2050 voxels), each ball rasterized into its own bit grid of the
/// whole scene, as voxelize_scene<PackedScene> does (allocation and zeroing included).
/// Args: n, reference (0: by rows, the default; 1: Primitive::contains per voxel of each ball's
/// index box). All threads. items_per_second = scene voxels/s (both grids).
const vox::GridSpec& two_spheres_grid(int n) {
  static std::map<int, vox::GridSpec> grids;
  auto it = grids.find(n);
  if (it == grids.end()) {
    Eigen::AlignedBox3d box;
    for (const vox::Primitive& p : vox::paper_two_spheres()) box.extend(p.bounds());
    it = grids.emplace(n, vox::fit_grid(box, {.resolution = n, .max_voxels = std::size_t{1} << 36}))
             .first;
  }
  return it->second;
}

void BM_RasterizeTwoSpheresBits(benchmark::State& state) {
  const vox::GridSpec& spec = two_spheres_grid(static_cast<int>(state.range(0)));
  const vox::RasterOptions options{.reference = state.range(1) != 0};
  const std::vector<vox::Primitive> balls = vox::paper_two_spheres();
  std::vector<vox::BitGrid> bits(balls.size());
  for (auto _ : state) {
    for (std::size_t b = 0; b < balls.size(); ++b) {
      bits[b] = vox::BitGrid();  // free the previous grid first (2048: 727 MB each)
      bits[b] = vox::rasterize_bits(balls[b], spec, options);
      benchmark::DoNotOptimize(bits[b].words().data());
    }
  }
  std::size_t inside = 0;
  for (const vox::BitGrid& g : bits) inside += g.count();
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) *
                          static_cast<std::int64_t>(balls.size() * spec.size()));
  state.counters["voxels"] = static_cast<double>(spec.size());
  state.counters["fill"] = static_cast<double>(inside) / static_cast<double>(spec.size());
}

/// The same into dense byte masks (n ≤ 512: 2 × 161 MB at 512).
void BM_RasterizeTwoSpheres(benchmark::State& state) {
  const vox::GridSpec& spec = two_spheres_grid(static_cast<int>(state.range(0)));
  const vox::RasterOptions options{.reference = state.range(1) != 0};
  const std::vector<vox::Primitive> balls = vox::paper_two_spheres();
  std::vector<vox::Grid3<std::uint8_t>> masks(balls.size());
  for (auto _ : state) {
    for (std::size_t b = 0; b < balls.size(); ++b) {
      masks[b] = vox::Grid3<std::uint8_t>();
      masks[b] = vox::rasterize(balls[b], spec, options);
      benchmark::DoNotOptimize(masks[b].data().data());
    }
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) *
                          static_cast<std::int64_t>(balls.size() * spec.size()));
}

}  // namespace

BENCHMARK(BM_RasterizeTwoSpheresBits)
    ->ArgNames({"", "reference"})
    ->Args({256, 0})
    ->Args({256, 1})
    ->Args({512, 0})
    ->Args({512, 1})
    ->Args({1024, 0})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_RasterizeTwoSpheresBits)
    ->ArgNames({"", "reference"})
    ->Args({2048, 0})
    ->Iterations(3)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_RasterizeTwoSpheres)
    ->ArgNames({"", "reference"})
    ->ArgsProduct({{256, 512}, {0, 1}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_AllocateMask)->Arg(128)->Arg(256)->Arg(512)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_AabbTreeBuild)->Arg(256)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_VoxelizeFast)
    ->ArgNames({"", "threads"})
    ->ArgsProduct({{128, 256, 512}, {1, 2}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_VoxelizeFastBits)
    ->ArgNames({"", "threads"})
    ->ArgsProduct({{128, 256, 512}, {1, 2}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_VoxelizeFastBitsTorus)
    ->ArgNames({"", "threads"})
    ->Args({2048, 2})
    ->Iterations(3)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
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
