// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// \file A uniform grid of triangle lists over a mesh's bounding box, for nearest searches from
/// points close to the mesh (the voxel centres of its surface, TrueNormals): the search reads
/// the query's cell and its 26 neighbours only, and says when that block cannot prove the answer
/// (a point far from the mesh); the caller then asks the BVH (bvh.hpp), whose contract it
/// shares. No CGAL. Used by TrueNormals (libvox/src/normals/true_normals.cpp).

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <vector>

#include "exact/bvh.hpp"

namespace vox::detail {

class CellGrid {
 public:
  using Corners = Bvh::Corners;

  CellGrid() = default;
  /// Over `triangles` (triangle i = corners i, every corner finite). Cell edge s: the median of
  /// the triangles' largest box extents, enlarged so that there are at most
  /// max(4096, 8 × #triangles) cells. Each triangle is listed in every cell its bounding box
  /// meets. Memory: 120 bytes per triangle (corners, box) + 4 per list entry (~4 per triangle
  /// on tessellated surfaces) + 4 per cell. The grid stays empty (every search returns false) when
  /// the lists would exceed 32 entries per triangle on average (a few huge triangles among small
  /// ones).
  explicit CellGrid(const std::vector<Corners>& triangles);

  bool empty() const { return m_start.empty(); }
  double cell_size() const { return m_s; }
  std::size_t num_cells() const { return m_start.empty() ? 0 : m_start.size() - 1; }
  std::size_t num_entries() const { return m_entries.size(); }

  /// Bvh::nearest's contract (the same triangles, indices ascending, into `out`), searching the
  /// 3×3×3 cells around x's cell (x's cell clamped into the grid; only the cells whose padded
  /// box lies within the bound, x's own first, after the previous query's nearest triangle on
  /// this thread, a real triangle that only tightens the bound early). Returns false, with `out`
  /// meaningless, when that block cannot prove the answer: no triangle found, or some cell
  /// outside the block lies within best + slack + margin of x.
  ///
  /// Why the answer is Bvh::nearest's, under its margin assumption (the caller's own distance
  /// of a triangle is at least its true distance − margin): a triangle t of the answer has
  /// own(t) ≤ best + slack, so a point y of t lies within b = best + slack + margin of x. y lies
  /// in the cell C of index floor(fl((y − lo)·(1/s))) per axis (clamped), and t is listed in C
  /// (the same monotone computation on t's box bounds brackets that index). C's box, padded by
  /// m_pad (above the rounding of that index computation), contains y, so its distance from x
  /// is ≤ |x − y| ≤ b: if C is outside the block, the block's completeness test fails; inside,
  /// C is read (cells and triangle boxes are skipped only when their lowered distance exceeds
  /// the current bound, which is never below b). So every triangle of the answer is ranked,
  /// the global argmin among them, and the kept set is Bvh::nearest's.
  template <class Distance>
  bool nearest(const Vec3& x, double slack, double margin, Distance&& distance,
               std::vector<std::uint32_t>& out) const;

 private:
  Vec3 m_lo = Vec3::Zero();
  double m_s = 0, m_inv_s = 0, m_pad = 0;
  std::array<int, 3> m_dims{0, 0, 0};
  std::vector<std::uint32_t> m_start;    ///< per cell (x fastest): first entry; one more at the end
  std::vector<std::uint32_t> m_entries;  ///< per cell: its triangles' indices
  std::vector<Corners> m_tri;            ///< by triangle index
  std::vector<std::array<double, 6>> m_box;  ///< by triangle index: lo xyz, hi xyz

  int cell_index(double v, int a) const {
    const double f = std::floor((v - m_lo[a]) * m_inv_s);
    return f <= 0 ? 0 : (f >= m_dims[a] - 1 ? m_dims[a] - 1 : static_cast<int>(f));
  }
};

template <class Distance>
bool CellGrid::nearest(const Vec3& x, double slack, double margin, Distance&& distance,
                       std::vector<std::uint32_t>& out) const {
  out.clear();
  if (m_start.empty() || !x.allFinite()) return false;
  constexpr double inf = std::numeric_limits<double>::infinity();
  int c[3];
  double gap[3][3];  // per axis, per offset −1, 0, +1: x's distance from that cell slab
  for (int a = 0; a < 3; ++a) {
    c[a] = cell_index(x[a], a);
    for (int o = -1; o <= 1; ++o) {
      const int j = c[a] + o;
      if (j < 0 || j >= m_dims[a]) {
        gap[a][o + 1] = inf;
        continue;
      }
      const double lo = m_lo[a] + j * m_s - m_pad, hi = m_lo[a] + (j + 1) * m_s + m_pad;
      gap[a][o + 1] = std::max({lo - x[a], 0.0, x[a] - hi});
    }
  }
  struct Found {
    std::uint32_t tri;
    double dist;
  };
  thread_local std::vector<Found> found;
  found.clear();
  double best = inf, bound_sq = inf;
  const auto visit_cell = [&](int ox, int oy, int oz) {
    const double gx = gap[0][ox + 1], gy = gap[1][oy + 1], gz = gap[2][oz + 1];
    if (!(gx < inf && gy < inf && gz < inf)) return;
    if ((gx * gx + gy * gy + gz * gz) * (1 - 1e-12) > bound_sq) return;
    const std::size_t cell =
        (static_cast<std::size_t>(c[2] + oz) * static_cast<std::size_t>(m_dims[1]) +
         static_cast<std::size_t>(c[1] + oy)) *
            static_cast<std::size_t>(m_dims[0]) +
        static_cast<std::size_t>(c[0] + ox);
    for (std::uint32_t e = m_start[cell]; e < m_start[cell + 1]; ++e) {
      const std::uint32_t t = m_entries[e];
      const double* b = m_box[t].data();
      double g = 0;
      for (int i = 0; i < 3; ++i) {
        const double d = std::max({b[i] - x[i], 0.0, x[i] - b[i + 3]});
        g += d * d;
      }
      if (g * (1 - 1e-12) > bound_sq) continue;
      const double dist = distance(t, m_tri[t]);
      if (dist <= best + slack) found.push_back({t, dist});
      if (dist < best) {
        best = dist;
        const double r = best + slack + margin;
        bound_sq = r * r;
      }
    }
  };
  // The previous query's nearest triangle on this thread first (queries come in grid order, so
  // it is usually near): a tight bound before the scan. It is a real triangle, so ranking it
  // changes nothing but the pruning (duplicates are removed at the end).
  thread_local std::uint32_t seed = 0;
  if (seed < m_tri.size()) {
    const double dist = distance(seed, m_tri[seed]);
    found.push_back({seed, dist});
    best = dist;
    const double r = best + slack + margin;
    bound_sq = r * r;
  }
  visit_cell(0, 0, 0);  // x's own cell first: a tight bound early
  // Then the neighbours, only along axes whose neighbouring slab lies within the bound (it only
  // shrinks, so this filter, taken now, stays conservative); usually none.
  int lo_o[3], hi_o[3];
  for (int a = 0; a < 3; ++a) {
    lo_o[a] = gap[a][0] * gap[a][0] * (1 - 1e-12) <= bound_sq ? -1 : 0;
    hi_o[a] = gap[a][2] * gap[a][2] * (1 - 1e-12) <= bound_sq ? 1 : 0;
  }
  for (int oz = lo_o[2]; oz <= hi_o[2]; ++oz)
    for (int oy = lo_o[1]; oy <= hi_o[1]; ++oy)
      for (int ox = lo_o[0]; ox <= hi_o[0]; ++ox)
        if (ox != 0 || oy != 0 || oz != 0) visit_cell(ox, oy, oz);
  if (!(best < inf)) return false;
  // Every cell outside the block is at least `outside` from x (along one axis).
  double outside = inf;
  for (int a = 0; a < 3; ++a) {  // the padded faces of the cells next to the block
    if (c[a] - 1 > 0) outside = std::min(outside, x[a] - (m_lo[a] + (c[a] - 1) * m_s + m_pad));
    if (c[a] + 1 < m_dims[a] - 1)
      outside = std::min(outside, (m_lo[a] + (c[a] + 2) * m_s - m_pad) - x[a]);
  }
  const double b = best + slack + margin;
  if (!(std::max(outside, 0.0) * (1 - 1e-12) > b)) return false;
  for (const Found& f : found)
    if (f.dist <= best + slack) out.push_back(f.tri);
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  for (const Found& f : found)
    if (f.dist == best) seed = f.tri;
  return true;
}

}  // namespace vox::detail
