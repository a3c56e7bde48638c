// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// \file Voxelization of closed meshes and analytic primitives into 6-connected objects
/// (DESIGN.md, Definitions). The centre rule: a voxel belongs to an object iff its centre lies
/// inside or on the closed solid.

#include <Eigen/Geometry>

#include <cstdint>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "vox/core/packed.hpp"
#include "vox/core/scene.hpp"
#include "vox/mesh/mesh.hpp"
#include "vox/mesh/primitive.hpp"

namespace vox {

/// How to place a grid over world-space bounds. Exactly one of resolution / voxel_size / box
/// drives h: `resolution` = voxels along the longest axis of the bounds (default 64);
/// `voxel_size` = h; `box` = explicit world box whose longest side gets `resolution` voxels.
/// `padding` empty voxels (≥ 1) are added on every side.
struct FitOptions {
  int resolution = 64;
  double voxel_size = 0.0;                   ///< > 0 overrides resolution
  std::optional<Eigen::AlignedBox3d> box{};  ///< replaces the bounds when set
  int padding = 1;
  /// Largest grid accepted (dense id grids: 2^31 − 1; packed pipelines pass more, e.g. 2^36).
  std::size_t max_voxels = 2147483647;
};

/// Grid covering `bounds` (world). Voxel centres: origin + h·(i,j,k); the bounds' centre maps
/// to the centre of the grid. h = longest side / resolution, so along the longest axis the
/// bounds are exactly `resolution` voxel cubes [i − ½, i + ½] wide (a ball of diameter D at
/// resolution N spans N voxels); every other axis gets the fewest voxels covering the bounds.
/// The `padding` voxels on each side have their centres outside the bounds.
/// \throws InvalidInput for empty or non-finite bounds / box, zero longest side, resolution < 1,
/// voxel_size < 0 or non-finite, padding < 1, more than 65536 voxels on an axis or more than
/// options.max_voxels (default 2^31 − 1) in all.
GridSpec fit_grid(const Eigen::AlignedBox3d& bounds, const FitOptions& options = {});

enum class VoxelizeMethod {
  Fast,      ///< triangle rasterizer (default): each triangle decided once on every column of
             ///< its (y, z) box, crossings sorted per column, filled by winding; TBB over
             ///< k-slabs. The same (triangle, column) decisions as Stabbing, so the same voxels
  Stabbing,  ///< AABB tree, one plane query per k-slice, triangles binned into their (j,k)
             ///< columns, exact crossing decisions (reference)
  PerVoxel   ///< CGAL::Side_of_triangle_mesh per voxel centre (slow oracle)
};
/// "fast", "stabbing", "per-voxel" (config files and command lines).
const char* to_string(VoxelizeMethod method);
/// Inverse of to_string. \throws InvalidInput naming the valid values.
VoxelizeMethod parse_voxelize_method(const std::string& text);

/// Occupancy mask of a closed mesh (1 = centre inside or on the mesh). Nested or touching
/// shells are handled by the winding number (non-zero = inside). Degenerate columns (through
/// edges, vertices, or faces containing the column) are decided exactly.
/// The mesh is mapped to index space first (p_is = (p_ws − origin) / h, in double); both
/// methods see the same mapped mesh, so they agree voxel for voxel.
/// \pre mesh is closed (validate it first). Thread safety: pure function.
/// Cost (Fast): O(F + columns of the triangles' boxes + voxels), parallel over k-slabs.
Grid3<std::uint8_t> voxelize_mesh(const TriangleMesh& mesh, const GridSpec& spec,
                                  VoxelizeMethod method = VoxelizeMethod::Fast);

/// voxelize_mesh into a bit-packed grid (1 bit per voxel, spec.size() / 8 bytes): bit v is
/// set iff mask[v] = 1 for the same method. Fast writes the bits directly (no byte mask).
BitGrid voxelize_mesh_bits(const TriangleMesh& mesh, const GridSpec& spec,
                           VoxelizeMethod method = VoxelizeMethod::Fast);

/// How rasterize / rasterize_bits find the voxels (the same voxels either way).
struct RasterOptions {
  /// false (default): by rows. Per row (j, k) the x-interval(s) of the centres inside the
  /// primitive are found analytically in double (ball, ellipsoid, cylinder: a quadratic; box,
  /// cylinder caps, half-space: slabs; torus: bisection of the row by bounds of its implicit
  /// function), with a margin that bounds the rounding of Primitive::contains; runs certainly
  /// inside are filled whole and contains is evaluated only on the voxels within the margin of
  /// the boundary (one more on each side). O(rows + boundary voxels + filled words).
  /// true: Primitive::contains at every voxel of the primitive's index box (the reference).
  bool reference = false;
};

/// Occupancy mask of an analytic primitive by the same centre rule: voxel c is set iff
/// primitive.contains(spec.world(c)), exactly (rounding included), for every voxel within one
/// voxel of primitive.bounds() (every voxel for a half-space); parallel over k (TBB).
Grid3<std::uint8_t> rasterize(const Primitive& primitive, const GridSpec& spec,
                              const RasterOptions& options = {});
/// rasterize into a bit-packed grid (the same voxels), whole words written per run.
BitGrid rasterize_bits(const Primitive& primitive, const GridSpec& spec,
                       const RasterOptions& options = {});

enum class ComponentPolicy {
  KeepAll,      ///< every 6-component becomes its own object (default; nothing is lost)
  KeepLargest,  ///< keep the largest 6-component of each input, report the dropped voxels
  Fail          ///< an input with more than one 6-component is an error
};
/// "keep-all", "keep-largest", "fail" (config files and command lines).
const char* to_string(ComponentPolicy policy);
/// Inverse of to_string. \throws InvalidInput naming the valid values.
ComponentPolicy parse_component_policy(const std::string& text);

/// One input solid of a scene: a mesh (with a name, usually its file) or a primitive.
struct SceneInput {
  std::string name;
  std::variant<TriangleMesh, Primitive> solid;
};

struct SceneOptions {
  ComponentPolicy components = ComponentPolicy::KeepAll;
  VoxelizeMethod method = VoxelizeMethod::Fast;
};

/// What voxelization did, for the report: one entry per input.
struct InputReport {
  std::string name;
  std::size_t voxels = 0;          ///< voxels of the input before the component policy
  std::size_t components = 0;      ///< its 6-components
  std::size_t dropped_voxels = 0;  ///< removed by KeepLargest
  std::vector<ObjectId> objects;   ///< ids of the objects it became
};
struct VoxelizeReport {
  std::vector<InputReport> inputs;
  std::string summary() const;  ///< a few readable lines
};

/// The continuous solids the objects came from (world space), for `true` normals and the
/// exact references: solid_of[id] indexes `solids` (−1: none, e.g. a volume loaded from file).
struct SceneGeometry {
  std::vector<SceneInput> solids;
  std::vector<int> solid_of;  ///< indexed by ObjectId
  bool has_solid(ObjectId id) const { return id < solid_of.size() && solid_of[id] >= 0; }
  /// From voxelize_scene's inputs and report (every object of input n gets solid n).
  static SceneGeometry from(const std::vector<SceneInput>& inputs, const VoxelizeReport& report);
};

/// Voxelize several solids into one scene with distinct object ids (1, 2, ... in input order,
/// each 6-component of an input its own id under KeepAll, components in the order of
/// components6). Object names: the input's name for its first component, "name#c" for the
/// c-th (c ≥ 2). Overlap is checked on the inputs' full masks, before the component policy.
/// \throws InvalidInput when two inputs overlap (naming both and the first shared voxel
/// "(i,j,k)" in linear order), when an input yields no voxel, or (Fail policy) when an input is
/// not 6-connected; more than 65535 objects is an error.
template <class Storage>
struct Voxelized {
  Storage scene;
  VoxelizeReport report;
};
template <class Storage = Scene>
Voxelized<Storage> voxelize_scene(const std::vector<SceneInput>& inputs, const GridSpec& spec,
                                  const SceneOptions& options = {});
template <>
Voxelized<Scene> voxelize_scene<Scene>(const std::vector<SceneInput>& inputs, const GridSpec& spec,
                                       const SceneOptions& options);

/// World bounds of the inputs (union).
Eigen::AlignedBox3d bounds(const std::vector<SceneInput>& inputs);

/// voxelize_scene<PackedScene>, for large grids: the same objects (ids, names, voxels, report, errors) as
/// voxelize_scene, each stored as a row-aligned bit box over its bounding box (PackedScene)
/// instead of a dense 16-bit id grid. 6-components are found on the row runs of each input's
/// bit mask (union-find over runs; no per-voxel label grid). Peak memory: two bit grids of the
/// whole scene (the input being voxelized and the union of the earlier inputs, for the overlap
/// check) plus the objects' boxes (1 bit per box voxel) and 16 bytes per run.
template <>
Voxelized<PackedScene> voxelize_scene<PackedScene>(const std::vector<SceneInput>& inputs,
                                                   const GridSpec& spec,
                                                   const SceneOptions& options);

/// The 6-components of a bit mask as boxes, in the order of components6 (by first voxel in
/// linear order), each with its voxel count in `voxels` (ids and names left empty).
std::vector<PackedObject> components6_packed(const BitGrid& mask);

/// Dense form of a packed scene (for tests and small grids): ids[v] = the object holding v.
Scene to_scene(const PackedScene& packed);
/// Packed form of a dense scene: one bit box per object of scene.objects (ids and names kept;
/// voxels recounted from the grid). Objects with no voxel get an empty box.
PackedScene to_packed(const Scene& scene);

/// Label the 6-components of a mask: returns a grid of component numbers (0 = not in mask,
/// 1..n in order of their first voxel in linear order) and n.
std::pair<Grid3<std::uint32_t>, std::uint32_t> components6(const Grid3<std::uint8_t>& mask);

}  // namespace vox
