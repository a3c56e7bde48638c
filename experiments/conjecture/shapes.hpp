// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// \file Shape families of the conjecture study (docs/conjecture.md): every shape is generated
/// deterministically from (seed, family, index) and voxelized at a resolution R into a scene
/// with one 6-connected object (id 1). World space: the shape lives in the unit box
/// [−½, ½]^3, which the grid covers with R voxels per axis plus one empty voxel of padding.

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "vox/core/scene.hpp"
#include "vox/mesh/mesh.hpp"
#include "vox/mesh/primitive.hpp"
#include "vox/normals/normals.hpp"

namespace vox::conjecture {

/// Deterministic random numbers: SplitMix64 (portable: the same stream on every platform and
/// standard library, unlike std::uniform_real_distribution).
class Rng {
 public:
  explicit Rng(std::uint64_t seed) : m_state(seed) {}
  std::uint64_t next();
  double uniform();                      ///< [0, 1), 53 bits
  double uniform(double lo, double hi);  ///< [lo, hi)
  int integer(int lo, int hi);           ///< [lo, hi] inclusive
  double normal();                       ///< standard normal (Box–Muller)
  Vec3 unit_vector();                    ///< uniform on the sphere
  Eigen::Matrix3d rotation();            ///< uniform random rotation (unit quaternion)

 private:
  std::uint64_t m_state;
};

/// Mix several values into one seed (FNV-1a over the text form, then SplitMix64).
std::uint64_t mix_seed(std::uint64_t seed, const std::string& family, int index);

/// The families. Analytic primitives at random sizes and rotations; thin slabs (rotated boxes
/// of thickness 1–4 voxels) and shells (hollow rotated ellipsoids, thickness 1–4 voxels);
/// unions (2–3 primitives) and differences (a primitive minus 1–2 others); random polycubes
/// (face-connected unit cells of edge 1–4 voxels); voxelized meshes (randomly rotated).
enum class Family {
  Ball,
  Ellipsoid,
  Box,
  AaBox,  ///< axis-aligned box (no rotation): flat faces, the natural (6,26) surface
  Torus,
  Cylinder,
  Slab,
  Shell,
  Union,
  Difference,
  Polycube,
  Mesh
};
const char* to_string(Family f);
/// \throws InvalidInput naming the accepted names.
Family parse_family(const std::string& name);

/// One shape of the study: family, index in the family, resolution; for Mesh, the file.
struct ShapeSpec {
  Family family = Family::Ball;
  int index = 0;
  int resolution = 32;
  std::uint64_t seed = 1;      ///< the study's seed (mixed with family and index)
  std::filesystem::path mesh;  ///< Mesh family only
  std::string mesh_name;       ///< file name, for ids
  /// Replace the rasterized solid J by its 6-dilation J ⊕ N6 (before the component choice).
  /// Then every point of S is 6-adjacent to J ⊆ I, i.e. s6_touches_inside holds by
  /// construction; the mesh reference is not used (the solid no longer matches).
  bool dilate6 = false;
  /// Stable id, e.g. "ball-0007-r32", "mesh-bunny-0001-r48", "ball-d6-0007-r32" (dilated).
  std::string id() const;
};

/// A generated shape: the scene (ids only; classify it) and, when the shape has one exact
/// continuous solid (primitives, slabs, meshes), its geometry for the mesh reference.
struct Shape {
  ShapeSpec spec;
  Scene scene;
  std::optional<SceneGeometry> geometry;
  std::string description;         ///< parameters, one line
  std::size_t dropped_voxels = 0;  ///< voxels outside the largest 6-component (removed)
};

/// Generate a shape. Deterministic in spec (and, for meshes, the file's content). The object
/// is the largest 6-component of the rasterized solid (ties: first in linear order); the scene
/// may be empty (no voxel) for degenerate draws: check scene.objects.
/// \throws InvalidInput / IoError for an unreadable or invalid mesh.
Shape generate_shape(const ShapeSpec& spec);

/// The grid of the unit box at resolution R: dims R + 2, h = 1/R, centre of the grid at 0.
GridSpec unit_grid(int resolution);

/// Keep only the 6-component of `mask` containing `seed_voxel` (or the largest one when
/// seed_voxel is nullopt; ties: first in linear order) as object 1.
Scene single_object(const Grid3<std::uint8_t>& mask, std::optional<Coord> seed_voxel,
                    std::size_t* dropped = nullptr);

}  // namespace vox::conjecture
