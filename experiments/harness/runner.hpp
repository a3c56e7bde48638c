// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// \file The experiment runner behind `vox run` and `vox merge` (DESIGN.md, Experiments).
///
/// Output folder layout (unsharded run, or a merge):
///   cells.csv   one row per cell in sweep order: cell, cell_key, one column per axis, derived
///               scene columns, metrics, timings (columns named time_*)
///   summary.md  markdown tables made from the rows
///   meta.json   config text and hash, git revision, library versions, machine, date
///   images/     <cell_key>.png per cell (splatted visible points), panels <panel>.png
///   *.png       plots by experiments/plot.py (from cells.csv only), when matplotlib exists
/// A shard (`--shard I/N`) writes cells.csv (its cells only), meta.json and images/<key>.png;
/// `merge` joins shards into exactly what an unsharded run writes. The folder itself (shards,
/// meta.json, resume, merge checks) is sweep_dir.hpp, shared with the conjecture study.

#include <filesystem>
#include <string>
#include <vector>

#include "config.hpp"
#include "table.hpp"  // Table, read_csv, to_csv (cells.csv)

namespace vox::harness {

struct RunOptions {
  std::filesystem::path out;  ///< output folder
  int shard_index = 0, shard_count = 1;
  bool force = false;    ///< recompute finished cells
  bool plots = true;     ///< run experiments/plot.py when python3 + matplotlib exist
  bool progress = true;  ///< progress on stderr
};

struct RunReport {
  std::size_t cells = 0;  ///< cells of this run (shard)
  std::size_t computed = 0;
  std::size_t skipped = 0;  ///< already finished (resume)
  double seconds = 0;
  std::vector<std::string> notes;
};

/// Run the cells of `config` (this shard's) into options.out.
/// \throws vox::Error naming the cell that failed; finished cells stay on disk.
RunReport run_experiment(const Config& config, const RunOptions& options);

/// Join shard folders into `out`. \throws InvalidInput when the shards come from different
/// configs or do not cover every cell.
void merge_shards(const std::filesystem::path& out, const std::vector<std::filesystem::path>& dirs,
                  bool plots = true);

}  // namespace vox::harness
