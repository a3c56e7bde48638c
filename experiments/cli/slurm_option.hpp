// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// \file `--slurm DIR` and its options, shared by `vox run` and `vox conjecture`: write the
/// Slurm job of a sweep (harness/slurm.hpp) instead of running it; `--submit` submits it.

#include <CLI/CLI.hpp>

#include <cstdio>
#include <filesystem>
#include <string>

#include "common.hpp"
#include "slurm.hpp"

namespace vox::cli {

struct SlurmArgs {
  std::string dir;  ///< --slurm DIR ("": run as usual)
  bool submit = false;
  harness::SlurmOptions options;
};

/// Add --slurm DIR, --submit, --shards, --cpus-per-task, --mem, --time, --partition,
/// --account and --extra-sbatch to `app`.
inline void add_slurm_options(CLI::App& app, SlurmArgs& s) {
  const std::string g = "Slurm (docs/cluster.md)";
  app.add_option("--slurm", s.dir,
                 "Write a Slurm job array (one task per shard) and its merge job into DIR "
                 "instead of running")
      ->group(g);
  app.add_flag("--submit", s.submit,
               "With --slurm: submit the jobs (DIR/submit.sh), print their ids")
      ->group(g);
  app.add_option("--shards", s.options.shards, "With --slurm: number of shards (array tasks)")
      ->check(CLI::Range(1, 100000))
      ->group(g);
  app.add_option("--cpus-per-task", s.options.cpus_per_task, "With --slurm: CPUs per task")
      ->check(CLI::Range(1, 4096))
      ->group(g);
  app.add_option("--mem", s.options.mem,
                 "With --slurm: memory per task (sbatch --mem; default: from the largest grid)")
      ->group(g);
  app.add_option("--time", s.options.time,
                 "With --slurm: time limit per task (sbatch --time; default: from the config)")
      ->group(g);
  app.add_option("--partition", s.options.partition, "With --slurm: sbatch --partition")->group(g);
  app.add_option("--account", s.options.account, "With --slurm: sbatch --account")->group(g);
  app.add_option("--extra-sbatch", s.options.extra,
                 "With --slurm: one more #SBATCH line (e.g. --qos=long); repeatable")
      ->group(g);
}

/// \throws UsageError when a Slurm option is given without --slurm, or --slurm with --shard.
inline void check_slurm_args(const CLI::App& app, const SlurmArgs& s) {
  if (s.dir.empty()) {
    for (const char* o : {"--submit", "--shards", "--cpus-per-task", "--mem", "--time",
                          "--partition", "--account", "--extra-sbatch"})
      if (app.count(o) > 0) throw UsageError(std::string(o) + ": only with --slurm DIR");
    return;
  }
  if (app.count("--shard") > 0)
    throw UsageError("--shard: not with --slurm (the job runs every shard; use --shards N)");
}

/// The absolute path of the running vox program (/proc/self/exe).
inline std::filesystem::path vox_program() {
  std::error_code ec;
  const auto p = std::filesystem::read_symlink("/proc/self/exe", ec);
  return ec ? std::filesystem::path("vox") : p;
}

/// Write the job (and submit it with --submit); prints what was written or the job ids.
inline void make_slurm_job(const SlurmArgs& s, const harness::SlurmSweep& sweep) {
  const auto files = harness::write_slurm_job(s.dir, sweep, s.options);
  const harness::SlurmPlan plan = harness::plan_slurm_job(sweep, s.options);
  std::printf("%s: %d shards (%s, %s per task) -> %s\n", sweep.name.c_str(), s.options.shards,
              plan.mem.c_str(), plan.time.c_str(), s.dir.c_str());
  if (!s.submit) {
    std::printf("submit with: sh %s\n", (std::filesystem::path(s.dir) / "submit.sh").c_str());
    return;
  }
  const auto [array, merge] = harness::submit_slurm_job(s.dir);
  std::printf("array job %s\nmerge job %s\n", array.c_str(), merge.c_str());
}

}  // namespace vox::cli
