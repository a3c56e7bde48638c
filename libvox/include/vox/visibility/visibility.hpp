// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// \file Visibility criteria (DESIGN.md, Visibility criteria; the paper's Sect. 3).

#include <algorithm>
#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "vox/camera/camera.hpp"
#include "vox/core/packed.hpp"
#include "vox/core/scene.hpp"
#include "vox/ray/discrete_ray.hpp"
#include "vox/surface/surface.hpp"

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
  /// true: the plain implementation (dense labels, one DiscreteRay per point, every voxel read
  /// up to the deciding voxel or the grid exit), the reference the fast path is
  /// tested against; same results. Only compute_visibility on a ClassifiedScene has it (the
  /// VisibilityAccel and LabelGrid2 forms throw InvalidInput).
  bool reference = false;
};

/// Decide every surface point (same order as `points`, normals aligned with it). Parallel over
/// points (TBB); the output does not depend on the thread count. Uses the fast path
/// (VisibilityAccel, built here for this call) unless options.reference; the result is the
/// same either way (state, blocker and steps; tested).
/// \throws InvalidInput if the perspective centre lies in an object voxel or outside is NaN.
std::vector<PointVisibility> compute_visibility(const ClassifiedScene& scene,
                                                const SurfacePoints& points,
                                                const std::vector<Vec3>& normals,
                                                const Camera& camera,
                                                const VisibilityOptions& options);

struct VisibilityAccelOptions {
  /// Also build the 26-dilated occupancy that RayModel::Mixed needs (1 byte per voxel, dense:
  /// avoid at 2048^3; 26 and 6 rays need nothing per voxel).
  bool mixed_rays = false;
};

class VisibilityAccel;
namespace detail {
struct AccelLayout;  // src/visibility/accel.hpp
const AccelLayout& layout_of(const VisibilityAccel& accel);
}  // namespace detail

/// Acceleration structure of the fast path, built once per scene and reused for any number of
/// views, criteria and ray models (index space). Built from 2-bit labels (no ClassifiedScene
/// needed) or from a ClassifiedScene; it keeps no reference to its inputs.
///
/// The grid is cut into bricks of 8^3 voxels; only bricks that hold both surface and other
/// voxels store their voxels, the surface points are numbered in brick order, and per brick
/// and octant of ray directions the reach of empty space is kept so a ray passes empty regions
/// at once. Memory: 4 + 8 bytes per brick (0.19 bit per voxel) + ~150 bytes per mixed brick +
/// 4 bytes per surface point (+ 1 byte per voxel with mixed_rays).
/// Immutable after construction; thread-safe. Copies share the (immutable) structure.
class VisibilityAccel {
 public:
  /// \pre points are exactly the Surface voxels of `labels`, in increasing linear order
  /// (as surface_points() returns them). \throws InvalidInput otherwise.
  VisibilityAccel(const LabelGrid2& labels, const SurfacePoints& points,
                  const VisibilityAccelOptions& options = {});
  VisibilityAccel(const ClassifiedScene& scene, const SurfacePoints& points,
                  const VisibilityAccelOptions& options = {});

  const GridSpec& spec() const;
  std::size_t point_count() const;
  bool has_mixed_rays() const;
  /// Label of an in-grid voxel (Empty outside the grid).
  Label label(Coord c) const;
  /// Index in `points` of the surface voxel c, or −1 (c not a surface voxel).
  std::int32_t point_index(Coord c) const;
  /// Bytes held (tables, masks, permutation).
  std::size_t memory_bytes() const;
  /// Bounding box of the object voxels (lo > hi when there is none).
  Coord box_lo() const;
  Coord box_hi() const;

 private:
  friend const detail::AccelLayout& detail::layout_of(const VisibilityAccel& accel);
  std::shared_ptr<const detail::AccelLayout> m_layout;
};

/// The fast path on a prebuilt structure: same contract and same results as compute_visibility
/// with options.reference. `points` and `normals` as given to the accel's constructor
/// (normals may differ between calls). Cost: ortho rays share one precomputed step table;
/// empty bricks are passed in one jump along the same discrete ray, the walk stops deciding
/// once the ray has left the objects' bounding box. Parallel over points (TBB).
/// \throws InvalidInput as compute_visibility, or for Mixed rays on an accel built without
/// mixed_rays.
std::vector<PointVisibility> compute_visibility(const VisibilityAccel& accel,
                                                const SurfacePoints& points,
                                                const std::vector<Vec3>& normals,
                                                const Camera& camera,
                                                const VisibilityOptions& options);

/// The fast path on 2-bit packed labels (no ClassifiedScene): builds a VisibilityAccel
/// (with mixed_rays iff options ask for Mixed rays) and decides every point. The camera
/// error names the voxel but not the object (the labels hold no ids).
std::vector<PointVisibility> compute_visibility(const LabelGrid2& labels,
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
