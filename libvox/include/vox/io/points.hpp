// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// \file Surface points with normals and visibility as PLY (MeshLab / ParaView readable).
///
/// Stable schema (other tools read it; see docs/formats.md): one `vertex` element per surface
/// point, in linear (x-fastest) grid order, with properties
///   double x y z      world position of the voxel centre
///   int i j k         grid coordinates
///   float nx ny nz    the normal used
///   int object        object id (1..)
///   uchar state       0 back-facing, 1 occluded by an inside point, 2 occluded by a surface
///                     point, 3 visible
///   int bi bj bk      blocker voxel, −1 −1 −1 when none
///   int steps         ray voxels examined
///   uchar exact       optional, last: 1 if the point is visible in the exact reference
///                     (`vox visible --reference mesh|cubes`)
/// plus header comments `comment vox <key> <value>` recording the camera, criterion, rays,
/// normals estimator and grid (dims, origin, voxel size).

#include <cstdint>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "vox/core/file.hpp"
#include "vox/surface/surface.hpp"
#include "vox/visibility/visibility.hpp"

namespace vox {

struct PointsPly {
  GridSpec spec;
  SurfacePoints points;
  std::vector<Vec3> normals;
  std::vector<PointVisibility> visibility;
  /// Optional exact-reference flag per point (1: visible in the exact reference). Empty: the
  /// property is not written (the default `vox visible` output is unchanged).
  std::vector<std::uint8_t> exact;
  std::vector<std::pair<std::string, std::string>> comments;  ///< written as "comment vox k v"
};

/// Write atomically (temporary file, then rename). binary = binary_little_endian 1.0.
void write_points_ply(const std::filesystem::path& path, const PointsPly& data, bool binary);

/// Read a file written by write_points_ply (ASCII or binary). \throws IoError.
PointsPly read_points_ply(const std::filesystem::path& path);

}  // namespace vox
