// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// \file The cube model as a polygon mesh: the boundary faces of the voxel objects, for
/// MeshLab / ParaView (OFF, OBJ + MTL, PLY with per-face colours; docs/formats.md).
///
/// A face is emitted between a voxel of object A and each 6-neighbour that is not A (empty,
/// another object, or outside the grid); it is a unit square on the half-integer plane between
/// the two voxel centres, wound counter-clockwise seen from outside A (outward normal).
/// Vertices are merged per object, so every object's boundary is a closed, consistently
/// oriented quad surface of its own (touching objects do not share vertices). Where an object's
/// voxels meet only along an edge (two diagonal voxels of a 2×2 square, the other two not in
/// the object) that edge has four faces, and where they meet only at a corner that vertex is
/// shared by two fans: the surface is then closed and oriented but not 2-manifold there.

#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "vox/core/scene.hpp"
#include "vox/mesh/mesh.hpp"

namespace vox {

struct VoxelMesh {
  std::vector<Vec3> vertices;                ///< world coordinates
  std::vector<std::array<int, 4>> quads;     ///< counter-clockwise from outside
  std::vector<ObjectId> face_object;         ///< object of the voxel that owns the face
  std::vector<std::size_t> face_voxel;       ///< linear index of that voxel
  std::vector<std::uint8_t> face_direction;  ///< 0..5: +x −x +y −y +z −z (outward)
};

/// Boundary faces of every object (or only of `only` when non-zero), in linear voxel order,
/// faces of one voxel in direction order.
VoxelMesh boundary_mesh(const Scene& scene, ObjectId only = 0);

/// Two triangles per quad (diagonal from corner 0 to corner 2), same orientation.
TriangleMesh to_triangle_mesh(const VoxelMesh& mesh);

using Rgb = std::array<std::uint8_t, 3>;

struct VoxelMeshWriteOptions {
  std::vector<Rgb> face_colours;  ///< empty: no colours; else one per quad
  std::vector<std::pair<std::string, std::string>> comments;
  bool binary = true;  ///< PLY: binary_little_endian (else ascii)
};

/// Write by extension: .off (per-face RGB after the indices), .obj (+ NAME.mtl, one material
/// per colour, `usemtl` groups), .ply (face element with uchar red green blue). Atomic.
void write_voxel_mesh(const std::filesystem::path& path, const VoxelMesh& mesh,
                      const VoxelMeshWriteOptions& options = {});

/// Fixed palettes: visibility state (0 back-facing grey, 1 occluded by inside dark blue,
/// 2 occluded by surface orange, 3 visible green) and object ids (a fixed hue sequence).
Rgb mesh_state_colour(int state);
Rgb mesh_object_colour(ObjectId id);

}  // namespace vox
