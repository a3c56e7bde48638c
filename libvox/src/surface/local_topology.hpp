// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// \file Private: 3×3×3 neighbourhoods as 27-bit masks and their component counts.
/// Bit (dx+1) + 3(dy+1) + 9(dz+1) is the voxel at offset (dx,dy,dz); bit 13 is the centre and
/// is always ignored. Pure functions, thread safe, no allocation.

#include <array>
#include <cstdint>

#include "vox/core/grid.hpp"

namespace vox::detail {

using NbMask = std::uint32_t;

inline constexpr int kCentreBit = 13;

/// Bit index of offset (dx,dy,dz) ∈ {-1,0,1}^3.
constexpr int nb_bit(int dx, int dy, int dz) {
  return (dx + 1) + 3 * (dy + 1) + 9 * (dz + 1);
}

/// Fixed adjacency tables between the 27 positions (centre excluded from every entry).
struct NbTables {
  std::array<NbMask, 27> adj6{};    ///< 6-neighbours of each position inside the cube
  std::array<NbMask, 27> adj26{};   ///< 26-neighbours of each position inside the cube
  NbMask n6 = 0, n18 = 0, n26 = 0;  ///< N*6, N*18, N*26 of the centre
};
const NbTables& nb_tables();

NbMask to_mask(const std::array<bool, 27>& X);

/// Component masks of `set` under `adj` (6 or 26 table); returns the count, writes `out[0..n)`.
int nb_components(NbMask set, const std::array<NbMask, 27>& adj, std::array<NbMask, 27>& out);

/// T26(x,X): #26-components of X ∩ N*26(x).
int t26(NbMask X);
/// T6(x,X): #6-components of X ∩ N*18(x) that contain a 6-neighbour of x.
int t6(NbMask X);
/// Bertrand's topological number for α ∈ {6, 26}; throws InvalidInput for 18.
int topological_number(NbMask X, Connectivity alpha);
/// κ = 26: T26(x,X) = 1 and T6(x,X̄) = 1; κ = 6: T6(x,X) = 1 and T26(x,X̄) = 1.
bool is_simple(NbMask X, Connectivity kappa);
/// Morgenthaler–Rosenfeld simple surface point, m ∈ {26, 6}, n the other one.
bool is_mr_surface_point(NbMask S, Connectivity m);

/// Malandain–Bertrand–Ayache classes, in this fixed order.
enum class MbaClass : std::uint8_t {
  Interior,
  Isolated,
  Border,
  Curve,
  CurvesJunction,
  Surface,
  SurfaceCurveJunction,
  SurfacesJunction,
  SurfacesCurveJunction
};
inline constexpr int kMbaClassCount = 9;
MbaClass mba_class(int C, int Cbar);
const char* mba_class_cname(MbaClass c);

}  // namespace vox::detail
