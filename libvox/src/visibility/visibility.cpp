// SPDX-License-Identifier: GPL-3.0-or-later
#include "vox/visibility/visibility.hpp"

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

namespace {

/// Perspective centre in index space, after checking that it is usable.
void check_camera(const ClassifiedScene& scene, const Camera& camera) {
  if (!camera.is_perspective()) return;
  const Vec3 c_is = scene.spec().index(camera.centre());
  if (!c_is.allFinite()) throw InvalidInput("camera centre is not finite");
  // The centre lies in the closed cube of voxel round(c_is); it must not be an object voxel
  // (nor on the boundary of one: check every voxel whose closed cube contains c).
  for (int a = 0; a < 3; ++a)
    if (c_is[a] < -1.0 || c_is[a] > scene.spec().dims[a]) return;  // outside the grid
  Coord lo{}, hi{};
  for (int a = 0; a < 3; ++a) {
    lo[a] = static_cast<int>(std::ceil(c_is[a] - 0.5));
    hi[a] = static_cast<int>(std::floor(c_is[a] + 0.5));
  }
  for (int k = lo.k; k <= hi.k; ++k)
    for (int j = lo.j; j <= hi.j; ++j)
      for (int i = lo.i; i <= hi.i; ++i) {
        const Coord q{i, j, k};
        if (const ObjectId id = scene.scene.ids.get(q); id != 0) {
          std::ostringstream msg;
          msg << "camera centre (" << camera.centre().x() << "," << camera.centre().y() << ","
              << camera.centre().z() << ") lies inside object " << id << " (voxel " << i << "," << j
              << "," << k << ")";
          throw InvalidInput(msg.str());
        }
      }
}

}  // namespace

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
        // Sect. 3.3-3.4: plane T contains the projection ray r̃_p and is orthogonal to the
        // plane spanned by r̃_p and N_q; its normal in that plane is N⊥. q occludes p unless p's
        // projection ray passes strictly on the outer side of q's local surface, i.e. unless
        // q − p lies strictly on the side opposite to N⊥.
        const std::int32_t m = index.find(spec.linear(q));
        VOX_ASSERT(m >= 0);
        const Vec3& nq = normals[static_cast<std::size_t>(m)];
        const Vec3 nperp = nq - nq.dot(r) * r;
        occludes = nperp.squaredNorm() <= eps2 || nperp.dot((q - p).vec()) >= 0.0;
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

std::vector<PointVisibility> compute_visibility(const ClassifiedScene& scene,
                                                const SurfacePoints& points,
                                                const std::vector<Vec3>& normals,
                                                const Camera& camera,
                                                const VisibilityOptions& options) {
  if (normals.size() != points.size())
    throw InvalidInput("visibility: " + std::to_string(normals.size()) + " normals for " +
                       std::to_string(points.size()) + " surface points");
  if (!(options.parallel_eps >= 0.0)) throw InvalidInput("visibility: parallel_eps must be >= 0");
  check_camera(scene, camera);
  const VisibilityIndex index(scene, points, options.rays.model == RayModel::Mixed);
  std::vector<PointVisibility> out(points.size());
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, points.size(), 256), [&](const auto& r) {
    for (std::size_t n = r.begin(); n != r.end(); ++n)
      out[n] = point_visibility(scene, n, points, normals, index, camera, options);
  });
  return out;
}

}  // namespace vox
