// SPDX-License-Identifier: GPL-3.0-or-later
// `vox scale`: the large-scene pipeline on bit-packed storage (voxelize -> 6-components ->
// classify -> surface points -> tw normals -> one visibility view), with the time and the peak
// resident memory of every stage. Same decisions as `vox visible` (tests compare the PLYs).
#include <sys/resource.h>
#include <tbb/global_control.h>

#include <cstdio>
#include <memory>
#include <optional>
#include <string>

#include "common.hpp"
#include "visible.hpp"
#include "vox/io/points.hpp"
#include "vox/mesh/mesh.hpp"

namespace vox::cli {
namespace {

/// Peak resident set size of this process so far, in MiB (getrusage: KiB on Linux).
double peak_rss_mib() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_maxrss) / 1024.0;
}

struct ScaleArgs {
  std::string scene = "paper:two-spheres";
  int resolution = 1024;
  int border = 6;
  std::string components = "keep-all";
  std::string output;
  bool ascii = false;
};

std::vector<SceneInput> scale_inputs(const std::string& source) {
  if (is_builtin_scene(source)) return builtin_scene(source, nullptr);
  TriangleMesh mesh = read_mesh(source);
  const MeshReport rep = validate(mesh);
  if (!rep.is_closed() || !rep.is_manifold() || !rep.is_oriented() || rep.duplicate_faces)
    throw InvalidInput(source + ": " + rep.defects() + " (vox scale needs a closed mesh)");
  if (rep.self_intersections)
    throw InvalidInput(source + ": " + std::to_string(rep.self_intersections) +
                       " self-intersecting face pairs (vox scale needs a closed mesh)");
  return {{source, std::move(mesh)}};
}

}  // namespace

Runner add_scale(CLI::App& app) {
  auto* sub = app.add_subcommand(
      "scale",
      "Large scenes on bit-packed grids: voxelize, classify, tw normals and one visibility "
      "view, printing the time and peak memory of every stage");
  auto a = std::make_shared<ScaleArgs>();
  auto view = std::make_shared<ViewArgs>();
  sub->add_option("scene", a->scene,
                  "A closed mesh file or a built-in scene (default paper:two-spheres)");
  sub->add_option("--res", a->resolution, "Voxels along the longest axis (default 1024)")
      ->check(CLI::Range(1, 1 << 15));
  sub->add_option("--border", a->border, "Surface definition: 6 (the paper's S) or 26")
      ->check(CLI::IsMember({6, 26}));
  sub->add_option("--components", a->components,
                  "6-component policy: keep-all (default), keep-largest, fail")
      ->check(CLI::IsMember({"keep-all", "keep-largest", "fail"}));
  view->add_to(*sub);
  sub->add_option("-o,--output", a->output, "Output points (.ply, as vox visible writes them)");
  sub->add_flag("--ascii", a->ascii, "Write ASCII PLY (default: binary little-endian)");
  return [=]() {
    std::optional<tbb::global_control> limit;
    if (view->threads > 0)
      limit.emplace(tbb::global_control::max_allowed_parallelism, view->threads);
    Stopwatch total;
    auto stage = [&](const char* name, Stopwatch& sw) {
      std::printf("%-12s %8.3f s   peak RSS %8.1f MiB\n", name, sw.seconds(), peak_rss_mib());
      std::fflush(stdout);
    };
    const Border border = a->border == 26 ? Border::TwentySix : Border::Six;
    ViewResult r;
    r.criterion = Criterion::parse(view->criterion);
    r.rays = parse_ray_options(view->rays);
    r.normal_spec = NormalSpec::parse(view->normals);
    if (r.normal_spec.kind != NormalSpec::Kind::ThurmerWuthrich)
      throw InvalidInput("--normals '" + view->normals +
                         "': vox scale estimates tw / zh normals only (packed occupancy)");

    Stopwatch sw;
    const std::vector<SceneInput> inputs = scale_inputs(a->scene);
    const GridSpec spec =
        fit_grid(bounds(inputs), {.resolution = a->resolution, .max_voxels = std::size_t{1} << 36});
    r.camera = std::make_unique<Camera>(view->camera(spec));
    std::printf("scene %s, grid %dx%dx%d (%zu voxels)\n", a->scene.c_str(), spec.dims[0],
                spec.dims[1], spec.dims[2], spec.size());
    VoxelizeReport report;
    const PackedScene packed = voxelize_scene_packed(
        inputs, spec, {.components = parse_components(a->components)}, &report);
    std::size_t box_bytes = 0;
    for (const auto& o : packed.objects) box_bytes += o.bits.words().size() * 8;
    stage("voxelize", sw);

    sw = Stopwatch();
    const LabelGrid2 labels = classify_packed(packed, border);
    stage("classify", sw);

    sw = Stopwatch();
    r.points = surface_points(packed, labels);
    stage("points", sw);

    sw = Stopwatch();
    r.normals = estimate_normals_packed(packed, r.points, r.normal_spec);
    r.normal_seconds = sw.seconds();
    stage("normals", sw);

    sw = Stopwatch();
    VisibilityOptions opt;
    opt.criterion = r.criterion;
    opt.rays = r.rays;
    r.visibility = compute_visibility(labels, r.points, r.normals, *r.camera, opt);
    r.visibility_seconds = sw.seconds();
    stage("visibility", sw);

    std::printf("%-12s %8.3f s   peak RSS %8.1f MiB\n", "total", total.seconds(), peak_rss_mib());
    std::printf("%s", report.summary().c_str());
    const double mib = 1024.0 * 1024.0;
    std::printf(
        "memory: object bit boxes %.1f MiB, labels %.1f MiB (2 bits/voxel), %zu surface points "
        "%.1f MiB (coords+ids 14 B, normal 24 B, result %zu B per point)\n",
        box_bytes / mib, labels.words().size() * 8 / mib, r.points.size(),
        r.points.size() * (14.0 + 24.0 + sizeof(PointVisibility)) / mib, sizeof(PointVisibility));
    print_view_summary(r);
    if (!a->output.empty()) {
      PointsPly d;
      d.spec = spec;
      d.points = std::move(r.points);
      d.normals = std::move(r.normals);
      d.visibility = std::move(r.visibility);
      d.comments = {{"scene", a->scene},
                    {"camera", r.camera->option_syntax()},
                    {"criterion", r.criterion.name()},
                    {"rays", to_string(r.rays)},
                    {"normals", r.normal_spec.name()},
                    {"border", std::to_string(a->border)}};
      write_points_ply(a->output, d, !a->ascii);
      std::printf("wrote %s\n", a->output.c_str());
    }
    return 0;
  };
}

}  // namespace vox::cli
