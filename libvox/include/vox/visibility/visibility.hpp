// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// \file Visibility criteria (DESIGN.md, Visibility criteria; the paper's Sect. 3).

#include <algorithm>
#include <cstdint>
#include <string>
#include <vector>

#include "vox/camera/camera.hpp"
#include "vox/core/scene.hpp"
#include "vox/normals/normals.hpp"
#include "vox/ray/discrete_ray.hpp"

namespace vox {

/// strict: any surface point on the ray occludes; tangent: surface points are ignored;
/// halfspace: the paper's test (Sect. 3.3–3.4); skip:k: ignore the first k ray voxels, then
/// strict.
struct Criterion {
  enum class Kind { Strict, Tangent, HalfSpace, Skip };
  Kind kind = Kind::HalfSpace;
  int skip = 0;
  std::string name() const;                         ///< "strict", "tangent", "halfspace", "skip:3"
  static Criterion parse(const std::string& text);  ///< \throws InvalidInput
};

/// Per-point state; the numeric values are the PLY `state` property (stable schema).
enum class PointState : std::uint8_t {
  BackFacing = 0,
  OccludedInside = 1,
  OccludedSurface = 2,
  Visible = 3
};
const char* to_string(PointState s);

struct PointVisibility {
  PointState state = PointState::BackFacing;
  Coord blocker{-1, -1, -1};  ///< the occluding voxel, (−1,−1,−1) when none
  std::int32_t steps = 0;     ///< ray voxels examined (0 for back-facing points)
};

struct VisibilityOptions {
  Criterion criterion{};
  RayOptions rays{};
  /// |N⊥| ≤ parallel_eps (N_q parallel to the projection ray) ⇒ q occludes (halfspace).
  double parallel_eps = 1e-9;
};

/// Decide every surface point (same order as `points`, normals aligned with it). Parallel over
/// points (TBB); the output does not depend on the thread count.
/// \throws InvalidInput if the perspective centre lies in an object voxel or outside is NaN.
std::vector<PointVisibility> compute_visibility(const ClassifiedScene& scene,
                                                const SurfacePoints& points,
                                                const std::vector<Vec3>& normals,
                                                const Camera& camera,
                                                const VisibilityOptions& options);

/// Lookup structures of the plain walk, built once per scene: the sorted linear indices of
/// the surface points (they are in linear order, so `find` is a binary search, needed only
/// when a ray meets a surface point) and, for mixed rays, the 26-dilated object occupancy
/// (RayOptions::near_is_dilated). Memory: 8 bytes per surface point (+1 byte per voxel for
/// mixed rays); no dense per-voxel array is allocated otherwise.
struct VisibilityIndex {
  std::vector<std::size_t> linear;  ///< spec.linear(points[n]), increasing
  Grid3<std::uint8_t> near26;       ///< empty unless built with mixed_rays
  /// `mixed_rays`: also build near26 (needed only for RayModel::Mixed).
  VisibilityIndex(const ClassifiedScene& scene, const SurfacePoints& points,
                  bool mixed_rays = true);
  /// Index of the surface point at linear index v, or −1.
  std::int32_t find(std::size_t v) const {
    auto it = std::lower_bound(linear.begin(), linear.end(), v);
    return it != linear.end() && *it == v ? static_cast<std::int32_t>(it - linear.begin()) : -1;
  }
};

/// One point, for tests and tools (same semantics as compute_visibility; the camera is not
/// checked here).
PointVisibility point_visibility(const ClassifiedScene& scene, std::size_t point_index,
                                 const SurfacePoints& points, const std::vector<Vec3>& normals,
                                 const VisibilityIndex& index, const Camera& camera,
                                 const VisibilityOptions& options);

}  // namespace vox
