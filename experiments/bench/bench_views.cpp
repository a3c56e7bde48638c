// SPDX-License-Identifier: GPL-3.0-or-later
// Many views of one scene (issue 19): the paper's two spheres (Fig. 6) at 512^3 loaded once
// through the scene layer (load_scene, packed), seen from 64 cameras: orthographic directions
// on a Fibonacci sphere, or perspective centres on a sphere of radius 2.5 around the grid
// centre looking at it. Normals tw:r=2 (as bench_visibility.cpp), halfspace criterion,
// 26-rays, all threads. Counter per_view_s: wall time per view.
//
// BM_ManyViews/<mode>/<perspective>/<views>, modes:
//   0 shared       the front ends' per-view work with the structures built once per scene
//                  (LoadedScene::shared_normals + LoadedScene::visibility; normals and the
//                  visibility structure prebuilt, not timed)
//   1 rays         the ray cost alone: compute_visibility on a prebuilt VisibilityAccel
//                  (the same structure the scene layer builds, from its labels)
//   2 naive        what a per-view rebuild costs: the normals, a VisibilityAccel and the
//                  decisions, every view
//   3 exact shared the exact reference's visible() (LoadedScene::reference, mesh, built once;
//                  its first visible() also computes m(p) and N of every point, which the
//                  later views reuse: that once-per-scene cost is inside the timed views)
//   4 exact naive  a new ExactReference (mesh) and its visible() every view
// The exact modes run 4 of the 64 cameras (every 16th): one view costs about a second.
// (0)/(1) is the per-view overhead of the scene layer, (2)/(0) and (4)/(3) what building once
// saves. Counters accel_builds / normals_builds / reference_builds: what one iteration (all
// its views) built, from the scene layer's stage counts (LoadedScene::count) and the naive
// mode's own VisibilityAccel builds: 0 in the shared modes, one per view in the naive ones.

#include <benchmark/benchmark.h>

#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "vox/scene/load.hpp"
#include "vox/scene/reference.hpp"
#include "vox/visibility/visibility.hpp"

namespace {

constexpr int kRes = 512;
const char* const kNormals = "tw:r=2";

/// The scene, loaded once for every benchmark of this file (not timed).
const vox::LoadedScene& scene() {
  static const vox::LoadedScene ls = [] {
    vox::LoadOptions o;
    o.resolution = kRes;
    return vox::load_scene(std::vector<std::string>{"paper:two-spheres"}, o);
  }();
  return ls;
}

/// n cameras: directions d_k on a Fibonacci sphere; orthographic along d_k, or perspective
/// from centre − 2.5 d_k (world units; the scene spans about one unit) toward the centre.
std::vector<vox::Camera> cameras(const vox::GridSpec& g, int n, bool persp) {
  const vox::Vec3 mid = g.world(vox::Vec3(g.dims[0] / 2.0, g.dims[1] / 2.0, g.dims[2] / 2.0));
  const double golden = M_PI * (3.0 - std::sqrt(5.0));
  std::vector<vox::Camera> out;
  for (int k = 0; k < n; ++k) {
    const double z = 1.0 - (2.0 * k + 1.0) / n;
    const double r = std::sqrt(1.0 - z * z);
    const vox::Vec3 d(r * std::cos(golden * k), r * std::sin(golden * k), z);
    out.push_back(persp ? vox::Camera::perspective(mid - 2.5 * d, mid)
                        : vox::Camera::orthographic(d));
  }
  return out;
}

vox::VisibilityOptions options() {
  vox::VisibilityOptions o;
  o.criterion = vox::Criterion::parse("halfspace");
  o.rays = vox::parse_ray_options("26");
  return o;
}

const char* const kModes[] = {"shared", "rays", "naive", "exact shared", "exact naive"};

void BM_ManyViews(benchmark::State& state) {
  const int mode = static_cast<int>(state.range(0));
  const bool persp = state.range(1) != 0;
  const int total = static_cast<int>(state.range(2));
  const vox::LoadedScene& ls = scene();
  const vox::NormalSpec spec = ls.normal_spec(kNormals);
  std::vector<vox::Camera> cams = cameras(ls.spec(), total, persp);
  if (mode >= 3) {  // the exact modes: every 16th camera
    std::vector<vox::Camera> some;
    for (std::size_t k = 0; k < cams.size(); k += 16) some.push_back(cams[k]);
    cams = some;
  }
  const vox::VisibilityOptions opt = options();
  // Built once, before the timed loop: what the shared modes reuse and the rays mode walks.
  const std::vector<vox::Vec3>& normals = ls.shared_normals(spec);
  static const vox::VisibilityAccel accel(ls.labels(), ls.points());
  ls.visibility(normals, cams[0], opt);  // the scene layer's structure
  const vox::MeshReferenceOptions mo{};
  if (mode == 3) ls.reference(vox::ReferenceKind::Mesh, mo);
  const std::size_t accel0 = ls.count("accel"), normals0 = ls.count("normals"),
                    ref0 = ls.count("reference");
  std::size_t visible = 0, accels = 0;
  for (auto _ : state) {
    for (const vox::Camera& cam : cams) {
      switch (mode) {
        case 0: {
          const auto v = ls.visibility(ls.shared_normals(spec), cam, opt);
          visible += v.size();
          break;
        }
        case 1: {
          const auto v = vox::compute_visibility(accel, ls.points(), normals, cam, opt);
          visible += v.size();
          break;
        }
        case 2: {
          const std::vector<vox::Vec3> n = ls.normals(spec);
          const vox::VisibilityAccel a(ls.labels(), ls.points());
          ++accels;
          const auto v = vox::compute_visibility(a, ls.points(), n, cam, opt);
          visible += v.size();
          break;
        }
        case 3: {
          const auto v = ls.reference(vox::ReferenceKind::Mesh, mo).visible(cam);
          visible += v.size();
          break;
        }
        default: {
          const vox::ExactReference ref(ls, vox::ReferenceKind::Mesh, mo);
          const auto v = ref.visible(cam);
          visible += v.size();
          break;
        }
      }
      benchmark::DoNotOptimize(visible);
    }
  }
  const double views = double(state.iterations()) * double(cams.size());
  state.counters["per_view_s"] =
      benchmark::Counter(views, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters["views"] = double(cams.size());
  state.counters["points"] = double(ls.points().size());
  const double it = double(state.iterations());
  state.counters["accel_builds"] = double(ls.count("accel") - accel0 + accels) / it;
  state.counters["normals_builds"] = double(ls.count("normals") - normals0) / it;
  state.counters["reference_builds"] = double(ls.count("reference") - ref0) / it;
  state.SetLabel(std::string(kModes[mode]) + (persp ? ", perspective" : ", orthographic"));
}

BENCHMARK(BM_ManyViews)
    ->ArgsProduct({{0, 1, 2}, {0, 1}, {64}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(1);
BENCHMARK(BM_ManyViews)
    ->ArgsProduct({{3, 4}, {0, 1}, {64}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(1);

}  // namespace
