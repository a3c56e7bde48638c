// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// \file Experiment configs (YAML) and their expansion into a sweep of cells (DESIGN.md,
/// Experiments). Every key is documented in experiments/README.md. Bad configs throw
/// vox::InvalidInput "<file>:<line>: <key>: <problem>".

#include <Eigen/Core>

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "vox/core/grid.hpp"

namespace vox::harness {

/// One solid of a scene: a mesh file with a transform, or an analytic primitive.
struct SolidSpec {
  enum class Kind { Mesh, Ball, Box, Ellipsoid, Torus, Cylinder };
  Kind kind = Kind::Mesh;
  std::string name;
  std::filesystem::path path;  ///< Mesh: resolved file
  Vec3 scale = Vec3::Ones();   ///< Mesh only
  int decimate = 0;            ///< Mesh only: quadric decimation to this many faces first (0: none)
  int subdivide = 0;           ///< Mesh only: Loop subdivision steps after decimation (0: none)
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Vec3 translate = Vec3::Zero();
  Vec3 centre = Vec3::Zero();  ///< primitives
  Vec3 size = Vec3::Ones();    ///< primitive parameters as in vox::Primitive::size
};

/// One scene value of the sweep.
struct SceneSpec {
  std::string name;
  std::string builtin;           ///< "paper:two-spheres" | "paper:two-cuboids" | ""
  std::filesystem::path volume;  ///< a .vol file, or empty
  std::vector<SolidSpec> solids;
  bool allow_open = false;                ///< open / non-manifold meshes (the scene layer's policy)
  bool allow_self_intersections = false;  ///< self-intersecting meshes
  int default_resolution = 64;
  bool has_geometry() const { return volume.empty(); }
};

/// One camera value of the sweep. `label` is its value in cells.csv.
struct CameraSpec {
  std::string label;  ///< e.g. "ortho:0,0,-1", "persp:0.5,0.5,3"
  std::string name;   ///< short caption (config `name`, default: the label)
  bool perspective = false;
  Vec3 vec = Vec3::Zero();      ///< ortho: viewing direction d; persp: centre of projection
  std::optional<Vec3> look_at;  ///< persp; default: the grid centre
  Vec3 up = Vec3::Zero();       ///< zero: automatic
  double fov = 40.0;
  /// > 0: a random perspective camera: centre = grid centre + distance · (half-diagonal of the
  /// grid's world box) · vec, looking at the grid centre.
  double distance = 0.0;
};

/// A panel of cell images (the paper's Fig. 6 / Fig. 7 layouts).
struct PanelSpec {
  std::string name;  ///< output images/<name>.png
  std::string title;
  std::string rows, cols;  ///< axis names ("" : one row / one column)
  std::vector<std::pair<std::string, std::string>> where;  ///< axis = value filters
  bool exact_row = false;  ///< add a first row with the exact depth image per column
  bool has_crop = false;
  double crop[4] = {0, 0, 1, 1};  ///< x, y, w, h as fractions of the cell image
  int magnify = 4;
};

struct ImageSpec {
  bool cells = true;    ///< PNG of the splatted visible points per cell
  bool exact = false;   ///< also the exact depth image per cell camera
  bool errors = false;  ///< also the error overlay per cell
  double pixels_per_voxel = 3.0;
  double splat_px = 0.0;  ///< 0: = pixels_per_voxel
  std::vector<PanelSpec> panels;
};

/// Config key `ray_pairs` (experiments/README.md, ray_pairs.hpp): a point-by-point comparison of
/// two ray models on the cells that differ only in `rays`.
struct RayPairsSpec {
  bool enabled = false;
  std::string first = "26", second = "6";  ///< canonical `rays` values, both on the rays axis
  std::string panel = "ray_pairs";         ///< images/<panel>.png
  int magnify = 3;                         ///< of the panel's crops around the marked points
};

/// A sweep axis: name (a cells.csv column) and its values in canonical text form.
struct Axis {
  std::string name;
  std::vector<std::string> values;
  int line = 0;  ///< 1-based line of the config key (0: default)
};

struct Config {
  std::string name;
  std::string description;
  std::string source;  ///< the file, or "builtin:<name>"
  std::string text;    ///< config text as read
  std::filesystem::path base_dir;
  std::vector<SceneSpec> scenes;              ///< values of the `scene` axis (by name)
  std::vector<CameraSpec> cameras;            ///< values of the `camera` axis (by label)
  std::vector<Axis> axes;                     ///< in sweep order (last varies fastest)
  std::vector<std::vector<std::string>> zip;  ///< zipped axis groups
  bool has_cameras = false;                   ///< false: the normals experiment (no visibility)
  int padding = 1;
  int coverage_refine = 2;  ///< coverage image = depth image refined k×k
  double metrics_pixels_per_voxel = 1.0;
  int mesh_detail = 6;  ///< MeshReferenceOptions::primitive_detail
  ImageSpec images;
  RayPairsSpec ray_pairs;
  std::vector<std::string> notes;  ///< e.g. skipped optional meshes

  const Axis* axis(const std::string& name) const;
  const SceneSpec& scene(const std::string& name) const;
  const CameraSpec& camera(const std::string& label) const;
};

struct ParseOptions {
  /// Check that files exist (off for `vox merge`, which only needs the outputs' layout).
  bool check_files = true;
};

/// Parse a config. `filename` is used in messages; relative paths resolve against base_dir,
/// `repo:` paths against the repository root (VOX_SOURCE_DIR).
Config parse_config(const std::string& text, const std::string& filename,
                    const std::filesystem::path& base_dir, const ParseOptions& options = {});

/// Load by path (an existing file) or by name: experiments/configs/<name>.yaml under the
/// current directory, then under the source tree, then the copy embedded in the binary.
Config load_config(const std::string& name_or_path, const ParseOptions& options = {});

/// Names of the embedded canonical configs, and their text (empty when unknown).
std::vector<std::string> embedded_config_names();
std::string embedded_config(const std::string& name);

/// One cell of the sweep: its index in sweep order and its parameter values (axis order).
struct Cell {
  std::size_t index = 0;
  std::vector<std::pair<std::string, std::string>> params;
  /// FNV-1a 64 (hex) of the parameters and of cell_inputs(): stable across runs and shards,
  /// and different as soon as anything the cell's row depends on changes (resume reuses a row
  /// of cells.csv only under the same key; the cell's images are named by it).
  std::string key;
  std::string label;  ///< "scene=... camera=..." of the parameters that vary (progress lines)
  const std::string& get(const std::string& axis) const;
  bool has(const std::string& axis) const;
};

/// Cartesian product of the axes, zipped groups paired element-wise.
std::vector<Cell> expand(const Config& config);

/// The canonical text of what `cell` reads of the config besides its parameters: its scene's
/// full definition (built-in name; volume or mesh files by name, size and content hash, not by
/// folder; every solid's transform and sizes; the mesh policy), grid.padding and, with cameras,
/// the camera's full definition, the metrics and images settings and the ray-pair models of a
/// ray-pair cell. Settings that only shape summary.md or the panels are not in it.
std::string cell_inputs(const Config& config, const Cell& cell);

std::uint64_t fnv1a64(const std::string& text);
/// FNV-1a 64 of a file's bytes. \throws IoError when it cannot be read.
std::uint64_t fnv1a64_file(const std::filesystem::path& path);
std::string hex64(std::uint64_t v);

// Config key ray_pairs: which cells are pair cells (here, not in ray_pairs.cpp, because the
// resume key of a cell depends on it and the config library stands alone, e.g. for the fuzzer).
/// Axes that change neither the discrete decisions nor the exact flags.
bool is_free_axis(const std::string& axis);
/// Value of axis `axis` in the cell the pair is computed in (the first value of the free axes).
bool is_pair_value(const Config& cfg, const std::string& axis, const std::string& value);
/// ray_pairs is on and `cell` is its pair's pair cell.
bool is_ray_pair_cell(const Config& cfg, const Cell& cell);

}  // namespace vox::harness
