// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// \file Sweeps on a cluster (docs/cluster.md): the cost weights of balanced shards and the
/// Slurm job of `vox run CONFIG --slurm DIR` / `vox conjecture CONFIG --slurm DIR`.
///
/// DIR gets: array.sbatch (one array task per shard, each running `vox ... --shard
/// $SLURM_ARRAY_TASK_ID/N` into OUT/shard-I-of-N/; --requeue, SIGTERM before the time limit,
/// logs appended, so a preempted or requeued task resumes), merge.sbatch (the merge of the
/// shard folders into OUT), submit.sh (sbatch --parsable the array, then the merge with
/// --dependency=afterok:ARRAY; prints both job ids) and README.md.

#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

#include "config.hpp"

namespace vox::harness {

/// The cost weight of each cell of a sweep for balanced shards (balanced_shards): its
/// resolution^3 (64^3, the loader's default, for a cell without a resolution axis).
std::vector<double> cell_weights(const std::vector<Cell>& cells);

/// Estimated peak bytes of one cell of `config` at its largest resolution (64 without a
/// resolution axis): vox::estimate_memory of that grid (dense storage, the config's padding).
std::size_t experiment_peak_bytes(const Config& config, const std::vector<Cell>& cells);

/// What the job runs.
struct SlurmSweep {
  std::string kind;             ///< "run" | "conjecture"
  std::string name;             ///< the sweep's name (job names vox-NAME, vox-NAME-merge)
  std::filesystem::path vox;    ///< absolute path of the vox program
  std::string config;           ///< absolute config file, or a canonical name of `vox run`
  std::filesystem::path out;    ///< absolute sweep folder (shards in OUT/shard-I-of-N/)
  std::vector<double> weights;  ///< per item (cell_weights / shape_weights)
  std::size_t peak_bytes = 0;   ///< estimated memory of the largest item
  std::string weight_rule;      ///< e.g. "resolution^3" (the comment lines)
};

/// The job's settings (options of --slurm; empty strings: derived).
struct SlurmOptions {
  int shards = 4;
  int cpus_per_task = 1;
  std::string mem;   ///< sbatch --mem (e.g. 2G); "": 2 x peak_bytes + 256 MiB, in MiB
  std::string time;  ///< sbatch --time (e.g. 2:00:00); "": from the heaviest shard's weight
  std::string partition, account;
  std::vector<std::string> extra;  ///< more #SBATCH lines, e.g. "--qos=long"
};

/// The derived --mem and --time and the shard balance.
struct SlurmPlan {
  std::string mem, time;
  std::vector<double> totals;      ///< total weight per shard
  std::vector<std::size_t> items;  ///< items per shard
};
/// \throws InvalidInput when shards < 1, cpus_per_task < 1 or an option has a newline.
SlurmPlan plan_slurm_job(const SlurmSweep& sweep, const SlurmOptions& options);

/// Write array.sbatch, merge.sbatch, submit.sh and README.md into `dir` (created); returns
/// the files written. \throws IoError when `dir` cannot be written.
std::vector<std::filesystem::path> write_slurm_job(const std::filesystem::path& dir,
                                                   const SlurmSweep& sweep,
                                                   const SlurmOptions& options);

/// Run `dir`/submit.sh: returns {array job id, merge job id}.
/// \throws IoError when sbatch fails or prints no job id.
std::pair<std::string, std::string> submit_slurm_job(const std::filesystem::path& dir);

}  // namespace vox::harness
