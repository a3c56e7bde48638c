// SPDX-License-Identifier: GPL-3.0-or-later
// Discrete ray traversal alone: N random rays in a 256^3 grid, from random voxels toward
// random directions (orthographic) or random centres of projection outside the grid
// (perspective, arg 1). items_per_second = voxel steps. Ray set-up is part of the timing
// (one constructor per ray, as in the visibility walk); the random rays are generated once.
// BM_RayMixed uses a mask with a solid ball (radius 64) in the middle, so both kinds of
// steps occur (dilated once, outside the timing; BM_RayMixedBlockTest reads the 3x3x3 block
// of the plain mask instead). Mixed counts its listed voxels, fewer than the 6 ray's, and
// reads the mask at every step: compare it with BM_Ray6ReadMask (one read per voxel), not
// with BM_Ray6, which touches no memory.

#include <benchmark/benchmark.h>

#include <random>
#include <vector>

#include "vox/ray/discrete_ray.hpp"

namespace {

constexpr int kN = 256;
constexpr int kRays = 4096;
const std::array<int, 3> kDims{kN, kN, kN};

struct Rays {
  std::vector<vox::Coord> p;
  std::vector<vox::RayTarget> target;
};

const Rays& rays(bool perspective) {
  static Rays cache[2];
  Rays& r = cache[perspective];
  if (r.p.empty()) {
    std::mt19937_64 rng(perspective ? 2 : 1);
    std::uniform_int_distribution<int> voxel(0, kN - 1);
    std::normal_distribution<double> g;
    for (int n = 0; n < kRays; ++n) {
      r.p.push_back({voxel(rng), voxel(rng), voxel(rng)});
      vox::Vec3 d(g(rng), g(rng), g(rng));
      d.normalize();
      r.target.push_back(
          perspective ? vox::RayTarget::toward_point(vox::Vec3::Constant(kN / 2.0) + 2.0 * kN * d)
                      : vox::RayTarget::along(d));
    }
  }
  return r;
}

const vox::Grid3<std::uint8_t>& ball_mask() {
  static vox::Grid3<std::uint8_t> g;
  if (g.size() == 0) {
    g = vox::Grid3<std::uint8_t>(vox::GridSpec{kDims});
    for (int k = 0; k < kN; ++k)
      for (int j = 0; j < kN; ++j)
        for (int i = 0; i < kN; ++i) {
          const double x = i - kN / 2.0, y = j - kN / 2.0, z = k - kN / 2.0;
          g.at({i, j, k}) = x * x + y * y + z * z <= 64.0 * 64.0;
        }
  }
  return g;
}

/// `read`: also read one mask byte per listed voxel, as a visibility walk reads labels.
void run(benchmark::State& state, vox::RayOptions options, const vox::Grid3<std::uint8_t>* near,
         const vox::Grid3<std::uint8_t>* read = nullptr) {
  const Rays& r = rays(state.range(0) != 0);
  std::int64_t steps = 0;
  unsigned sum = 0;
  for (auto _ : state) {
    for (int n = 0; n < kRays; ++n) {
      vox::DiscreteRay ray(r.p[n], r.target[n], kDims, options, near);
      vox::Coord q;
      while (ray.next(q)) {
        benchmark::DoNotOptimize(q);
        if (read) sum += read->at(q);
        ++steps;
      }
    }
  }
  benchmark::DoNotOptimize(sum);
  state.SetItemsProcessed(steps);
  state.counters["rays_per_second"] = benchmark::Counter(
      static_cast<double>(state.iterations()) * kRays, benchmark::Counter::kIsRate);
}

void BM_Ray26(benchmark::State& state) {
  run(state, {vox::RayModel::TwentySix}, nullptr);
}
void BM_Ray6(benchmark::State& state) {
  run(state, {vox::RayModel::Six, vox::TiePolicy::FixedAxisOrder}, nullptr);
}
void BM_Ray6ReadMask(benchmark::State& state) {  // the 6 ray plus one mask read per voxel
  run(state, {vox::RayModel::Six, vox::TiePolicy::FixedAxisOrder}, nullptr, &ball_mask());
}
void BM_Ray6Supercover(benchmark::State& state) {
  run(state, {vox::RayModel::Six, vox::TiePolicy::Supercover}, nullptr);
}
void BM_RayMixed(benchmark::State& state) {
  static const auto dilated = vox::dilate26(ball_mask());
  run(state, {vox::RayModel::Mixed, vox::TiePolicy::FixedAxisOrder, true}, &dilated);
}
void BM_RayMixedBlockTest(benchmark::State& state) {  // near = objects: 3x3x3 block reads
  run(state, {vox::RayModel::Mixed, vox::TiePolicy::FixedAxisOrder}, &ball_mask());
}

}  // namespace

BENCHMARK(BM_Ray26)->Name("BM_Ray26/256")->Arg(0)->Arg(1);
BENCHMARK(BM_Ray6)->Name("BM_Ray6/256")->Arg(0)->Arg(1);
BENCHMARK(BM_Ray6ReadMask)->Name("BM_Ray6ReadMask/256")->Arg(0)->Arg(1);
BENCHMARK(BM_Ray6Supercover)->Name("BM_Ray6Supercover/256")->Arg(0)->Arg(1);
BENCHMARK(BM_RayMixed)->Name("BM_RayMixed/256")->Arg(0)->Arg(1);
BENCHMARK(BM_RayMixedBlockTest)->Name("BM_RayMixedBlockTest/256")->Arg(0)->Arg(1);
