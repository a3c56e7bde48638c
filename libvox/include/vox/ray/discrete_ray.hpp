// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// \file Discrete viewing rays (DESIGN.md, Discrete viewing rays). Index space throughout:
/// the ray starts at the centre of voxel p (integer point) and follows the continuous segment
/// to the centre of projection c_is (perspective) or the half-line along the (any non-zero)
/// direction toward the viewer (orthographic). Let u = c_is − p or u = direction. p itself is
/// never listed. The walk ends at the first voxel outside the box [0, dims) (not listed) or at
/// the end of the segment (below). p outside the box, or u = 0 for a point target: empty ray.
///
/// Exactness: the inputs (c_is and p, or the direction) are doubles, i.e. exact rationals.
/// The constructor converts u exactly into integers U = u·2^S (128-bit); every decision (26:
/// rounding of the minor coordinates, ties at exactly 1/2; 6: which cube face the segment
/// leaves through, ties at edges and corners; the end of the segment) is then exact integer
/// arithmetic (Bresenham-like error terms), so integer camera positions give exact ties.
/// A component |u_b| < 2^-40·max|u| is replaced by 0: this changes nothing inside a grid of
/// fewer than 2^31 voxels per axis. Directions are always converted exactly. A point target
/// is converted exactly unless u needs more than 116 bits (a non-zero coordinate of c_is
/// below ~2^-52 where p's coordinate is non-zero, or |u| ≥ 2^60): then U is rounded, by less
/// than 2^-80 voxel (|u| ≥ 2^60: the ray becomes the half-line along u, relative error
/// < 2^-60), and `is_exact()` is false.
///
/// Tie and end rules (documented, tested). "Crossing n of axis b" is the boundary plane at
/// distance n + 1/2 from p along b, reached at parameter τ = (n + 1/2)/|u_b| (the segment is
/// τ ∈ [0, 1]). rhu(x) = ⌊x + 1/2⌋ (round half up, toward +∞).
///  - 26: driving axis a = argmax |u_i| (ties: lowest axis); the voxel of slice t = 1, 2, ...
///    has coordinate p_a + sign(u_a)·t on a and p_b + rhu(u_b·t/|u_a|) on the others. Point
///    target: slices t = 1..T with T = |rhu(c_a) − p_a|; then, if the voxel rhu(c_is) (the
///    voxel containing c_is, rounded per axis) differs from the voxel of slice T, it is
///    appended (it differs by 1 in at most the minor coordinates: still 26-adjacent). So the
///    last voxel is rhu(c_is) (unless the ray left the grid before).
///  - 6, FixedAxisOrder: Amanatides–Woo; when the segment leaves the current cube through an
///    edge or corner (several axes reach their boundary at the same parameter), step the tied
///    axes one at a time in order x, y, z (whatever the signs of u: mirroring an axis mirrors
///    a half-line's ray voxel by voxel; permuting axes does not); every listed voxel is
///    6-adjacent to the previous one. Point target: crossing n of axis b is made iff τ < 1, or τ =
///    1 and u_b > 0; so the last voxel is rhu(c_is), the voxel containing c_is, as for 26.
///  - 6, Supercover: as FixedAxisOrder, but at an edge (corner) every voxel of the 2×2 (2×2×2)
///    block around it other than the current one is listed, each once, in binary order of
///    the tied axes (x; y; x+y; z; x+z; y+z; x+y+z, each moved toward the viewer); the walk
///    continues from the diagonal one. Block voxels outside the grid are skipped; the walk
///    ends if the diagonal one is outside. Point target: every crossing with τ ≤ 1 is made.
///    Result: exactly the voxels inside the grid, other than p, whose closed cube meets the
///    closed segment (half-line). When c_is lies on a cube boundary, every voxel whose closed
///    cube contains c_is is listed, the last one beyond it in the ray's direction.
///  - Mixed (Yagel et al.): the 6-walk (with `ties`), except that from a voxel v = L(t) of
///    the 26-line whose 3×3×3 block (v and its 26 neighbours; voxels outside the grid count
///    as empty) holds no object voxel (`near` ≠ 0), it makes a 26-step to L(t+1) and resumes
///    the 6-walk there exactly. Here L(t) is the voxel the 6-walk occupies just before the
///    parameter t/|u_a| of slice t (the 26 voxel, but with half-way minor coordinates rounded
///    toward p instead of up), so the 6-walk state at L(t) is the exact one. Point target:
///    26-steps only to slices t ≤ |u_a|. Consequence (tested): a Mixed ray is the 6 ray with
///    some voxels left out, each of them a 26-neighbour of an earlier listed voxel whose block
///    is empty; so it meets exactly the object voxels the 6 ray meets, in the same order.
///    From a voxel off the line the 6-walk continues (it reaches L(t) within one slice).
///    near == nullptr: Mixed behaves as 6. With RayOptions::near_is_dilated, `near` is
///    dilate26(objects) and the block test is one read.

#include <array>
#include <cstddef>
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
  /// Mixed: `near` already holds dilate26(objects) (one read per step instead of the 3×3×3
  /// block: ~10× faster in a large grid); same rays.
  bool near_is_dilated = false;
};

/// Where rays go: toward a point (perspective centre, index space) or along a direction
/// toward the viewer (orthographic: −d, index space == world direction since h is uniform).
struct RayTarget {
  bool is_point = false;
  Vec3 point_is = Vec3::Zero();
  Vec3 direction = Vec3::Zero();
  /// Set by toward_point (perspective: every ray of a view goes to the same point): the
  /// point's exact integer form X_b = point_is_b·2^scale, kept when |X_b| < 2^62, so that a ray
  /// toward it needs no floating-point conversion. Used only while `prepared_point` still
  /// equals point_is; same rays either way, only the set-up is faster.
  bool prepared = false;
  int scale = 0;
  std::int64_t scaled[3] = {0, 0, 0};
  int neg_exp[3] = {0, 0, 0};  ///< −(exponent of point_is_b's odd significand); INT_MIN for 0
  Vec3 prepared_point = Vec3::Zero();
  static RayTarget toward_point(const Vec3& c_is);
  static RayTarget along(const Vec3& dir) { return {false, Vec3::Zero(), dir}; }
};

/// Stateful traversal: `next(out)` writes the next voxel and returns true, or returns false
/// when the ray has ended. Cheap to construct (no allocation). Not thread-safe per object;
/// use one per ray.
class DiscreteRay {
 public:
  /// \param dims grid size (walk ends on leaving [0,dims)); \param near for Mixed only
  /// (object occupancy over the same grid; may be null for other models). O(1), no allocation.
  /// \throws InvalidInput for a zero or non-finite direction, a non-finite point, or a
  /// `near` grid whose dims differ from `dims` (Mixed).
  DiscreteRay(Coord p, const RayTarget& target, const std::array<int, 3>& dims,
              const RayOptions& options, const Grid3<std::uint8_t>* near = nullptr);
  bool next(Coord& out);
  /// True when the walk runs on 64-bit terms (every |U_b| < 2^59), false for 128-bit ones;
  /// the rays are the same (for tests and benchmarks).
  bool uses_64bit_state() const { return m_narrow; }
  /// False iff the conversion of u to integers had to round (see the file comment).
  bool is_exact() const;
  /// Consume the upcoming voxels of the ray while they lie in the box [lo, hi] (inclusive,
  /// index space), without listing them; returns how many were consumed. Afterwards next()
  /// continues with the first voxel outside the box, exactly as if those voxels had been
  /// listed by next(). Supported for TwentySix and Six with FixedAxisOrder (Supercover and
  /// Mixed: consumes nothing and returns 0). Cost: one integer step per consumed voxel, no
  /// memory reads.
  std::int32_t skip_within(const int lo[3], const int hi[3]);
  /// Six with FixedAxisOrder: exactly skip_within (same voxels consumed, same state after,
  /// same return value), in O(1): the parameter where the walk leaves the box (or ends) is
  /// found by exact integer comparisons of crossing parameters (2n+1)/(2|U_b|), ties in the
  /// order x, y, z as next(), and every axis' DDA state is advanced by its number of
  /// crossings before it. Falls back to skip_within's stepping when |U| is too large for
  /// 128-bit products (>= 2^90) and for the other models.
  std::int32_t jump_within(const int lo[3], const int hi[3]);
  /// Consume the rest of the ray; returns the number of voxels next() would still list.
  std::int32_t count_rest();
  /// After next() returned a voxel: true unless it was a Supercover block voxel with more
  /// voxels of the same 2x2(x2) block still to come (the walk's own voxel comes last).
  bool at_walk_voxel() const;
  /// −1, 0 or +1: the direction of the ray on an axis (sign of U_b; 0 for a dropped or zero
  /// component and for an empty ray). Every listed voxel's coordinate moves only this way.
  int sign(int axis) const;

 private:
  /// The walk's state, a detail::RayWalk with 64-bit or 128-bit error terms
  /// (src/ray/ray_walk.hpp), kept in place so that constructing a ray allocates nothing.
  static constexpr std::size_t kStateBytes = 576;
  alignas(16) unsigned char m_state[kStateBytes];
  bool m_narrow = true;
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

/// near_dilated(v) = 1 iff the 3×3×3 block around v holds a voxel with objects != 0 (voxels
/// outside the grid are empty): the mask for RayOptions::near_is_dilated. O(size), same spec.
Grid3<std::uint8_t> dilate26(const Grid3<std::uint8_t>& objects);

/// Parse "6", "26", "mixed" (and "6s" / "6-supercover" for Six with Supercover ties,
/// "mixed-6s" / "mixed-supercover" for Mixed with Supercover ties).
/// \throws InvalidInput naming the accepted values.
RayOptions parse_ray_options(const std::string& text);
/// Canonical name: "6", "6s", "26", "mixed", "mixed-6s" (ties are irrelevant for 26);
/// parse_ray_options(to_string(o)) == o up to that.
std::string to_string(const RayOptions& options);

}  // namespace vox
