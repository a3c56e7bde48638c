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
  /// Back to a default-constructed walk as far as init() and the walk can tell: every member
  /// but the supercover queue m_pending (read only where written first) and m_de (set by init
  /// for the models that read it, indeterminate in a new walk too). Cheaper than assigning a
  /// new walk, so a caller can reuse one walk for many rays. Keep in step with the members.
  void reset() {
    m_mode = Mode::Done;
    m_exact = true;
    m_stop_after_pending = m_free_valid = m_supercover = m_near_dilated = false;
    m_npending = m_ipending = 0;
    for (int b = 0; b < 3; ++b) {
      m_dims[b] = m_v[b] = m_s[b] = m_rem[b] = m_rem0[b] = m_free_at[b] = 0;
      m_seg_limited[b] = false;
      m_A[b] = m_e[b] = 0;
    }
    m_a = 0;
    m_b[0] = 1;
    m_b[1] = 2;
    m_t = m_t_last = 0;
    m_line[0] = m_line[1] = 0;
    m_r[0] = m_r[1] = m_w[0] = m_w[1] = 0;
    m_two_a = 0;
    m_has_final = false;
    m_final = Coord{};
    m_near = nullptr;
    m_stride[0] = 1;
    m_stride[1] = m_stride[2] = 0;
  }
  bool next(Coord& out);
  /// True while the walk is a 6-walk without supercover blocks (Six with FixedAxisOrder), the
  /// model next6_while() runs.
  bool is_walk6() const { return m_mode == Mode::Walk6; }
  /// is_walk6() walks only: next() repeated, ++steps for each voxel q it lists, while
  /// pass(q, steps) is true. Returns false when the walk ends (next() returned false), true
  /// with the first voxel pass rejected in `out` (the walk then stands at it, as after the
  /// next() that listed it). Same voxels as next(); the terms stay in registers meanwhile.
  template <class Pass>
  bool next6_while(Coord& out, std::int32_t& steps, Pass&& pass);
  /// True while the walk is a 26-line (TwentySix), the model next26_while() runs.
  bool is_line26() const { return m_mode == Mode::Line26; }
  /// is_line26() walks only: as next6_while(), except that the voxel returned in `out` may also
  /// be the line's last one (a point target's final voxel), which pass has not seen.
  template <class Pass>
  bool next26_while(Coord& out, std::int32_t& steps, Pass&& pass);
  /// The fast path's inner step: next6_while / next26_while for the walks that have them, else
  /// one next() (++steps when it lists a voxel, which pass does not see).
  template <class Pass>
  [[gnu::always_inline]] bool next_while(Coord& out, std::int32_t& steps, Pass&& pass) {
    if (is_walk6()) return next6_while(out, steps, pass);
    if (is_line26()) return next26_while(out, steps, pass);
    const bool listed = next(out);
    steps += listed;
    return listed;
  }
  bool is_exact() const { return m_exact; }
  std::int32_t skip_within(const int lo[3], const int hi[3]);
  std::int32_t jump_within(const int lo[3], const int hi[3]);
  std::int32_t count_rest();
  /// TwentySix and Six with FixedAxisOrder, after next() listed a voxel: count_rest() on a copy
  /// (returned in `count`, this walk unchanged) and the box [lo, hi] of every voxel the walk
  /// would still list (empty, lo > hi, when none). False for the other models.
  bool rest_box(int lo[3], int hi[3], std::int32_t& count) const;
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

// The per-step part of the walk, inline so that a caller's loop over next() (the fast
// visibility path) compiles to one loop; the rest lives in discrete_ray.cpp.

template <class Int>
inline int RayWalk<Int>::choose() const {
  // Smallest next crossing parameter; ties to the lowest axis (FixedAxisOrder).
  return (m_e[0] <= 0 && m_e[1] <= 0) ? 0 : (m_e[2] <= 0 ? 1 : 2);
}

template <class Int>
inline void RayWalk<Int>::step6(int m) {
  m_v[m] += m_s[m];
  --m_rem[m];
  m_e[0] += m_de[m][0];
  m_e[1] += m_de[m][1];
  m_e[2] += m_de[m][2];
  if (m_rem[m] == 0 && m_seg_limited[m]) [[unlikely]]
    make_infinite(m);
}

template <class Int>
inline bool RayWalk<Int>::next26(Coord& out) {
  if (m_t == m_t_last) {
    const Coord cur{m_v[0], m_v[1], m_v[2]};
    m_mode = Mode::Done;
    if (m_has_final && m_final != cur &&
        GridSpec{{m_dims[0], m_dims[1], m_dims[2]}}.contains(m_final)) {
      out = m_final;
      return true;
    }
    return false;
  }
  ++m_t;
  m_v[m_a] += m_s[m_a];
  for (int i = 0; i < 2; ++i) {
    // Branch-free: whether a minor axis steps is data dependent (frequency |u_b|/|u_a|).
    const Int r = m_r[i] + m_w[i];
    const bool fire = r >= 0;
    m_v[m_b[i]] += fire ? m_s[m_b[i]] : 0;
    m_r[i] = r - (fire ? m_two_a : Int(0));
  }
  if (static_cast<unsigned>(m_v[0]) >= static_cast<unsigned>(m_dims[0]) ||
      static_cast<unsigned>(m_v[1]) >= static_cast<unsigned>(m_dims[1]) ||
      static_cast<unsigned>(m_v[2]) >= static_cast<unsigned>(m_dims[2])) {
    m_mode = Mode::Done;
    return false;
  }
  out = Coord{m_v[0], m_v[1], m_v[2]};
  return true;
}

template <class Int>
inline bool RayWalk<Int>::next6(Coord& out) {
  const int m = choose();
  if (m_rem[m] == 0) {
    m_mode = Mode::Done;
    return false;
  }
  step6(m);
  out = Coord{m_v[0], m_v[1], m_v[2]};
  return true;
}

template <class Int>
template <class Pass>
inline bool RayWalk<Int>::next6_while(Coord& out, std::int32_t& steps, Pass&& pass) {
  int v[3] = {m_v[0], m_v[1], m_v[2]};
  int rem[3] = {m_rem[0], m_rem[1], m_rem[2]};
  Int e[3] = {m_e[0], m_e[1], m_e[2]};
  auto store = [&] {
    for (int b = 0; b < 3; ++b) {
      m_v[b] = v[b];
      m_rem[b] = rem[b];
      m_e[b] = e[b];
    }
  };
  // step6() on the local terms (constant m, so they stay in registers); false: no crossing
  // left on axis m, the walk is over.
  auto step = [&](const int m) {
    if (rem[m] == 0) return false;
    v[m] += m_s[m];
    --rem[m];
    e[0] += m_de[m][0];
    e[1] += m_de[m][1];
    e[2] += m_de[m][2];
    if (rem[m] == 0 && m_seg_limited[m]) [[unlikely]] {
      store();
      make_infinite(m);
      e[0] = m_e[0];
      e[1] = m_e[1];
      e[2] = m_e[2];
    }
    return true;
  };
  for (;;) {
    // choose(): smallest next crossing parameter, ties to the lowest axis.
    const bool ok = (e[0] <= 0 && e[1] <= 0) ? step(0) : (e[2] <= 0 ? step(1) : step(2));
    if (!ok) {
      store();
      m_mode = Mode::Done;
      return false;
    }
    ++steps;
    const Coord q{v[0], v[1], v[2]};
    if (!pass(q, steps)) {
      store();
      out = q;
      return true;
    }
  }
}

template <class Int>
template <class Pass>
inline bool RayWalk<Int>::next26_while(Coord& out, std::int32_t& steps, Pass&& pass) {
  // next26() on local terms: each slice moves v by da (the driving axis) plus d0 / d1 when
  // the minor axes' Bresenham terms fire, all with constant indices so they stay in registers.
  int v[3] = {m_v[0], m_v[1], m_v[2]};
  int da[3] = {0, 0, 0}, d0[3] = {0, 0, 0}, d1[3] = {0, 0, 0};
  da[m_a] = m_s[m_a];
  d0[m_b[0]] = m_s[m_b[0]];
  d1[m_b[1]] = m_s[m_b[1]];
  const unsigned n0 = static_cast<unsigned>(m_dims[0]), n1 = static_cast<unsigned>(m_dims[1]),
                 n2 = static_cast<unsigned>(m_dims[2]);
  const Int w0 = m_w[0], w1 = m_w[1], two_a = m_two_a;
  Int r0 = m_r[0], r1 = m_r[1];
  int t = m_t;
  const int t_last = m_t_last;
  auto store = [&] {
    m_v[0] = v[0];
    m_v[1] = v[1];
    m_v[2] = v[2];
    m_r[0] = r0;
    m_r[1] = r1;
    m_t = t;
  };
  for (;;) {
    if (t == t_last) {  // the line's end (and a point target's final voxel): next26()
      store();
      if (!next26(out)) return false;
      ++steps;
      return true;
    }
    ++t;
    const Int s0 = r0 + w0, s1 = r1 + w1;
    const bool f0 = s0 >= 0, f1 = s1 >= 0;
    r0 = s0 - (f0 ? two_a : Int(0));
    r1 = s1 - (f1 ? two_a : Int(0));
    for (int b = 0; b < 3; ++b) v[b] += da[b] + (f0 ? d0[b] : 0) + (f1 ? d1[b] : 0);
    if (static_cast<unsigned>(v[0]) >= n0 || static_cast<unsigned>(v[1]) >= n1 ||
        static_cast<unsigned>(v[2]) >= n2) {
      store();
      m_mode = Mode::Done;
      return false;
    }
    ++steps;
    const Coord q{v[0], v[1], v[2]};
    if (!pass(q, steps)) {
      store();
      out = q;
      return true;
    }
  }
}

template <class Int>
inline bool RayWalk<Int>::next(Coord& out) {
  switch (m_mode) {
    case Mode::Line26:
      return next26(out);
    case Mode::Walk6:
      return next6(out);
    case Mode::Walk6s:
      return next6s(out);
    case Mode::Mixed:
      return next_mixed(out);
    case Mode::Done:
      break;
  }
  return false;
}

extern template class RayWalk<std::int64_t>;
extern template class RayWalk<RayWide>;

/// DiscreteRay(p, target, dims, options, near)'s walk built in `walk` (any walk, e.g. the
/// previous ray's: it is reset first) when it runs on 64-bit terms
/// (DiscreteRay::uses_64bit_state()), with the same checks (\throws InvalidInput as the
/// constructor does); false, `walk` unusable until built again, when the ray needs 128-bit
/// terms (use a DiscreteRay). The walk then lists exactly the DiscreteRay's voxels, with the same
/// skip_within, jump_within, count_rest, at_walk_voxel and sign.
bool make_narrow_walk(Coord p, const RayTarget& target, const std::array<int, 3>& dims,
                      const RayOptions& options, const Grid3<std::uint8_t>* near,
                      RayWalk<std::int64_t>& walk);
}  // namespace detail

}  // namespace vox
