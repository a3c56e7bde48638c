// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// \file Private: the layout behind VisibilityAccel (vox/visibility/visibility.hpp), built and
/// walked by fast.cpp. Tests and benchmarks that check the layout itself may include it.

#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "vox/core/grid.hpp"
#include "vox/visibility/visibility.hpp"

namespace vox::detail {

/// The grid is cut into bricks of 8^3 voxels. A brick is empty, full (every in-grid voxel
/// Inside) or mixed; only mixed bricks store their voxels (a 512-bit surface mask, a 512-bit
/// inside mask and per-slice ranks, ~150 bytes). The surface points are numbered in brick
/// order; `perm` maps that number back to the index in `points`, so the normal of a surface
/// voxel met by a ray is one brick lookup, one popcount and one array read. Plus the bounding
/// box of all object voxels, and per brick and octant of ray directions the largest cube of
/// empty bricks from it toward the octant (empty_reach), which lets a ray pass that cube at once;
/// and per axis, direction and layer the bounding box of the objects from that layer on
/// (ahead), which ends a ray early once it is past everything still ahead of it.
struct AccelLayout {
  static constexpr int kBrickBits = 3;
  static constexpr int kBrick = 1 << kBrickBits;
  enum : std::uint32_t { kEmptyBrick = 0, kFullBrick = 1, kFirstSlot = 2 };
  struct MixedBrick {
    std::uint64_t surface[kBrick];  ///< bit x + 8y of word z (brick-local coordinates)
    std::uint64_t inside[kBrick];
    std::uint32_t base;          ///< brick-order number of its first surface voxel
    std::uint16_t rank[kBrick];  ///< surface voxels in the words before word z
  };
  static constexpr int kMaxReach = 255;

  GridSpec spec;
  std::array<int, 3> nb{0, 0, 0};     ///< bricks per axis
  std::vector<std::uint32_t> bricks;  ///< per brick: kEmptyBrick, kFullBrick or kFirstSlot + slot
  std::vector<MixedBrick> mixed;      ///< the mixed bricks, by slot
  std::vector<std::int32_t> perm;     ///< brick-order number -> index in points
  /// Empty-space reach toward octant o (o has bit a set when rays move toward −a on axis a,
  /// toward +a or not at all otherwise). Per brick b: 0 for a non-empty brick, else the side r
  /// (at most kMaxReach) of the largest cube of bricks with corner b that extends toward the
  /// octant and holds no object voxel: every brick b + (σ0·d0, σ1·d1, σ2·d2), 0 <= d_a < r,
  /// σ_a = ±1 as o says, is empty or outside the grid. A ray that moves monotonically toward o
  /// (every discrete ray does, per axis) stays empty until it leaves that cube through one of
  /// its three far faces.
  std::array<std::vector<std::uint8_t>, 8> reach;
  Coord lo{0, 0, 0}, hi{-1, -1, -1};  ///< bounding box of the object voxels
  /// A box of voxels, empty when lo > hi on an axis.
  struct Box {
    Coord lo{0, 0, 0}, hi{-1, -1, -1};
  };
  /// ahead_boxes[2a + (σ < 0)][c] for axis a, direction σ = ±1 and voxel layer c: a box (the
  /// union of the non-empty bricks' cubes, within lo/hi) that holds every object voxel x with
  /// x_a >= c (σ = +1) or x_a <= c (σ = −1). Every voxel a ray lists after a walk voxel q
  /// lies on the side σ_a = sign(u_a) of q's layer (or in it), so once q is past this box on
  /// some axis b in the ray's direction, the ray meets no object voxel any more.
  std::array<std::vector<Box>, 6> ahead_boxes;
  Grid3<std::uint8_t> near;  ///< dilate26(objects), only with mixed_rays

  const std::uint8_t* empty_reach(int octant) const { return reach[octant].data(); }
  /// ahead_boxes for axis a and a ray's sign on it (0: either; +1 is used).
  const Box& ahead(int a, int sign, int c) const {
    return ahead_boxes[static_cast<std::size_t>(2 * a + (sign < 0))][static_cast<std::size_t>(c)];
  }
  std::size_t brick_index(Coord c) const {
    return static_cast<std::size_t>(c.i >> kBrickBits) +
           static_cast<std::size_t>(nb[0]) *
               (static_cast<std::size_t>(c.j >> kBrickBits) +
                static_cast<std::size_t>(nb[1]) * static_cast<std::size_t>(c.k >> kBrickBits));
  }
  /// Brick-order number of the surface voxel c (in the grid), or −1.
  std::int32_t rank_of(Coord c) const;
  /// Label of c (Empty outside the grid).
  Label label(Coord c) const;
};

/// How often the fast path took its shortcuts, summed over every query since the program
/// started (for tests: the shortcuts are exercised, not only correct). Added once per chunk of
/// points, so the counting costs nothing per step.
struct FastPathCounts {
  std::atomic<std::uint64_t> jumps{0};          ///< empty-brick jumps that consumed voxels
  std::atomic<std::uint64_t> long_jumps{0};     ///< of those, jumps of more than 3 bricks' widths
  std::atomic<std::uint64_t> jumped_voxels{0};  ///< voxels consumed by those jumps
  std::atomic<std::uint64_t> past_objects{0};   ///< rays ended early by ahead_boxes
  /// Voxels of rays ended early (by ahead_boxes or the objects' box) counted, not visited.
  std::atomic<std::uint64_t> counted_voxels{0};
};
FastPathCounts& fast_path_counts();

inline const AccelLayout& layout_of(const VisibilityAccel& accel) {
  return *accel.m_layout;
}

}  // namespace vox::detail
