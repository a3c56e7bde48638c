// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// \file Private: the reference mesh voxelizers of stabbing.cpp, on a mesh already mapped to
/// index space (see voxelize_mesh). No CGAL in this header.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>

#include "vox/core/grid.hpp"
#include "vox/mesh/mesh.hpp"
#include "vox/mesh/primitive.hpp"

namespace vox::detail {

/// AABB column stabbing (VoxelizeMethod::Stabbing).
Grid3<std::uint8_t> stab_mesh(const TriangleMesh& mesh_is, const GridSpec& spec);
/// Side_of_triangle_mesh per voxel centre (VoxelizeMethod::PerVoxel).
Grid3<std::uint8_t> per_voxel_mesh(const TriangleMesh& mesh_is, const GridSpec& spec);

/// The voxels rasterize() / rasterize_bits() ask contains() about: the primitive's bounds with
/// one voxel of slack on each side, clipped to the grid (the whole grid for a half-space);
/// lo > hi on some axis when none. contains() decides, the bounds only limit the work.
inline void primitive_index_box(const Primitive& primitive, const GridSpec& spec,
                                std::array<int, 3>& lo, std::array<int, 3>& hi) {
  lo = {0, 0, 0};
  hi = {spec.dims[0] - 1, spec.dims[1] - 1, spec.dims[2] - 1};
  if (primitive.kind == Primitive::Kind::HalfSpace) return;
  const Eigen::AlignedBox3d b = primitive.bounds();
  for (int a = 0; a < 3; ++a) {
    const double l = std::floor((b.min()[a] - spec.origin[a]) / spec.h) - 1.0;
    const double u = std::ceil((b.max()[a] - spec.origin[a]) / spec.h) + 1.0;
    lo[a] = static_cast<int>(std::clamp(l, 0.0, static_cast<double>(spec.dims[a])));
    hi[a] = static_cast<int>(std::clamp(u, -1.0, static_cast<double>(spec.dims[a] - 1)));
  }
}

}  // namespace vox::detail
