// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// \file Private: the reference mesh voxelizers of stabbing.cpp, on a mesh already mapped to
/// index space (see voxelize_mesh). No CGAL in this header.

#include <cstdint>

#include "vox/core/grid.hpp"
#include "vox/mesh/mesh.hpp"

namespace vox::detail {

/// AABB column stabbing (VoxelizeMethod::Stabbing).
Grid3<std::uint8_t> stab_mesh(const TriangleMesh& mesh_is, const GridSpec& spec);
/// Side_of_triangle_mesh per voxel centre (VoxelizeMethod::PerVoxel).
Grid3<std::uint8_t> per_voxel_mesh(const TriangleMesh& mesh_is, const GridSpec& spec);

}  // namespace vox::detail
