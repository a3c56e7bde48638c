// SPDX-License-Identifier: GPL-3.0-or-later
#include "vox/visibility/visibility.hpp"

#include "visibility/detail.hpp"
#include "vox/core/progress.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <charconv>
#include <cmath>
#include <sstream>

namespace vox {

std::string Criterion::name() const {
  switch (kind) {
    case Kind::Strict:
      return "strict";
    case Kind::Tangent:
      return "tangent";
    case Kind::HalfSpace:
      return "halfspace";
    case Kind::Skip:
      return "skip:" + std::to_string(skip);
  }
  return "?";
}

Criterion Criterion::parse(const std::string& text) {
  if (text == "strict") return {Kind::Strict, 0};
  if (text == "tangent") return {Kind::Tangent, 0};
  if (text == "halfspace") return {Kind::HalfSpace, 0};
  if (text.rfind("skip:", 0) == 0) {
    int k = -1;
    const char* b = text.data() + 5;
    const char* e = text.data() + text.size();
    auto [ptr, ec] = std::from_chars(b, e, k);
    if (ec == std::errc() && ptr == e && k >= 0) return {Kind::Skip, k};
    throw InvalidInput("criterion '" + text + "': skip:K needs an integer K >= 0");
  }
  throw InvalidInput("unknown criterion '" + text +
                     "' (expected strict, tangent, halfspace or skip:K)");
}

const char* to_string(PointState s) {
  switch (s) {
    case PointState::BackFacing:
      return "back_facing";
    case PointState::OccludedInside:
      return "occluded_inside";
    case PointState::OccludedSurface:
      return "occluded_surface";
    case PointState::Visible:
      return "visible";
  }
  return "?";
}

VisibilityIndex::VisibilityIndex(const ClassifiedScene& scene, const SurfacePoints& points,
                                 bool mixed_rays) {
  linear.resize(points.size());
  for (std::size_t n = 0; n < points.size(); ++n) {
    linear[n] = scene.spec().linear(points.points[n]);
    if (n > 0 && linear[n] <= linear[n - 1])
      throw InvalidInput("visibility: surface points must be in increasing linear order");
  }
  if (mixed_rays) {
    Grid3<std::uint8_t> occupancy(scene.spec(), 0);
    const auto& ids = scene.scene.ids.data();
    for (std::size_t v = 0; v < ids.size(); ++v) occupancy[v] = ids[v] != 0;
    near26 = dilate26(occupancy);
  }
}

PointVisibility point_visibility(const ClassifiedScene& scene, std::size_t n,
                                 const SurfacePoints& points, const std::vector<Vec3>& normals,
                                 const VisibilityIndex& index, const Camera& camera,
                                 const VisibilityOptions& options) {
  const GridSpec& spec = scene.spec();
  const Coord p = points.points[n];
  const Vec3& np = normals[n];
  const Vec3 r = camera.to_viewer(spec.world(p));  // r̃_p, world == index direction
  PointVisibility out;
  if (!(np.dot(r) > 0.0)) return out;  // back facing (cos δ ≤ 0), also for a NaN normal

  const RayTarget target = camera.is_perspective()
                               ? RayTarget::toward_point(spec.index(camera.centre()))
                               : RayTarget::along(r);
  const Criterion& crit = options.criterion;
  const double eps2 = options.parallel_eps * options.parallel_eps;
  RayOptions rays = options.rays;
  const bool mixed = rays.model == RayModel::Mixed;
  if (mixed && index.near26.size() != spec.size())
    throw InvalidInput("visibility: mixed rays need a VisibilityIndex built with mixed_rays");
  rays.near_is_dilated = true;
  DiscreteRay ray(p, target, spec.dims, rays, mixed ? &index.near26 : nullptr);
  Coord q;
  std::int32_t steps = 0;
  while (ray.next(q)) {
    ++steps;
    if (crit.kind == Criterion::Kind::Skip && steps <= crit.skip) continue;
    const Label label = scene.labels.at(q);
    if (label == Label::Empty) continue;
    if (label == Label::Inside) {
      out.state = PointState::OccludedInside;
      out.blocker = q;
      out.steps = steps;
      return out;
    }
    bool occludes = true;
    switch (crit.kind) {
      case Criterion::Kind::Strict:
      case Criterion::Kind::Skip:
        occludes = true;
        break;
      case Criterion::Kind::Tangent:
        occludes = false;
        break;
      case Criterion::Kind::HalfSpace: {
        const std::int32_t m = index.find(spec.linear(q));
        VOX_ASSERT(m >= 0);
        occludes = detail::halfspace_occludes(normals[static_cast<std::size_t>(m)], r, q, p, eps2);
        break;
      }
    }
    if (occludes) {
      out.state = PointState::OccludedSurface;
      out.blocker = q;
      out.steps = steps;
      return out;
    }
  }
  out.state = PointState::Visible;
  out.steps = steps;
  return out;
}

std::vector<PointVisibility> detail::reference_visibility(const ClassifiedScene& scene,
                                                          const SurfacePoints& points,
                                                          const std::vector<Vec3>& normals,
                                                          const Camera& camera,
                                                          const VisibilityOptions& options) {
  detail::check_inputs(points, normals, options);
  detail::check_camera(scene, camera);
  const VisibilityIndex index(scene, points, options.rays.model == RayModel::Mixed);
  std::vector<PointVisibility> out(points.size());
  ProgressScope progress("visibility", points.size());
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, points.size(), 256), [&](const auto& r) {
    for (std::size_t n = r.begin(); n != r.end(); ++n)
      out[n] = point_visibility(scene, n, points, normals, index, camera, options);
    progress.advance(r.size());
  });
  return out;
}

}  // namespace vox
