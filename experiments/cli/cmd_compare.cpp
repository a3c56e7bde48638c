// SPDX-License-Identifier: GPL-3.0-or-later
// `vox compare` (metrics of the discrete decision against an exact reference) and
// `vox render` (PNG images in the style of the paper's Fig. 6 and 7).

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdio>
#include <memory>
#include <optional>

#include "common.hpp"
#include "outputs.hpp"
#include "visible.hpp"
#include "vox/io/points.hpp"
#include "vox/metrics/metrics.hpp"
#include "vox/render/render.hpp"
#include "vox/scene/reference.hpp"

namespace vox::cli {

namespace {

struct ReferenceArgs {
  std::string reference;  ///< empty: mesh, cubes for a volume (resolve_reference)
  double pixels_per_voxel = 1.0;
  CLI::Option* pixels_option = nullptr;
  MetricsOptions metrics;
  void add_to(CLI::App& app, const char* pixels_help) {
    app.add_option("--reference", reference,
                   "Exact reference: mesh (the source meshes / primitives; the default) or cubes "
                   "(union of the closed voxel cubes; the default, and the only one, for volume "
                   "files)")
        ->check(CLI::IsMember({"mesh", "cubes"}));
    pixels_option = app.add_option("--pixels-per-voxel", pixels_per_voxel, pixels_help)
                        ->check(number_range(0.05, 16.0))
                        ->capture_default_str();
    app.add_option("--tau-image", metrics.tau_image_px, "τ for uncovered_fn, in pixels")
        ->check(nonnegative_number())
        ->capture_default_str();
    app.add_option("--tau-depth", metrics.tau_depth_voxels,
                   "τ_depth for gaps and depth_band_exceedances, in voxels")
        ->check(nonnegative_number())
        ->capture_default_str();
    app.add_option("--tau-cross", metrics.tau_cross_voxels,
                   "τ_x: a cross-object intrusion's first exact hit is nearer than p by more, "
                   "in voxels")
        ->check(nonnegative_number())
        ->capture_default_str();
    app.add_option("--min-inside", metrics.min_inside_voxels,
                   "Least length of a cross-object intrusion's ray inside the other solid, in "
                   "voxels")
        ->check(nonnegative_number())
        ->capture_default_str();
    app.add_option("--sheet-band", metrics.sheet_band_voxels,
                   "Dilation radius of the own solid a hidden-sheet intrusion leaves, in voxels")
        ->check(nonnegative_number())
        ->capture_default_str();
  }
};

struct Reference {
  std::unique_ptr<ExactReference> ref;  // its solids serve the intrusion test
  std::vector<std::uint8_t> exact;
  DepthImage image;
  std::optional<DepthImage> fine;  // coverage sampling image (2×2 per pixel)
  const ExactSolids& solids() const { return ref->solids(); }
};

/// The exact reference `kind` ("mesh" or "cubes") of the view: per-point visibility, the depth
/// image on `frame` and, with `fine`, the 2×2-refined image compare's coverage samples.
Reference compute_reference(const LoadedScene& ls, const ViewResult& r, const std::string& kind,
                            const ImageFrame& frame, bool fine) {
  Reference out;
  out.ref = std::make_unique<ExactReference>(ls, parse_reference(kind));
  out.exact = out.ref->visible(*r.camera);
  out.image = out.ref->depth(*r.camera, frame);
  if (fine) out.fine = out.ref->depth(*r.camera, frame.refined(2));
  return out;
}

/// Intrusion flag per point: cross-object or hidden-sheet (Metrics::intrusions).
std::vector<std::uint8_t> intrusion_flags(const LoadedScene& ls, const ViewResult& r,
                                          const Reference& e, const MetricsOptions& mo) {
  const auto kinds =
      classify_intrusions(ls.spec(), *r.points, r.visibility, e.solids(), *r.camera, mo);
  std::vector<std::uint8_t> f(kinds.size(), 0);
  for (std::size_t n = 0; n < kinds.size(); ++n)
    f[n] = kinds[n] == IntrusionKind::CrossObject || kinds[n] == IntrusionKind::HiddenSheet;
  return f;
}

}  // namespace

Runner add_compare(CLI::App& app) {
  auto* sub = app.add_subcommand("compare",
                                 "Metrics of the discrete visible set against an exact reference");
  auto args = std::make_shared<SceneArgs>();
  auto view = std::make_shared<ViewArgs>();
  auto ref = std::make_shared<ReferenceArgs>();
  auto json = std::make_shared<std::string>();
  args->add_to(*sub, false);
  view->add_to(*sub);
  ref->add_to(*sub, "Image resolution of the exact depth image (pixels per voxel)");
  sub->add_option("--json", *json,
                  "Also write the metrics as JSON to FILE (.json); '-': the JSON alone on stdout")
      ->type_name("FILE|-");
  return [=]() {
    check_json_output("--json", *json);
    const std::string reference = resolve_reference("--reference", ref->reference, args->sources);
    view->validate();
    const bool text = *json != "-";                 // with --json -, stdout holds the JSON alone
    if (!text) args->notes = view->notes = stderr;  // and the notes go to stderr
    LoadedScene ls = load_scene(*args);
    const ViewResult r = compute_view(ls, *view);
    if (text) print_view_summary(r);
    Stopwatch sw;
    const ImageFrame frame = default_frame(ls.spec(), *r.camera, ref->pixels_per_voxel);
    const Reference e = compute_reference(ls, r, reference, frame, true);
    const Metrics m =
        compute_metrics(ls.spec(), *r.points, r.visibility, e.exact, e.image, e.solids(), *r.camera,
                        ref->metrics, e.fine ? &*e.fine : nullptr);
    if (text)
      std::printf("reference %s (%.3f s)\n%s", reference.c_str(), sw.seconds(),
                  m.to_lines().c_str());
    if (!json->empty()) {
      nlohmann::ordered_json js;
      js["scene"] = ls.description();
      js["camera"] = camera_option(*r.camera);
      js["criterion"] = r.criterion.name();
      js["rays"] = to_string(r.rays);
      js["normals"] = r.normal_spec.name();
      js["reference"] = reference;
      js["metrics"] = nlohmann::ordered_json::parse(m.to_json());
      write_json_output(*json,
                        js.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n");
      if (text) std::printf("wrote %s\n", json->c_str());
    }
    print_stats(*args, ls);  // on stderr under --json -
    return 0;
  };
}

Runner add_render(CLI::App& app) {
  auto* sub =
      app.add_subcommand("render", "PNG image of the visible points (and the exact reference)");
  auto args = std::make_shared<SceneArgs>();
  auto view = std::make_shared<ViewArgs>();
  auto ref = std::make_shared<ReferenceArgs>();
  auto out = std::make_shared<std::string>();
  auto mode = std::make_shared<std::string>("points");
  auto splat = std::make_shared<double>(0.0);
  auto size = std::make_shared<int>(512);
  auto crop = std::make_shared<std::vector<int>>();
  args->add_to(*sub, false);
  view->add_to(*sub);
  ref->add_to(*sub,
              "Exact pixels per voxel instead of --size (1: one pixel per voxel, the depth "
              "image of compare)");
  auto* size_opt =
      sub->add_option("--size", *size,
                      "Pixels on the long side of each image, within a few (the grid's "
                      "projection, its edges snapped to voxel edges; default 512)")
          ->check(int_range(16, 8192))
          ->capture_default_str();
  size_opt->excludes(ref->pixels_option);
  sub->add_option("-o,--output", *out, "Output image (.png)")->required();
  sub->add_option("--image", *mode,
                  "points (visible points), exact (reference image), panel (both side by side, "
                  "with an object legend), overlay (errors: FP red, FN blue, intrusions "
                  "magenta, with a legend)")
      ->check(CLI::IsMember({"points", "exact", "panel", "overlay"}))
      ->capture_default_str();
  sub->add_option("--splat", *splat,
                  "Splat (and overlay mark) size in pixels (default: one voxel, the pixels per "
                  "voxel, at least 1)")
      ->check(number_range(0.1, 64.0));
  sub->add_option("--crop", *crop,
                  "Also show a magnified crop X,Y,W,H,FACTOR (pixels of the image, which must "
                  "hold the rectangle)")
      ->delimiter(',')
      ->expected(5);
  return [=]() {
    check_output_path("-o", *out, {".png"});
    const std::string reference = resolve_reference("--reference", ref->reference, args->sources);
    view->validate();
    auto crop_text = [&] {
      std::string t;
      for (int v : *crop) {
        if (!t.empty()) t += ',';
        t += std::to_string(v);
      }
      return t;
    };
    if (!crop->empty()) {
      const auto& c = *crop;
      if (c[0] < 0 || c[1] < 0 || c[2] < 1 || c[3] < 1 || c[4] < 1 || c[4] > 64)
        throw UsageError("--crop " + crop_text() +
                         ": X,Y >= 0, W,H >= 1 and FACTOR in 1..64 expected");
    }
    LoadedScene ls = load_scene(*args);
    // The frame before any view work: --pixels-per-voxel as given, or the scale that makes the
    // long side --size pixels (the frame grows linearly with it).
    ImageFrame frame;
    double ppv = ref->pixels_per_voxel;  // = one voxel's footprint in pixels (default_frame)
    {
      const Camera camera = view->camera(ls.spec());
      if (ref->pixels_option->count() == 0) {
        const ImageFrame unit = default_frame(ls.spec(), camera, 1.0);
        ppv = static_cast<double>(*size) / std::max(unit.width, unit.height);
      }
      frame = default_frame(ls.spec(), camera, ppv);
      if (!crop->empty()) {
        const auto& c = *crop;
        if (c[0] + c[2] > frame.width || c[1] + c[3] > frame.height)
          throw UsageError("--crop " + crop_text() + ": outside the " +
                           std::to_string(frame.width) + " x " + std::to_string(frame.height) +
                           " pixel image (X+W <= " + std::to_string(frame.width) +
                           ", Y+H <= " + std::to_string(frame.height) + ")");
      }
    }
    // Splats and marks cover one voxel's footprint (perspective: at the look-at point).
    const double mark = *splat > 0 ? *splat : std::max(1.0, std::min(ppv, 64.0));
    const ViewResult r = compute_view(ls, *view);
    print_view_summary(r);
    SplatOptions so;
    so.splat_px = mark;
    const RgbImage points =
        render_visible_points(ls.spec(), *r.points, r.normals, r.visibility, *r.camera, frame, so);
    RgbImage img = points;
    std::vector<RgbImage> panels;
    std::vector<std::string> captions;
    std::vector<LegendEntry> legend;
    if (*mode != "points") {
      const Reference e = compute_reference(ls, r, reference, frame, false);
      const RgbImage exact = render_depth_image(e.image, *r.camera);
      if (*mode == "exact") img = exact;
      if (*mode == "overlay") {
        img = render_error_overlay(e.image, *r.camera, ls.spec(), *r.points, r.visibility, e.exact,
                                   intrusion_flags(ls, r, e, ref->metrics), mark);
        legend = error_overlay_legend();
      }
      if (*mode == "panel") {
        panels = {points, exact};
        captions = {r.criterion.name() + ", " + to_string(r.rays) + "-rays",
                    "exact (" + reference + ")"};
        for (const auto& o : ls.objects()) {
          std::string label = std::to_string(o.id);
          label += ' ';
          label += o.name;
          legend.push_back({object_colour(o.id), label});
        }
      }
    }
    if (!crop->empty()) {
      const auto& c = *crop;
      if (panels.empty()) {
        panels = {img};
        captions = {""};
      }
      const std::size_t base = panels.size();
      for (std::size_t n = 0; n < base; ++n) {
        panels.push_back(crop_magnify(panels[n], c[0], c[1], c[2], c[3], c[4]));
        captions.push_back(captions[n] + " (x" + std::to_string(c[4]) + ")");
      }
      img = compose_panels(panels, captions, static_cast<int>(base));
    } else if (!panels.empty()) {
      img = compose_panels(panels, captions, static_cast<int>(panels.size()));
    }
    img = add_legend(img, legend);
    write_png(*out, img);
    std::printf("wrote %s (%d x %d)\n", out->c_str(), img.width, img.height);
    print_stats(*args, ls);
    return 0;
  };
}

}  // namespace vox::cli
