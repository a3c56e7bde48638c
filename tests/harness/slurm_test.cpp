// SPDX-License-Identifier: GPL-3.0-or-later
// The Slurm job of `vox run --slurm` (harness/slurm.hpp), without Slurm: the scripts are run
// by bash with fake `vox` and `sbatch` programs that record their arguments, which must be
// exactly the shard, merge and submit commands (paths with spaces and quotes survive).
// tests/cluster/cluster_test.sh runs the same scripts on a real Slurm.

#include <gtest/gtest.h>
#include <sys/stat.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "slurm.hpp"
#include "support/files.hpp"
#include "sweep_dir.hpp"
#include "vox/core/error.hpp"

namespace vox::harness {
namespace {

namespace fs = std::filesystem;
using test::slurp;
using test::TempDir;

/// An executable script at `p` that appends its arguments, one a line, then "--" to `log`.
void fake_program(const fs::path& p, const fs::path& log, const std::string& extra = "") {
  std::ofstream(p) << "#!/bin/sh\nfor a in \"$@\"; do printf '%s\\n' \"$a\"; done >> '"
                   << log.string() << "'\necho -- >> '" << log.string() << "'\n"
                   << extra;
  ::chmod(p.c_str(), 0755);
}

std::vector<std::string> lines(const fs::path& p) {
  std::vector<std::string> v;
  std::ifstream in(p);
  for (std::string l; std::getline(in, l);) v.push_back(l);
  return v;
}

SlurmSweep sweep_in(const TempDir& d) {
  SlurmSweep s;
  s.kind = "run";
  s.name = "tiny";
  s.vox = d / "bin dir" / "vox";
  s.config = (d / "it's a config.yaml").string();
  s.out = d / "out dir";
  s.weights = {8, 1, 1, 4, 4, 1, 1};  // balanced_shards: {0,0,1,1,1,0,1}, totals 10, 10
  s.peak_bytes = std::size_t{100} << 20;
  s.weight_rule = "test weights";
  return s;
}

TEST(Slurm, ScriptsRunTheShardsAndTheMergeWithTheOptions) {
  TempDir d("vox_slurm");
  fs::create_directories(d / "bin dir");
  const SlurmSweep s = sweep_in(d);
  fake_program(s.vox, d / "vox.log");
  SlurmOptions o;
  o.shards = 2;
  o.cpus_per_task = 3;
  o.partition = "short";
  o.account = "lab";
  o.extra = {"--qos=long"};
  const fs::path job = d / "job";
  write_slurm_job(job, s, o);
  const std::string a = slurp(job / "array.sbatch");
  for (const char* want :
       {"#SBATCH --array=0-1\n", "#SBATCH --cpus-per-task=3\n",
        "#SBATCH --mem=512M\n",  // 2 x 100 MiB + 256, rounded up to 64 MiB
        "#SBATCH --time=0:10:00\n", "#SBATCH --requeue\n", "#SBATCH --signal=B:TERM@120\n",
        "#SBATCH --open-mode=append\n", "#SBATCH --partition=short\n", "#SBATCH --account=lab\n",
        "#SBATCH --qos=long\n", "#   shard 0: 3 items, weight 10\n",
        "#   shard 1: 4 items, weight 10\n", "# Item weights (7 items): 8 x1 4 x2 1 x4\n",
        "# Balance: max/min shard weight 1.000\n"})
    EXPECT_NE(a.find(want), std::string::npos) << want << "\n" << a;
  // Task 1 of 2 runs the program with the shard's folder.
  ASSERT_EQ(std::system(("cd / && SLURM_ARRAY_TASK_ID=1 bash '" + (job / "array.sbatch").string() +
                         "' > /dev/null")
                            .c_str()),
            0);
  EXPECT_EQ(
      lines(d / "vox.log"),
      (std::vector<std::string>{"run", s.config, "--shard", "1/2", "--out",
                                (s.out / "shard-1-of-2").string(), "--quiet", "--no-plots", "--"}));
  fs::remove(d / "vox.log");
  ASSERT_EQ(std::system(("bash '" + (job / "merge.sbatch").string() + "'").c_str()), 0);
  EXPECT_EQ(lines(d / "vox.log"),
            (std::vector<std::string>{"merge", s.out.string(), (s.out / "shard-0-of-2").string(),
                                      (s.out / "shard-1-of-2").string(), "--"}));
  // --mem and --time given: passed through.
  o.mem = "3G";
  o.time = "1-00:00:00";
  write_slurm_job(job, s, o);
  EXPECT_NE(slurp(job / "array.sbatch").find("#SBATCH --mem=3G\n#"), std::string::npos);
  EXPECT_NE(slurp(job / "array.sbatch").find("#SBATCH --time=1-00:00:00\n"), std::string::npos);
  o.extra = {"--qos=a\n#SBATCH --x"};
  EXPECT_THROW(write_slurm_job(job, s, o), InvalidInput);
}

TEST(Slurm, SubmitRunsTheArrayThenTheMergeAfterIt) {
  TempDir d("vox_slurm");
  fs::create_directories(d / "bin dir");
  const SlurmSweep s = sweep_in(d);
  const fs::path job = d / "job";
  write_slurm_job(job, s, {});
  // A fake sbatch: --parsable prints "ID;cluster" (ids 41, then 42).
  fake_program(d / "bin dir" / "sbatch", d / "sbatch.log",
               "n=$(grep -c -- '^--$' '" + (d / "sbatch.log").string() +
                   "'); echo \"$((40 + n));cluster\"\n");
  const char* old = std::getenv("PATH");
  const std::string path = old ? std::string(old) : std::string();
  ::setenv("PATH", ((d / "bin dir").string() + ":" + path).c_str(), 1);
  const auto ids = submit_slurm_job(job);
  ::setenv("PATH", path.c_str(), 1);
  EXPECT_EQ(ids.first, "41");
  EXPECT_EQ(ids.second, "42");
  EXPECT_EQ(lines(d / "sbatch.log"),
            (std::vector<std::string>{"--parsable", "array.sbatch", "--", "--parsable",
                                      "--dependency=afterok:41", "merge.sbatch", "--"}));
  EXPECT_TRUE(fs::is_directory(job / "logs"));
}

}  // namespace
}  // namespace vox::harness
