// SPDX-License-Identifier: GPL-3.0-or-later
// `vox compare` (metrics of the discrete decision against an exact reference) and
// `vox render` (PNG images in the style of the paper's Fig. 6 and 7).

#include <nlohmann/json.hpp>

#include <cstdio>
#include <memory>
#include <optional>

#include "common.hpp"
#include "visible.hpp"
#include "vox/io/points.hpp"
#include "vox/metrics/metrics.hpp"
#include "vox/render/render.hpp"
#include "vox/scene/reference.hpp"

namespace vox::cli {

namespace {

struct ReferenceArgs {
  std::string reference = "mesh";
  double pixels_per_voxel = 1.0;
  MetricsOptions metrics;
  void add_to(CLI::App& app) {
    app.add_option("--reference", reference,
                   "Exact reference: mesh (the source meshes / primitives) or cubes (union of "
                   "the closed voxel cubes; works for volume files)")
        ->check(CLI::IsMember({"mesh", "cubes"}))
        ->capture_default_str();
    app.add_option("--pixels-per-voxel", pixels_per_voxel,
                   "Image resolution of the exact depth image")
        ->check(CLI::Range(0.05, 16.0))
        ->capture_default_str();
    app.add_option("--tau-image", metrics.tau_image_px, "τ for uncovered_fn, in pixels")
        ->check(CLI::NonNegativeNumber)
        ->capture_default_str();
    app.add_option("--tau-depth", metrics.tau_depth_voxels,
                   "τ_depth for gaps and depth_band_exceedances, in voxels")
        ->check(CLI::NonNegativeNumber)
        ->capture_default_str();
    app.add_option("--tau-cross", metrics.tau_cross_voxels,
                   "τ_x: a cross-object intrusion's first exact hit is nearer than p by more, "
                   "in voxels")
        ->check(CLI::NonNegativeNumber)
        ->capture_default_str();
    app.add_option("--min-inside", metrics.min_inside_voxels,
                   "Least length of a cross-object intrusion's ray inside the other solid, in "
                   "voxels")
        ->check(CLI::NonNegativeNumber)
        ->capture_default_str();
    app.add_option("--sheet-band", metrics.sheet_band_voxels,
                   "Dilation radius of the own solid a hidden-sheet intrusion leaves, in voxels")
        ->check(CLI::NonNegativeNumber)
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

Reference compute_reference(const LoadedScene& ls, const ViewResult& r, const ReferenceArgs& a) {
  Reference out;
  const ImageFrame frame = default_frame(ls.spec(), *r.camera, a.pixels_per_voxel);
  out.ref = std::make_unique<ExactReference>(ls, parse_reference(a.reference));
  out.exact = out.ref->visible(*r.camera);
  out.image = out.ref->depth(*r.camera, frame);
  out.fine = out.ref->depth(*r.camera, frame.refined(2));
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
  ref->add_to(*sub);
  sub->add_option("--json", *json, "Also write the metrics as JSON to this file");
  return [=]() {
    LoadedScene ls = load_scene(*args);
    const ViewResult r = compute_view(ls, *view);
    print_view_summary(r);
    Stopwatch sw;
    const Reference e = compute_reference(ls, r, *ref);
    const Metrics m =
        compute_metrics(ls.spec(), *r.points, r.visibility, e.exact, e.image, e.solids(), *r.camera,
                        ref->metrics, e.fine ? &*e.fine : nullptr);
    std::printf("reference %s (%.3f s)\n%s", ref->reference.c_str(), sw.seconds(),
                m.to_lines().c_str());
    if (!json->empty()) {
      nlohmann::ordered_json js;
      js["scene"] = ls.description();
      js["camera"] = camera_option(*r.camera);
      js["criterion"] = r.criterion.name();
      js["rays"] = to_string(r.rays);
      js["normals"] = r.normal_spec.name();
      js["reference"] = ref->reference;
      js["metrics"] = nlohmann::ordered_json::parse(m.to_json());
      write_file_atomic(*json,
                        js.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n");
      std::printf("wrote %s\n", json->c_str());
    }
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
  auto splat = std::make_shared<double>(1.0);
  auto crop = std::make_shared<std::vector<int>>();
  args->add_to(*sub, false);
  view->add_to(*sub);
  ref->add_to(*sub);
  sub->add_option("-o,--output", *out, "Output PNG")->required();
  sub->add_option("--image", *mode,
                  "points (visible points), exact (reference image), panel (both side by side), "
                  "overlay (errors: FP red, FN blue, intrusions magenta)")
      ->check(CLI::IsMember({"points", "exact", "panel", "overlay"}))
      ->capture_default_str();
  sub->add_option("--splat", *splat, "Splat size in pixels")->check(CLI::Range(0.1, 16.0));
  sub->add_option("--crop", *crop, "Also show a magnified crop X,Y,W,H,FACTOR (pixels)")
      ->delimiter(',')
      ->expected(5);
  return [=]() {
    LoadedScene ls = load_scene(*args);
    const ViewResult r = compute_view(ls, *view);
    print_view_summary(r);
    const ImageFrame frame = default_frame(ls.spec(), *r.camera, ref->pixels_per_voxel);
    SplatOptions so;
    so.splat_px = *splat;
    const RgbImage points =
        render_visible_points(ls.spec(), *r.points, r.normals, r.visibility, *r.camera, frame, so);
    RgbImage img = points;
    std::vector<RgbImage> panels;
    std::vector<std::string> captions;
    if (*mode != "points") {
      const Reference e = compute_reference(ls, r, *ref);
      const RgbImage exact = render_depth_image(e.image, *r.camera);
      if (*mode == "exact") img = exact;
      if (*mode == "overlay")
        img = render_error_overlay(e.image, *r.camera, ls.spec(), *r.points, r.visibility, e.exact,
                                   intrusion_flags(ls, r, e, ref->metrics));
      if (*mode == "panel") {
        panels = {points, exact};
        captions = {r.criterion.name() + ", " + to_string(r.rays) + "-rays",
                    "exact (" + ref->reference + ")"};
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
    write_png(*out, img);
    std::printf("wrote %s (%d x %d)\n", out->c_str(), img.width, img.height);
    return 0;
  };
}

}  // namespace vox::cli
