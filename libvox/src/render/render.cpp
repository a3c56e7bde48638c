// SPDX-License-Identifier: GPL-3.0-or-later
#include "vox/render/render.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace vox {

Rgb object_colour(ObjectId id) {
  static constexpr Rgb kPalette[] = {{214, 96, 77},  {67, 147, 195},  {90, 174, 97},
                                     {253, 174, 97}, {153, 112, 171}, {191, 129, 45},
                                     {53, 151, 143}, {222, 119, 174}};
  if (id == 0) return {255, 255, 255};
  return kPalette[(id - 1) % std::size(kPalette)];
}

namespace {

Rgb shade(Rgb c, double lambert) {
  const double f = 0.3 + 0.7 * std::clamp(lambert, 0.0, 1.0);
  return {static_cast<std::uint8_t>(std::lround(c[0] * f)),
          static_cast<std::uint8_t>(std::lround(c[1] * f)),
          static_cast<std::uint8_t>(std::lround(c[2] * f))};
}

}  // namespace

RgbImage render_visible_points(const GridSpec& spec, const SurfacePoints& points,
                               const std::vector<Vec3>& normals,
                               const std::vector<PointVisibility>& visibility, const Camera& camera,
                               const ImageFrame& frame, const SplatOptions& options) {
  if (normals.size() != points.size() || visibility.size() != points.size())
    throw InvalidInput("render: points, normals and visibility differ in length");
  RgbImage img(frame.width, frame.height, options.background);
  std::vector<double> zbuf(frame.size(), std::numeric_limits<double>::infinity());
  const double half = 0.5 * options.splat_px;
  for (std::size_t n = 0; n < points.size(); ++n) {
    if (visibility[n].state != PointState::Visible) continue;
    const Vec3 w = spec.world(points.points[n]);
    const Vec3 uvd = camera.project(w);
    const auto [px, py] = frame.to_pixel(uvd.x(), uvd.y());
    // pixels whose centre (x + ½, y + ½) lies in [px − half, px + half) × [py − half, py + half)
    const int x0 = static_cast<int>(std::ceil(px - half - 0.5));
    const int x1 = static_cast<int>(std::ceil(px + half - 0.5)) - 1;
    const int y0 = static_cast<int>(std::ceil(py - half - 0.5));
    const int y1 = static_cast<int>(std::ceil(py + half - 0.5)) - 1;
    const Rgb c = shade(object_colour(points.objects[n]), normals[n].dot(camera.to_viewer(w)));
    for (int y = std::max(y0, 0); y <= std::min(y1, frame.height - 1); ++y)
      for (int x = std::max(x0, 0); x <= std::min(x1, frame.width - 1); ++x) {
        double& z = zbuf[frame.index(x, y)];
        if (uvd.z() < z) {
          z = uvd.z();
          img.set(x, y, c);
        }
      }
  }
  return img;
}

RgbImage render_depth_image(const DepthImage& image, const Camera& camera) {
  const ImageFrame& f = image.frame;
  RgbImage img(f.width, f.height);
  // Depth-field normal in the camera frame; for perspective the depth differences are
  // compared with the pixel's footprint at that depth (s·depth / focal ≈ s·depth).
  auto depth_at = [&](int x, int y, double fallback) {
    if (x < 0 || y < 0 || x >= f.width || y >= f.height) return fallback;
    const std::size_t i = f.index(x, y);
    return image.is_background(i) ? fallback : static_cast<double>(image.depth[i]);
  };
  for (int y = 0; y < f.height; ++y)
    for (int x = 0; x < f.width; ++x) {
      const std::size_t i = f.index(x, y);
      if (image.is_background(i)) continue;
      const double d = image.depth[i];
      const double footprint = camera.is_perspective() ? f.pixel * std::max(d, 1e-12) : f.pixel;
      const double dx = 0.5 * (depth_at(x + 1, y, d) - depth_at(x - 1, y, d));
      const double dy = 0.5 * (depth_at(x, y + 1, d) - depth_at(x, y - 1, d));
      const Vec3 n = Vec3(-dx / footprint, dy / footprint, -1.0).normalized();
      img.set(x, y, shade(object_colour(image.object[i]), -n.z()));
    }
  return img;
}

RgbImage render_error_overlay(const DepthImage& image, const Camera& camera, const GridSpec& spec,
                              const SurfacePoints& points,
                              const std::vector<PointVisibility>& visibility,
                              const std::vector<std::uint8_t>& exact,
                              const std::vector<std::uint8_t>& intrusion, double mark_px) {
  if (visibility.size() != points.size() || exact.size() != points.size() ||
      (!intrusion.empty() && intrusion.size() != points.size()))
    throw InvalidInput("render_error_overlay: per-point arrays differ in length");
  RgbImage img = render_depth_image(image, camera);
  for (std::size_t o = 0; o < img.pixels.size(); o += 3) {
    const int g = (img.pixels[o] + img.pixels[o + 1] + img.pixels[o + 2]) / 3;
    const auto faded = static_cast<std::uint8_t>(160 + g * 95 / 255);
    img.pixels[o] = img.pixels[o + 1] = img.pixels[o + 2] = faded;
  }
  const ImageFrame& f = image.frame;
  const double half = 0.5 * std::max(mark_px, 0.0);
  auto mark = [&](std::size_t n, Rgb c) {
    const Vec3 uvd = camera.project(spec.world(points.points[n]));
    if (auto px = f.pixel_of(uvd.x(), uvd.y())) img.set(px->first, px->second, c);
    const auto [x, y] = f.to_pixel(uvd.x(), uvd.y());
    const int x0 = static_cast<int>(std::ceil(x - half - 0.5));
    const int x1 = static_cast<int>(std::ceil(x + half - 0.5)) - 1;
    const int y0 = static_cast<int>(std::ceil(y - half - 0.5));
    const int y1 = static_cast<int>(std::ceil(y + half - 0.5)) - 1;
    for (int yy = std::max(y0, 0); yy <= std::min(y1, f.height - 1); ++yy)
      for (int xx = std::max(x0, 0); xx <= std::min(x1, f.width - 1); ++xx) img.set(xx, yy, c);
  };
  for (std::size_t n = 0; n < points.size(); ++n) {
    const bool vis = visibility[n].state == PointState::Visible;
    if (vis && !exact[n]) mark(n, kFalsePositiveColour);
    if (!vis && exact[n]) mark(n, kFalseNegativeColour);
  }
  for (std::size_t n = 0; n < intrusion.size(); ++n)
    if (intrusion[n]) mark(n, kIntrusionColour);
  return img;
}

std::vector<LegendEntry> error_overlay_legend() {
  return {{kFalsePositiveColour, "false positive"},
          {kFalseNegativeColour, "false negative"},
          {kIntrusionColour, "intrusion"},
          {{200, 200, 200}, "exact image (grey)"}};
}

}  // namespace vox
