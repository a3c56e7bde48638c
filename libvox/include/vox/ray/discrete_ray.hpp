// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// \file Discrete viewing rays (DESIGN.md, Discrete viewing rays). Index space throughout:
/// the ray starts at the centre of voxel p (integer point) and follows the continuous segment
/// to the centre of projection c_is (perspective) or the half-line along the unit... (any
/// non-zero) direction toward the viewer (orthographic). p itself is never listed. The walk
/// ends at the first voxel outside the box [0, dims) (not listed) or after the voxel containing
/// c_is (listed, if inside the box).
///
/// Exactness: the inputs (c_is − p or the direction) are doubles, i.e. exact rationals; every
/// decision (26: rounding of the minor coordinates, ties at exactly 1/2; 6: which cube face
/// the segment leaves through, ties at edges and corners) is made with exact integer
/// arithmetic on the doubles' mantissas, so integer camera positions give exact ties.
///
/// Tie rules (documented, tested):
///  - 26: driving axis a = argmax |u_i| (ties: lowest axis); at slice t the other coordinates
///    are p_b + u_b·t/|u_a| rounded half up (x.5 ↦ x+1, i.e. toward +∞).
///  - 6, FixedAxisOrder: when the segment leaves the current cube through an edge or corner
///    (several axes reach their boundary at the same parameter), step the tied axes one at a
///    time in order x, y, z; every listed voxel is 6-adjacent to the previous one.
///  - 6, Supercover: as FixedAxisOrder, but at an edge/corner every voxel of the 2×2 (2×2×2)
///    block around it is listed (each once): all voxels whose closed cube meets the segment.
///  - Mixed: the 6-walk, except that from a voxel whose 26-neighbourhood holds no object voxel
///    (per the `near` mask: 1 = object voxel) the walk jumps to the 26-line voxel of the next
///    driving-axis slice (a 26-step) and resumes the 6-walk from there.

#include <cstdint>
#include <iterator>
#include <optional>
#include <string>

#include "vox/core/grid.hpp"

namespace vox {

enum class RayModel { TwentySix, Six, Mixed };
enum class TiePolicy { FixedAxisOrder, Supercover };

struct RayOptions {
  RayModel model = RayModel::TwentySix;
  TiePolicy ties = TiePolicy::FixedAxisOrder;  ///< for Six and the 6-steps of Mixed
};

/// Where rays go: toward a point (perspective centre, index space) or along a direction
/// toward the viewer (orthographic: −d, index space == world direction since h is uniform).
struct RayTarget {
  bool is_point = false;
  Vec3 point_is = Vec3::Zero();
  Vec3 direction = Vec3::Zero();
  static RayTarget toward_point(const Vec3& c_is) { return {true, c_is, Vec3::Zero()}; }
  static RayTarget along(const Vec3& dir) { return {false, Vec3::Zero(), dir}; }
};

/// Stateful traversal: `next(out)` writes the next voxel and returns true, or returns false
/// when the ray has ended. Cheap to construct (no allocation). Not thread-safe per object;
/// use one per ray.
class DiscreteRay {
 public:
  /// \param dims grid size (walk ends on leaving [0,dims)); \param near for Mixed only
  /// (object occupancy over the same grid; may be null for other models).
  DiscreteRay(Coord p, const RayTarget& target, const std::array<int, 3>& dims,
              const RayOptions& options, const Grid3<std::uint8_t>* near = nullptr);
  bool next(Coord& out);

 private:
  // State: defined by the ray module's implementer (plain members, no heap allocation).
};

/// Range adaptor: `for (Coord q : ray_voxels(p, target, dims, options)) ...`.
class RayRange {
 public:
  RayRange(Coord p, const RayTarget& target, const std::array<int, 3>& dims,
           const RayOptions& options, const Grid3<std::uint8_t>* near = nullptr)
      : m_p(p), m_target(target), m_dims(dims), m_options(options), m_near(near) {}
  class iterator {
   public:
    using value_type = Coord;
    using difference_type = std::ptrdiff_t;
    iterator() = default;
    explicit iterator(const RayRange& r)
        : m_ray(std::in_place, r.m_p, r.m_target, r.m_dims, r.m_options, r.m_near) {
      ++*this;
    }
    const Coord& operator*() const { return m_cur; }
    iterator& operator++() {
      m_done = !m_ray || !m_ray->next(m_cur);
      return *this;
    }
    void operator++(int) { ++*this; }
    bool operator==(std::default_sentinel_t) const { return m_done; }

   private:
    std::optional<DiscreteRay> m_ray;
    Coord m_cur{};
    bool m_done = true;
  };
  iterator begin() const { return iterator(*this); }
  std::default_sentinel_t end() const { return {}; }

 private:
  Coord m_p;
  RayTarget m_target;
  std::array<int, 3> m_dims;
  RayOptions m_options;
  const Grid3<std::uint8_t>* m_near;
};

inline RayRange ray_voxels(Coord p, const RayTarget& target, const std::array<int, 3>& dims,
                           const RayOptions& options, const Grid3<std::uint8_t>* near = nullptr) {
  return RayRange(p, target, dims, options, near);
}

/// Parse "6", "26", "mixed" (and "6s" / "6-supercover" for Six with Supercover ties).
RayOptions parse_ray_options(const std::string& text);
std::string to_string(const RayOptions& options);

}  // namespace vox
