// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// \file The sweep folder shared by `vox run` (runner.hpp) and `vox conjecture`
/// (conjecture/sweep.hpp): which items a shard owns, meta.json (one writer, the same keys for
/// both), whether results already in the folder may be resumed, and the checks and copies of a
/// merge of shard folders.
///
/// meta.json keys: name, kind ("experiment" or "conjecture"), description, config_source,
/// config_hash (FNV-1a 64 of the config text), cells (the sweep's items: experiment cells, or
/// the conjecture's shapes), shard ("I/N", only in a shard folder), git_revision, build
/// (build_stamp), versions (libraries at configure time), machine, config (the text), date.

#include <cstddef>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace vox::harness {

/// Shard I of N: the items whose index % N == I. {0, 1} is the whole sweep.
struct Shard {
  int index = 0, count = 1;
  bool sharded() const { return count > 1; }
  /// Item `i` belongs to this shard.
  bool owns(std::size_t i) const {
    return static_cast<int>(i % static_cast<std::size_t>(count)) == index;
  }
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

/// What meta.json records about a sweep.
struct SweepMeta {
  std::string name;
  std::string kind;  ///< "experiment" | "conjecture"
  std::string description;
  std::string source;  ///< config_source: the config file, or "builtin:<name>"
  std::string text;    ///< the config text (hashed)
  std::size_t cells = 0;
  Shard shard;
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
