// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// \file `vox conjecture CONFIG`: the conjecture study as a resumable, shardable sweep over
/// (shape, view) cases (docs/conjecture.md). Output folder:
///   meta.json         config text and hash, git revision, build, versions, machine, date: the
///                     same keys as `vox run` (experiments/harness/sweep_dir.hpp; cells = shapes)
///   shapes.csv        one row per shape: family, parameters, the hypotheses it satisfies and
///                     every predicate (check_list)
///   cases.csv         one row per (shape, view): points tested, per disagreement kind its
///                     count, its opportunities, how many of its points each exact reference
///                     calls visible and its first point; errors of 6 and 26 against the
///                     references
///   disagreements.csv one row per through_inside or blocked26 point (the rare kinds), any shape
///   witnesses.csv     one row per saved counterexample (per hypothesis and kind, the first
///                     ones, shrunk); witnesses/<id>/ holds scene.vol, witness.json, ray.png,
///                     rays6.ply, rays26.ply
///   summary.md        the tables per hypothesis and kind, from the CSV files only

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "shapes.hpp"
#include "study.hpp"

namespace vox::conjecture {

struct FamilySpec {
  Family family = Family::Ball;
  int count = 0;                              ///< shapes (Mesh: random poses per file)
  std::vector<int> resolutions;               ///< empty: the config's default
  std::vector<std::filesystem::path> meshes;  ///< Mesh: the files found
  bool dilate6 = false;                       ///< shapes are 6-dilated (ShapeSpec::dilate6)
  /// Slab, Shell, Occluder: thicknesses in voxels (key `thickness`: a list or {from, to,
  /// step}); empty: drawn per shape in [1, 4).
  std::vector<double> thickness;
  /// Slab, Shell, Occluder: unit normals (key `normals`, normalised on load); empty: random.
  std::vector<Vec3> normals;
  OccluderKind occluder = OccluderKind::Slab;  ///< Occluder: key `occluder`
  FarKind far = FarKind::Ball;                 ///< Occluder: key `far`
  bool aligned = false;                        ///< Occluder: key `aligned` (ShapeSpec::aligned)
};

struct StudyConfig {
  std::string name = "conjecture";
  std::string description;
  std::string source;  ///< file path
  std::string text;    ///< as read (hashed into meta.json)
  std::uint64_t seed = 1;
  std::vector<int> resolutions{16, 24, 32};
  int ortho_views = 4, persp_views = 4;
  double persp_min = 1.2, persp_max = 3.0;  ///< centre distance from the grid centre (world)
  NormalSpec normals{};
  Criterion criterion{};
  std::size_t budget_cases = 0;  ///< 0: every shape
  double budget_seconds = 0;     ///< 0: no time limit
  bool mesh_reference = true;
  int mesh_detail = 4;
  int witnesses_per_kind = 2;    ///< witnesses per (hypothesis, kind) (key witnesses.per_kind)
  double shrink_seconds = 10.0;  ///< time cap per witness (a safety net: max_trials binds first)
  int shrink_trials = 2000;      ///< trial cap per witness (deterministic)
  bool witnesses_all_classes = false;  ///< witnesses for every hypothesis, not only the claimed
  std::vector<FamilySpec> families;
  std::vector<std::string> notes;  ///< e.g. a mesh folder that does not exist
};

/// \throws InvalidInput "<file>:<line>: <key>: <problem>".
StudyConfig parse_study_config(const std::string& text, const std::string& filename,
                               const std::filesystem::path& base_dir);
StudyConfig load_study_config(const std::filesystem::path& path);

/// The ordered shape list (families interleaved, every resolution of a shape in a row) cut
/// at the case budget: the same list for every shard.
std::vector<ShapeSpec> shape_list(const StudyConfig& config);
/// The cost weight of each shape for balanced shards (harness::balanced_shards): a measured
/// cost model, (resolution^3 + 8192) x a factor of the family (curved primitives with a mesh
/// reference cost up to 10x a 6-dilated shape; every shape of a study has the same views).
/// `--shard I/N` runs the I-th of N balanced shards of these weights.
std::vector<double> shape_weights(const std::vector<ShapeSpec>& shapes);
/// The views of a shape (deterministic in the seed and the shape's id): ortho first.
std::vector<Camera> shape_views(const StudyConfig& config, const ShapeSpec& shape);

/// What the caller adds to a witness folder (the CLI writes rays6.ply / rays26.ply through the
/// `vox visible` code path). Called after scene.vol and witness.json exist.
struct WitnessFiles {
  std::filesystem::path dir;
  std::string camera;  ///< `vox visible` option syntax
  Coord point;
  PointState state6 = PointState::BackFacing, state26 = PointState::BackFacing;
};
using WitnessHook = std::function<void(const WitnessFiles&)>;

struct StudyOptions {
  std::filesystem::path out;
  int shard_index = 0, shard_count = 1;
  bool force = false;
  bool progress = true;
  WitnessHook witness_hook;
};

struct StudyReport {
  std::size_t shapes = 0, computed = 0, skipped = 0, cases = 0;
  std::size_t witnesses = 0;
  bool stopped_by_time = false;
  double seconds = 0;
  std::vector<std::string> notes;
};

StudyReport run_study(const StudyConfig& config, const StudyOptions& options);

/// Join shard folders into `out` (CSV rows in shape order), then run the witness pass and
/// write the summary (the same files an unsharded run writes).
/// \throws InvalidInput when the shards come from different configs or miss shapes.
void merge_study(const StudyConfig& config, const std::filesystem::path& out,
                 const std::vector<std::filesystem::path>& shards, const WitnessHook& hook = {});

/// summary.md from the CSV files of a finished folder.
std::string study_summary(const StudyConfig& config, const std::filesystem::path& dir);

}  // namespace vox::conjecture
