// SPDX-License-Identifier: GPL-3.0-or-later
// CellGrid build (cell_grid.hpp): cell edge from the median triangle extent, counting sort of
// (cell, triangle) entries.
#include "exact/cell_grid.hpp"

#include "vox/core/error.hpp"

namespace vox::detail {

CellGrid::CellGrid(const std::vector<Corners>& triangles) {
  if (triangles.empty()) return;
  if (triangles.size() >= (std::size_t{1} << 28))
    throw InvalidInput("cell grid: too many triangles (" + std::to_string(triangles.size()) + ")");
  const std::size_t n = triangles.size();
  m_tri = triangles;
  m_box.resize(n);
  auto& box = m_box;
  Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  std::vector<double> extent(n);
  for (std::size_t t = 0; t < n; ++t) {
    Vec3 tlo = triangles[t][0], thi = triangles[t][0];
    for (const Vec3& v : triangles[t]) {
      if (!v.allFinite())
        throw InvalidInput("cell grid: triangle " + std::to_string(t) + " is not finite");
      tlo = tlo.cwiseMin(v);
      thi = thi.cwiseMax(v);
    }
    box[t] = {tlo.x(), tlo.y(), tlo.z(), thi.x(), thi.y(), thi.z()};
    extent[t] = (thi - tlo).maxCoeff();
    lo = lo.cwiseMin(tlo);
    hi = hi.cwiseMax(thi);
  }
  const Vec3 ext = hi - lo;
  std::nth_element(extent.begin(), extent.begin() + static_cast<std::ptrdiff_t>(n / 2),
                   extent.end());
  double s = extent[n / 2];
  if (!(s > 0)) s = ext.maxCoeff() / 16;
  if (!(s > 0)) return;  // every triangle is a point: leave it to the BVH
  const double max_cells = std::max(4096.0, 8.0 * static_cast<double>(n));
  for (int iter = 0; iter < 64; ++iter) {
    double cells = 1;
    for (int a = 0; a < 3; ++a) cells *= std::floor(ext[a] / s) + 1;
    if (cells <= max_cells) break;
    s *= std::cbrt(cells / max_cells) * 1.01;
  }
  m_lo = lo;
  m_s = s;
  m_inv_s = 1.0 / s;
  std::size_t cells = 1;
  for (int a = 0; a < 3; ++a) {
    m_dims[a] = static_cast<int>(std::floor(ext[a] / s)) + 1;
    cells *= static_cast<std::size_t>(m_dims[a]);
  }
  if (!(static_cast<double>(cells) <= 2 * max_cells)) return;
  // Far above the rounding of fl(fl(v − lo)·fl(1/s)) and of lo + j·s (a few units of
  // 2^-53 × (|lo| + extent)).
  m_pad = 1e-12 * (lo.cwiseAbs().maxCoeff() + hi.cwiseAbs().maxCoeff() + ext.maxCoeff());
  // Count, then fill: triangle t in every cell of its box's index ranges.
  const auto range = [&](std::size_t t, int a) {
    return std::array<int, 2>{cell_index(box[t][a], a), cell_index(box[t][a + 3], a)};
  };
  const std::size_t cap = 32 * n;
  std::vector<std::uint32_t> count(cells + 1, 0);
  std::size_t total = 0;
  for (std::size_t t = 0; t < n; ++t) {
    const auto rx = range(t, 0), ry = range(t, 1), rz = range(t, 2);
    total += static_cast<std::size_t>(rx[1] - rx[0] + 1) *
             static_cast<std::size_t>(ry[1] - ry[0] + 1) *
             static_cast<std::size_t>(rz[1] - rz[0] + 1);
    if (total > cap) {  // a few huge triangles: the grid would not pay, leave it to the BVH
      *this = CellGrid();
      return;
    }
    for (int k = rz[0]; k <= rz[1]; ++k)
      for (int j = ry[0]; j <= ry[1]; ++j)
        for (int i = rx[0]; i <= rx[1]; ++i)
          ++count[(static_cast<std::size_t>(k) * static_cast<std::size_t>(m_dims[1]) +
                   static_cast<std::size_t>(j)) *
                      static_cast<std::size_t>(m_dims[0]) +
                  static_cast<std::size_t>(i) + 1];
  }
  for (std::size_t c = 0; c < cells; ++c) count[c + 1] += count[c];
  m_start = count;
  m_entries.resize(total);
  for (std::size_t t = 0; t < n; ++t) {
    const auto rx = range(t, 0), ry = range(t, 1), rz = range(t, 2);
    for (int k = rz[0]; k <= rz[1]; ++k)
      for (int j = ry[0]; j <= ry[1]; ++j)
        for (int i = rx[0]; i <= rx[1]; ++i)
          m_entries[count[(static_cast<std::size_t>(k) * static_cast<std::size_t>(m_dims[1]) +
                           static_cast<std::size_t>(j)) *
                              static_cast<std::size_t>(m_dims[0]) +
                          static_cast<std::size_t>(i)]++] = static_cast<std::uint32_t>(t);
  }
}

}  // namespace vox::detail
