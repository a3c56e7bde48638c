// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// \file The sweep folder shared by `vox run` (runner.hpp) and `vox conjecture`
/// (conjecture/sweep.hpp): which items a shard owns, meta.json (one writer, the same keys for
/// both), whether results already in the folder may be resumed, and the checks and copies of a
/// merge of shard folders.
///
/// meta.json keys: name, kind ("experiment" or "conjecture"), description, config_source,
/// config_hash (FNV-1a 64 of the config text), cells (the sweep's items: experiment cells, or
/// the conjecture's shapes), shard ("I/N", only in a shard folder; with shard_weight and
/// shard_weights, the balance of balanced_shards), git_revision, build
/// (build_stamp), versions (libraries at configure time), machine, config (the text), date.

#include <cstddef>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace vox::harness {

/// Shard I of N: the I-th of N balanced shards (balanced_shards: similar total weight, not
/// equal counts). {0, 1} is the whole sweep.
struct Shard {
  int index = 0, count = 1;
  bool sharded() const { return count > 1; }
  /// The items of this shard, in increasing index, among the items of `weights` (weights[i]:
  /// the cost of item i): those balanced_shards(weights, count) gives to `index`.
  std::vector<std::size_t> items(const std::vector<double>& weights) const;
  /// "I/N" (as meta.json records it), "" for the whole sweep.
  std::string label() const;
  /// "shard-I-of-N" (the default subfolder of a shard), "" for the whole sweep.
  std::string folder() const;
  /// What `--shard` accepts (the error text of a bad value).
  static constexpr const char* kSyntax = "expected I/N with 0 <= I < N (e.g. 0/4)";
  /// The shard of `--shard I/N` ("0/4": decimal digits only, 0 <= I < N), empty when `text` is
  /// not one: the one parser of the option of `vox run` and `vox conjecture`.
  static std::optional<Shard> parse(const std::string& text);
  /// \throws InvalidInput "--shard I/N: expected I/N with 0 <= I < N" unless 0 <= I < N.
  void check() const;
};

/// The shard (0 .. count-1) of every item: longest processing time first. Items in decreasing
/// weight (equal weights: lower index first) each go to the shard with the least total weight
/// so far (equal totals: the lower shard). A pure function of the weights and the count, so
/// every shard and the merge compute the same assignment; every shard gets an item when there
/// are at least `count` items. \throws InvalidInput unless count >= 1 and every weight is
/// finite and > 0.
std::vector<int> balanced_shards(const std::vector<double>& weights, int count);
/// The total weight of each of the `count` shards of balanced_shards(weights, count).
std::vector<double> shard_totals(const std::vector<double>& weights, int count);

/// What meta.json records about a sweep.
struct SweepMeta {
  std::string name;
  std::string kind;  ///< "experiment" | "conjecture"
  std::string description;
  std::string source;  ///< config_source: the config file, or "builtin:<name>"
  std::string text;    ///< the config text (hashed)
  std::size_t cells = 0;
  Shard shard;
  /// A shard's folder: the total weight of every shard (balanced_shards), recorded as
  /// shard_weight (this shard's) and shard_weights (all) in meta.json.
  std::vector<double> shard_totals;
};

/// The meta.json text of `meta` (adds git revision, build stamp, versions, machine, date).
std::string meta_json(const SweepMeta& meta);
/// Write `dir`/meta.json.
void write_meta(const std::filesystem::path& dir, const SweepMeta& meta);

/// meta.json of a folder, read back.
struct MetaRecord {
  std::optional<std::string> name, kind, config, config_source, config_hash, shard, build;
  std::optional<std::size_t> cells;
};
/// `dir`/meta.json; empty optional when the file does not exist.
std::optional<MetaRecord> read_meta(const std::filesystem::path& dir);

/// The folder's results (its meta.json) were written by this build of vox: rows of it may be
/// reused. The experiment runner needs only this (its rows are keyed by cell parameters).
bool same_build(const std::optional<MetaRecord>& previous);
/// Same build, and the same config hash and shard as `meta`: the rows, keyed by item index,
/// mean the same items.
bool same_sweep(const std::optional<MetaRecord>& previous, const SweepMeta& meta);

/// Remove the temporary files an interrupted writer left in `dir` and its subfolders (two
/// levels): `NAME.tmp-XXXXXX` (vox::AtomicFileWriter after a `kill -9`) and `NAME.tmp.PID`
/// (write_png). Returns how many. Called before a run resumes in the folder (one run per folder).
std::size_t remove_stale_temporaries(const std::filesystem::path& dir);

/// The checks of a merge: every folder has a meta.json with the config fields (IoError
/// otherwise), all come from the config of the first (or `expected_hash` when given), no shard
/// appears twice (InvalidInput). Returns the first folder's record.
MetaRecord check_shards(const std::vector<std::filesystem::path>& dirs,
                        const std::optional<std::string>& expected_hash = std::nullopt);

/// \throws InvalidInput "merge: incomplete: K of N <unit> (missing: ...)" (at most ten listed,
/// each as `describe(i)`) unless `have(i)` for every i < total.
void check_complete(std::size_t total, const std::function<bool(std::size_t)>& have,
                    const std::string& unit,
                    const std::function<std::string(std::size_t)>& describe);

/// Copy the regular files of `from`/`sub` into `to`/`sub` (overwriting), when that folder exists.
void copy_subfolder(const std::filesystem::path& from, const std::filesystem::path& to,
                    const std::string& sub);

}  // namespace vox::harness
