// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// \file Private: DiscreteRay's state and walk (vox/ray/discrete_ray.hpp documents the rays).
/// Tests and benchmarks that look at the walk itself may include it.

#include <array>
#include <cstddef>
#include <cstdint>

#include "vox/core/grid.hpp"
#include "vox/ray/discrete_ray.hpp"

namespace vox {
namespace detail {
__extension__ typedef __int128 RayWide;

/// u converted exactly to integers: U = u·2^S (see the file comment).
struct RayConversion {
  RayWide U[3] = {0, 0, 0};
  int S = 0;  // u = U / 2^S (point targets: S >= 0)
  bool exact = true;
  bool is_point = false;
  bool zero = true;
};

/// DiscreteRay's state and walk, with its error terms (|U_b|, the 6-walk's crossing terms, the
/// 26-line's Bresenham terms) of type Int: std::int64_t when every |U_b| < 2^59 (the terms stay
/// within 2·max|U| plus one step, below 2^61; products are formed in 128 bits), __int128
/// otherwise. Same arithmetic, same decisions; 64-bit state steps about twice as fast.
template <class Int>
class RayWalk {
 public:
  /// The constructor's work after validation; c == nullptr: an empty ray.
  void init(Coord p, const std::array<int, 3>& dims, const RayOptions& options,
            const Grid3<std::uint8_t>* near, const RayConversion* c);
  bool next(Coord& out);
  bool is_exact() const { return m_exact; }
  std::int32_t skip_within(const int lo[3], const int hi[3]);
  std::int32_t jump_within(const int lo[3], const int hi[3]);
  std::int32_t count_rest();
  bool at_walk_voxel() const { return m_npending == 0; }
  int sign(int axis) const { return m_s[axis]; }

 private:
  enum class Mode : std::uint8_t { Done, Line26, Walk6, Walk6s, Mixed };

  int choose() const;
  void step6(int m);
  void make_infinite(int m);
  int tie_block(int m);  // supercover: queue the block, step to its diagonal; tied axes
  void advance_line();   // Mixed: L(t) -> L(t+1)
  bool block_free();     // Mixed: no object voxel in the 3x3x3 block around m_v
  bool box_empty(const int lo[3], const int hi[3]) const;
  bool next26(Coord& out);
  bool next6(Coord& out);
  bool next6s(Coord& out);
  bool next_mixed(Coord& out);
  bool pop_pending(Coord& out);

  Mode m_mode = Mode::Done;
  bool m_exact = true;
  bool m_stop_after_pending = false;
  bool m_free_valid = false;
  bool m_supercover = false;
  bool m_near_dilated = false;
  std::uint8_t m_npending = 0, m_ipending = 0;
  int m_dims[3] = {0, 0, 0};
  int m_v[3] = {0, 0, 0};    // current voxel (6: the walk's state)
  int m_s[3] = {0, 0, 0};    // sign(u_b)
  int m_rem[3] = {0, 0, 0};  // 6: crossings left on each axis before the grid or segment end
  bool m_seg_limited[3] = {false, false, false};
  int m_rem0[3] = {0, 0, 0};  // 6: m_rem at construction (crossings made = m_rem0 − m_rem)
  Int m_A[3] = {0, 0, 0};     // 6: |U_b|
  Int m_e[3] = {0, 0, 0};     // 6: (2n_i+1)|U_j| − (2n_j+1)|U_i| for (i,j) = xy, xz, yz
  Int m_de[3][3];  // 6: change of m_e when axis m steps (set by the constructor for 6 and Mixed)
  // 26-line (26 and Mixed): driving axis, minor axes, Bresenham error terms.
  int m_a = 0, m_b[2] = {1, 2};
  int m_t = 0, m_t_last = 0;  // current slice; 26: last slice, Mixed: last 26-step slice
  int m_line[2] = {0, 0};     // Mixed: minor coordinates of L(m_t)
  Int m_r[2] = {0, 0};
  Int m_w[2] = {0, 0};       // 2|U_b| for the minor axes
  Int m_two_a = 0;           // 2|U_a|
  bool m_has_final = false;  // 26 point target: voxel containing c_is still to append
  Coord m_final{};
  const std::uint8_t* m_near = nullptr;
  std::ptrdiff_t m_stride[3] = {1, 0, 0};
  int m_free_at[3] = {0, 0, 0};
  Coord m_pending[7];  // supercover block voxels (m_npending of them are valid)
};

extern template class RayWalk<std::int64_t>;
extern template class RayWalk<RayWide>;
}  // namespace detail

}  // namespace vox
