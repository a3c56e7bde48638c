// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// \file Index space, world space and dense voxel grids.
///
/// Conventions (DESIGN.md, Definitions): voxel (i,j,k) has its centre at grid point (i,j,k);
/// `GridSpec` owns the index <-> world conversion world = origin + h * (i,j,k). Linear
/// storage is x-fastest: index = i + nx * (j + ny * k).

#include <Eigen/Core>

#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <vector>

#include "vox/core/error.hpp"

namespace vox {

using Vec3 = Eigen::Vector3d;

/// A voxel in index space.
struct Coord {
  int i = 0, j = 0, k = 0;
  constexpr int operator[](int a) const { return a == 0 ? i : (a == 1 ? j : k); }
  constexpr int& operator[](int a) { return a == 0 ? i : (a == 1 ? j : k); }
  friend constexpr Coord operator+(Coord a, Coord b) { return {a.i + b.i, a.j + b.j, a.k + b.k}; }
  friend constexpr Coord operator-(Coord a, Coord b) { return {a.i - b.i, a.j - b.j, a.k - b.k}; }
  friend constexpr bool operator==(Coord a, Coord b) = default;
  friend constexpr auto operator<=>(Coord a, Coord b) {
    if (a.k != b.k) return a.k <=> b.k;
    if (a.j != b.j) return a.j <=> b.j;
    return a.i <=> b.i;
  }
  Vec3 vec() const { return Vec3(i, j, k); }
};

enum class Connectivity : int { Six = 6, Eighteen = 18, TwentySix = 26 };

/// Offsets of the 6, 18 and 26 neighbours (N*_6 ⊂ N*_18 ⊂ N*_26: the first 6 entries of
/// `kOffsets26` are the 6-neighbours, the first 18 the 18-neighbours).
extern const std::array<Coord, 26> kOffsets26;
inline constexpr int neighbour_count(Connectivity c) {
  return static_cast<int>(c);
}

/// True iff a and b are distinct and α-adjacent (α = 6: differ by 1 in one coordinate;
/// 18: at most two coordinates differ by 1; 26: all coordinates differ by at most 1).
bool adjacent(Coord a, Coord b, Connectivity alpha);

/// Grid geometry: dims (voxels per axis), world position of voxel (0,0,0), voxel size h.
struct GridSpec {
  std::array<int, 3> dims{0, 0, 0};
  Vec3 origin = Vec3::Zero();
  double h = 1.0;

  std::size_t size() const {
    return static_cast<std::size_t>(dims[0]) * dims[1] * static_cast<std::size_t>(dims[2]);
  }
  bool contains(Coord c) const {
    return c.i >= 0 && c.j >= 0 && c.k >= 0 && c.i < dims[0] && c.j < dims[1] && c.k < dims[2];
  }
  std::size_t linear(Coord c) const {
    return static_cast<std::size_t>(c.i) +
           static_cast<std::size_t>(dims[0]) *
               (static_cast<std::size_t>(c.j) + static_cast<std::size_t>(dims[1]) * c.k);
  }
  Coord coord(std::size_t idx) const {
    const std::size_t nx = dims[0], ny = dims[1];
    return {static_cast<int>(idx % nx), static_cast<int>((idx / nx) % ny),
            static_cast<int>(idx / (nx * ny))};
  }
  /// World position of a voxel centre.
  Vec3 world(Coord c) const { return origin + h * c.vec(); }
  /// World position of a continuous index-space point.
  Vec3 world(const Vec3& p_is) const { return origin + h * p_is; }
  /// Continuous index-space coordinates of a world point.
  Vec3 index(const Vec3& p_ws) const { return (p_ws - origin) / h; }
  bool operator==(const GridSpec&) const = default;
};

/// Dense grid of T over a GridSpec (x-fastest). Out-of-grid reads through `get` return
/// `outside` (the grid is embedded in Z^3, everything beyond it is empty).
template <class T>
class Grid3 {
 public:
  Grid3() = default;
  explicit Grid3(const GridSpec& spec, T fill = T{}) : m_spec(spec), m_data(spec.size(), fill) {}

  const GridSpec& spec() const { return m_spec; }
  std::size_t size() const { return m_data.size(); }
  T& operator[](std::size_t idx) { return m_data[idx]; }
  const T& operator[](std::size_t idx) const { return m_data[idx]; }
  T& at(Coord c) { return m_data[m_spec.linear(c)]; }
  const T& at(Coord c) const { return m_data[m_spec.linear(c)]; }
  T get(Coord c, T outside = T{}) const { return m_spec.contains(c) ? at(c) : outside; }
  std::vector<T>& data() { return m_data; }
  const std::vector<T>& data() const { return m_data; }
  bool operator==(const Grid3&) const = default;

 private:
  GridSpec m_spec;
  std::vector<T> m_data;
};

using ObjectId = std::uint16_t;  ///< 0 = empty; objects are 1..K.
using IdGrid = Grid3<ObjectId>;

}  // namespace vox
