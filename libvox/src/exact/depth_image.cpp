// SPDX-License-Identifier: GPL-3.0-or-later
// Exact depth images: pixel windows of the camera's (u, v) plane and closest-hit rendering of
// the mesh reference or of the closed voxel cubes.
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "vox/core/error.hpp"
#include "vox/core/progress.hpp"
#include "vox/exact/exact.hpp"

namespace vox {

namespace {

constexpr int kMaxSide = 16384;

Eigen::AlignedBox3d grid_box_ws(const GridSpec& spec) {
  Eigen::AlignedBox3d box;
  box.extend(spec.world(Vec3(-0.5, -0.5, -0.5)));
  box.extend(spec.world(Vec3(spec.dims[0] - 0.5, spec.dims[1] - 0.5, spec.dims[2] - 0.5)));
  return box;
}

/// Pixel rays of one camera and frame. Camera::project is used as a black box: orthographic
/// (u, v) is affine in the point, perspective (u, v) at unit depth is affine in the offset
/// along right / up, so a few probe projections recover the inverse map.
class RayMaker {
 public:
  RayMaker(const Camera& camera, const Eigen::AlignedBox3d& front_box) : m_cam(camera) {
    const Vec3 base =
        camera.is_perspective() ? Vec3(camera.centre() + camera.forward()) : Vec3::Zero();
    const Vec3 p0 = camera.project(base);
    const Vec3 pr = camera.project(base + camera.right());
    const Vec3 pu = camera.project(base + camera.up());
    m_base = base;
    m_u0 = p0.x();
    m_v0 = p0.y();
    m_ku = pr.x() - p0.x();
    m_kv = pu.y() - p0.y();
    if (!(std::abs(m_ku) > 0) || !(std::abs(m_kv) > 0) || !std::isfinite(m_ku) ||
        !std::isfinite(m_kv))
      throw InvalidInput("depth image: the camera's projection is degenerate");
    // Orthographic rays start in front of the whole box, with a margin.
    m_front = kInfinity();
    for (int c = 0; c < 8; ++c)
      m_front = std::min(
          m_front,
          camera.forward().dot(front_box.corner(static_cast<Eigen::AlignedBox3d::CornerType>(c))));
    m_front -= 1e-3 * front_box.diagonal().norm() + 1e-9;
  }
  static double kInfinity() { return std::numeric_limits<double>::infinity(); }

  std::pair<Vec3, Vec3> ray(double u, double v) const {
    const Vec3 off = ((u - m_u0) / m_ku) * m_cam.right() + ((v - m_v0) / m_kv) * m_cam.up();
    if (m_cam.is_perspective())
      return {m_cam.centre(), (m_base + off - m_cam.centre()).normalized()};
    Vec3 x = m_base + off;
    x += (m_front - m_cam.forward().dot(x)) * m_cam.forward();
    return {x, m_cam.forward()};
  }

 private:
  const Camera& m_cam;
  Vec3 m_base;
  double m_u0 = 0, m_v0 = 0, m_ku = 1, m_kv = 1, m_front = 0;
};

void require_frame(const ImageFrame& frame) {
  if (frame.width <= 0 || frame.height <= 0 || frame.width > kMaxSide || frame.height > kMaxSide ||
      !(frame.pixel > 0) || !std::isfinite(frame.pixel) || !std::isfinite(frame.u_min) ||
      !std::isfinite(frame.v_max))
    throw InvalidInput("depth image: bad frame " + std::to_string(frame.width) + "x" +
                       std::to_string(frame.height) + ", pixel " + std::to_string(frame.pixel));
}

template <class Trace>
DepthImage render(const ImageFrame& frame, const RayMaker& rays, Trace&& trace) {
  require_frame(frame);
  DepthImage img;
  img.frame = frame;
  img.depth.assign(frame.size(), std::numeric_limits<float>::infinity());
  img.object.assign(frame.size(), 0);
  ProgressScope progress("depth image", static_cast<std::uint64_t>(frame.height));
  tbb::parallel_for(tbb::blocked_range<int>(0, frame.height),
                    [&](const tbb::blocked_range<int>& r) {
                      for (int y = r.begin(); y != r.end(); ++y)
                        for (int x = 0; x < frame.width; ++x) {
                          const auto [u, v] = frame.centre(x, y);
                          const auto [o, d] = rays.ray(u, v);
                          trace(o, d, img.depth[frame.index(x, y)], img.object[frame.index(x, y)]);
                        }
                      progress.advance(r.size());
                    });
  return img;
}

}  // namespace

std::optional<std::pair<int, int>> ImageFrame::pixel_of(double u, double v) const {
  const auto [px, py] = to_pixel(u, v);
  if (!(px >= 0 && py >= 0 && px < width && py < height)) return std::nullopt;
  return std::pair<int, int>{static_cast<int>(px), static_cast<int>(py)};
}

ImageFrame ImageFrame::refined(int k) const {
  if (k < 1) throw InvalidInput("image frame: refinement must be >= 1, got " + std::to_string(k));
  return {width * k, height * k, u_min, v_max, pixel / k};
}

ImageFrame default_frame(const GridSpec& spec, const Camera& camera, double pixels_per_voxel) {
  if (!(pixels_per_voxel > 0) || !std::isfinite(pixels_per_voxel))
    throw InvalidInput("default frame: pixels_per_voxel must be > 0, got " +
                       std::to_string(pixels_per_voxel));
  const Eigen::AlignedBox3d box = grid_box_ws(spec);
  double s = spec.h / pixels_per_voxel;
  if (camera.is_perspective()) {
    const Vec3 L = camera.look_at();
    s = std::abs(camera.project(L + spec.h * camera.right()).x() - camera.project(L).x()) /
        pixels_per_voxel;
  }
  if (!(s > 0) || !std::isfinite(s)) throw InvalidInput("default frame: degenerate pixel size");
  double u_lo = std::numeric_limits<double>::infinity(), v_lo = u_lo, u_hi = -u_lo, v_hi = -u_lo;
  bool behind = false;
  for (int c = 0; c < 8; ++c) {
    const Vec3 p = camera.project(box.corner(static_cast<Eigen::AlignedBox3d::CornerType>(c)));
    if (camera.is_perspective() && !(p.z() > 1e-9 * box.diagonal().norm())) behind = true;
    u_lo = std::min(u_lo, p.x());
    u_hi = std::max(u_hi, p.x());
    v_lo = std::min(v_lo, p.y());
    v_hi = std::max(v_hi, p.y());
  }
  if (behind) u_lo = v_lo = -1, u_hi = v_hi = 1;
  // Snap pixel edges to the projected voxel edges (centre ± half a voxel) of voxel (0,0,0): in an
  // axis-aligned orthographic view each voxel then covers exactly k×k pixels (k pixels per
  // voxel), and with k = 1 pixel centres are the projections of voxel centres.
  const Vec3 ref = camera.project(spec.world(Coord{0, 0, 0}));
  const double half = s * pixels_per_voxel / 2;
  constexpr double tol = 1e-9;
  ImageFrame f;
  f.pixel = s;
  f.u_min = ref.x() - half + std::floor((u_lo - ref.x() + half) / s + tol) * s;
  f.v_max = ref.y() + half + std::ceil((v_hi - ref.y() - half) / s - tol) * s;
  const double w = std::ceil((u_hi - f.u_min) / s - tol), h = std::ceil((f.v_max - v_lo) / s - tol);
  if (!(w <= kMaxSide && h <= kMaxSide))
    throw InvalidInput("default frame: the image would be " + std::to_string(w) + "x" +
                       std::to_string(h) + " pixels (limit " + std::to_string(kMaxSide) + ")");
  f.width = std::max(1, static_cast<int>(w));
  f.height = std::max(1, static_cast<int>(h));
  return f;
}

std::pair<Vec3, Vec3> pixel_ray(const Camera& camera, const ImageFrame& frame, int x, int y,
                                const Eigen::AlignedBox3d& front_box) {
  const auto [u, v] = frame.centre(x, y);
  return RayMaker(camera, front_box).ray(u, v);
}

DepthImage render_depth_mesh(const MeshReference& reference, const Camera& camera,
                             const ImageFrame& frame) {
  const RayMaker rays(camera, reference.bounds());
  return render(frame, rays, [&](const Vec3& o, const Vec3& d, float& depth, ObjectId& object) {
    if (const auto hit = reference.closest_hit(o, d)) {
      depth = static_cast<float>(camera.project(hit->point).z());
      object = hit->object;
    }
  });
}

DepthImage render_depth_cubes(const Scene& scene, const Camera& camera, const ImageFrame& frame) {
  const GridSpec& spec = scene.spec();
  const RayMaker rays(camera, grid_box_ws(spec));
  return render(frame, rays, [&](const Vec3& o, const Vec3& d, float& depth, ObjectId& object) {
    const Vec3 o_is = spec.index(o);
    if (const auto hit = cube_closest_hit(scene, o_is, d)) {
      depth = static_cast<float>(camera.project(spec.world(Vec3(o_is + hit->t * d))).z());
      object = hit->object;
    }
  });
}

}  // namespace vox
