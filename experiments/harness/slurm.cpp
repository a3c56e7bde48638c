// SPDX-License-Identifier: GPL-3.0-or-later
#include "slurm.hpp"

#include <sys/stat.h>
#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <sstream>

#include "sweep_dir.hpp"
#include "vox/core/error.hpp"
#include "vox/core/file.hpp"
#include "vox/scene/load.hpp"

namespace vox::harness {

namespace fs = std::filesystem;

namespace {

constexpr int kDefaultResolution = 64;  // the loader's default (scene_state.cpp)
/// Seconds per unit of weight (resolution^3 of a cell or shape) in the --time estimate: a
/// deliberately generous 2 s per 100^3 voxels (about 5x a 2-core laptop on the scaling sweep).
constexpr double kSecondsPerWeight = 2e-6;

int cell_resolution(const Cell& c) {
  return c.has("resolution") ? std::stoi(c.get("resolution")) : kDefaultResolution;
}

/// Single-quoted for sh.
std::string quote(const std::string& s) {
  std::string q = "'";
  for (const char ch : s) {
    if (ch == '\'')
      q += "'\\''";
    else
      q += ch;
  }
  q += "'";
  return q;
}

std::string format_minutes(long minutes) {
  char buf[64];
  const long d = minutes / (24 * 60), h = minutes / 60 % 24, m = minutes % 60;
  if (d > 0)
    std::snprintf(buf, sizeof buf, "%ld-%02ld:%02ld:00", d, h, m);
  else
    std::snprintf(buf, sizeof buf, "%ld:%02ld:00", h, m);
  return buf;
}

std::string number(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.0f", v);
  return buf;
}

std::string mib_text(std::size_t bytes) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.1f", static_cast<double>(bytes) / (1 << 20));
  return buf;
}

void write_script(const fs::path& p, const std::string& text) {
  write_file_atomic(p, text);
  ::chmod(p.c_str(), 0755);
}

}  // namespace

std::vector<double> cell_weights(const std::vector<Cell>& cells) {
  std::vector<double> w;
  w.reserve(cells.size());
  for (const auto& c : cells) w.push_back(std::pow(static_cast<double>(cell_resolution(c)), 3));
  return w;
}

std::size_t experiment_peak_bytes(const Config& cfg, const std::vector<Cell>& cells) {
  int r = 0;
  for (const auto& c : cells) r = std::max(r, cell_resolution(c));
  if (cells.empty()) r = kDefaultResolution;
  GridSpec g;
  const int n = r + 2 * cfg.padding;
  g.dims = {n, n, n};
  return estimate_memory(g, Storage::Dense);
}

SlurmPlan plan_slurm_job(const SlurmSweep& sw, const SlurmOptions& o) {
  if (o.shards < 1) throw InvalidInput("--shards " + std::to_string(o.shards) + ": expected >= 1");
  if (o.cpus_per_task < 1)
    throw InvalidInput("--cpus-per-task " + std::to_string(o.cpus_per_task) + ": expected >= 1");
  for (const std::string* s : {&o.mem, &o.time, &o.partition, &o.account})
    if (s->find_first_of("\n\r") != std::string::npos)
      throw InvalidInput("--slurm: an option value has a line break");
  for (const auto& e : o.extra)
    if (e.find_first_of("\n\r") != std::string::npos)
      throw InvalidInput("--extra-sbatch: a line has a line break");
  SlurmPlan p;
  p.totals = shard_totals(sw.weights, o.shards);
  p.items.assign(static_cast<std::size_t>(o.shards), 0);
  for (const int s : balanced_shards(sw.weights, o.shards)) ++p.items[static_cast<std::size_t>(s)];
  if (!o.mem.empty()) {
    p.mem = o.mem;
  } else {
    // Twice the estimate of the largest grid (normals, visibility and references come on top
    // of the grid) plus the program, rounded up to 64 MiB.
    const double mib = 2.0 * static_cast<double>(sw.peak_bytes) / (1 << 20) + 256;
    p.mem = std::to_string(static_cast<long>(std::ceil(mib / 64) * 64)) + "M";
  }
  if (!o.time.empty()) {
    p.time = o.time;
  } else {
    const double heaviest =
        p.totals.empty() ? 0 : *std::max_element(p.totals.begin(), p.totals.end());
    const double seconds = 300 + heaviest * kSecondsPerWeight;
    p.time = format_minutes(std::max(10L, static_cast<long>(std::ceil(seconds / 60))));
  }
  return p;
}

std::vector<fs::path> write_slurm_job(const fs::path& dir, const SlurmSweep& sw,
                                      const SlurmOptions& o) {
  const SlurmPlan plan = plan_slurm_job(sw, o);
  std::error_code ec;
  fs::create_directories(dir / "logs", ec);
  if (ec) throw IoError(dir.string() + ": cannot create folder (" + ec.message() + ")");
  const fs::path adir = fs::absolute(dir).lexically_normal();
  const std::string n = std::to_string(o.shards);
  const std::string shard_dir = "shard-${SLURM_ARRAY_TASK_ID}-of-" + n;
  const std::string cmd = sw.kind == "run" ? "vox run" : "vox conjecture";

  // The shard balance, as comment lines.
  std::ostringstream bal;
  bal << "# Shards: the I-th of " << n << " balanced shards (`--shard I/" << n
      << "`): items weighted by " << sw.weight_rule
      << ", assigned longest first to the least loaded shard\n"
      << "# (a pure function of the config and N: every task and the merge compute the same).\n";
  std::map<double, std::size_t> classes;
  for (const double w : sw.weights) ++classes[w];
  bal << "# Item weights (" << sw.weights.size() << " items):";
  for (auto it = classes.rbegin(); it != classes.rend(); ++it)
    bal << " " << number(it->first) << " x" << it->second;
  bal << "\n";
  double lo = 0, hi = 0;
  for (std::size_t s = 0; s < plan.totals.size(); ++s) {
    bal << "#   shard " << s << ": " << plan.items[s] << " items, weight " << number(plan.totals[s])
        << "\n";
    lo = s == 0 ? plan.totals[s] : std::min(lo, plan.totals[s]);
    hi = std::max(hi, plan.totals[s]);
  }
  char ratio[64];
  std::snprintf(ratio, sizeof ratio, "%.3f", lo > 0 ? hi / lo : 0.0);
  bal << "# Balance: max/min shard weight " << ratio << "\n";

  std::ostringstream a;
  a << "#!/bin/bash\n"
    << "# Generated by `" << cmd << " " << sw.config << " --slurm " << adir.string()
    << "` (libvox): one array task per shard of the sweep " << sw.name << ".\n"
    << "# Submit with " << (adir / "submit.sh").string()
    << " (this array, then merge.sbatch after it).\n"
    << "#SBATCH --job-name=vox-" << sw.name << "\n"
    << "#SBATCH --array=0-" << (o.shards - 1) << "\n"
    << "#SBATCH --cpus-per-task=" << o.cpus_per_task << "\n"
    << "# --mem: 2 x the estimated memory of the largest grid (" << mib_text(sw.peak_bytes)
    << " MiB, vox::estimate_memory) + 256 MiB, unless --mem was given\n"
    << "#SBATCH --mem=" << plan.mem << "\n"
    << "# --time: from the heaviest shard's weight, unless --time was given\n"
    << "#SBATCH --time=" << plan.time << "\n"
    << "# Preemption and `scontrol requeue` put the task back in the queue; vox saves its\n"
    << "# finished items on SIGTERM (exit 143) and the rerun resumes from them.\n"
    << "#SBATCH --requeue\n"
    << "# SIGTERM to vox (the batch shell is replaced by it) 120 s before the time limit.\n"
    << "#SBATCH --signal=B:TERM@120\n"
    << "#SBATCH --open-mode=append\n"
    << "#SBATCH --output=" << (adir / "logs").string() << "/array-%A_%a.out\n";
  if (!o.partition.empty()) a << "#SBATCH --partition=" << o.partition << "\n";
  if (!o.account.empty()) a << "#SBATCH --account=" << o.account << "\n";
  for (const auto& e : o.extra) a << "#SBATCH " << e << "\n";
  a << bal.str() << "set -eu\n"
    << "echo \"vox: task ${SLURM_ARRAY_TASK_ID} of job ${SLURM_ARRAY_JOB_ID:-?} on "
       "$(hostname), restart ${SLURM_RESTART_COUNT:-0}\"\n"
    << "exec " << quote(sw.vox.string()) << " " << (sw.kind == "run" ? "run" : "conjecture") << " "
    << quote(sw.config) << " --shard \"${SLURM_ARRAY_TASK_ID}/" << n << "\" --out "
    << quote(sw.out.string()) << "/\"" << shard_dir << "\" --quiet"
    << (sw.kind == "run" ? " --no-plots" : "") << "\n";

  std::ostringstream dirs;
  for (int s = 0; s < o.shards; ++s)
    dirs << " \\\n    " << quote((sw.out / ("shard-" + std::to_string(s) + "-of-" + n)).string());
  std::ostringstream m;
  m << "#!/bin/bash\n"
    << "# Generated with array.sbatch: the merge of the " << n << " shard folders into "
    << sw.out.string() << ",\n"
    << "# submitted by submit.sh with --dependency=afterok:ARRAY (runs once every task is done).\n"
    << "#SBATCH --job-name=vox-" << sw.name << "-merge\n"
    << "#SBATCH --cpus-per-task=" << o.cpus_per_task << "\n"
    << "#SBATCH --mem=" << plan.mem << "\n"
    << "#SBATCH --time=" << format_minutes(sw.kind == "run" ? 30 : 120) << "\n"
    << "#SBATCH --open-mode=append\n"
    << "#SBATCH --output=" << (adir / "logs").string() << "/merge-%j.out\n";
  if (!o.partition.empty()) m << "#SBATCH --partition=" << o.partition << "\n";
  if (!o.account.empty()) m << "#SBATCH --account=" << o.account << "\n";
  for (const auto& e : o.extra) m << "#SBATCH " << e << "\n";
  m << "set -eu\n";
  if (sw.kind == "run")
    m << "exec " << quote(sw.vox.string()) << " merge " << quote(sw.out.string()) << dirs.str()
      << "\n";
  else
    m << "exec " << quote(sw.vox.string()) << " conjecture " << quote(sw.config) << " --out "
      << quote(sw.out.string()) << " --merge" << dirs.str() << "\n";

  std::ostringstream s;
  s << "#!/bin/sh\n"
    << "# Submit the shards of " << sw.name << " as a job array, then their merge after them.\n"
    << "set -eu\n"
    << "cd \"$(dirname \"$0\")\"\n"
    << "mkdir -p logs  # sbatch --output needs the folder\n"
    << "array=$(sbatch --parsable array.sbatch)\n"
    << "array=${array%%;*}\n"
    << "merge=$(sbatch --parsable --dependency=afterok:\"$array\" merge.sbatch)\n"
    << "merge=${merge%%;*}\n"
    << "echo \"array $array\"\n"
    << "echo \"merge $merge\"\n";

  std::ostringstream r;
  r << "# Slurm job of the sweep " << sw.name << "\n\n"
    << "Written by `" << cmd << " " << sw.config << " --slurm " << adir.string()
    << "`. Submit both jobs with\n\n"
    << "    sh " << (adir / "submit.sh").string() << "\n\n"
    << "- `array.sbatch`: " << n << " array tasks; task I runs `" << cmd << " ... --shard I/" << n
    << "` into `" << sw.out.string() << "/shard-I-of-" << n << "/` (" << plan.mem << ", "
    << plan.time << ", " << o.cpus_per_task
    << " CPU per task; the comment lines give the shard balance).\n"
    << "- `merge.sbatch`: joins the shard folders into `" << sw.out.string()
    << "/` once every task succeeded (`--dependency=afterok`).\n"
    << "- `logs/`: the tasks' output (appended across requeues).\n\n"
    << "A preempted or requeued task (`scontrol requeue JOBID_I`) resumes from its shard "
       "folder. A task that failed or ran out of time: `sbatch --array=I array.sbatch`, then "
       "the merge again (`sbatch merge.sbatch`). Without Slurm, the same shards: `for i in "
       "$(seq 0 "
    << (o.shards - 1) << "); do SLURM_ARRAY_TASK_ID=$i bash array.sbatch; done && bash "
    << "merge.sbatch`. See docs/cluster.md.\n";

  std::vector<fs::path> files = {dir / "array.sbatch", dir / "merge.sbatch", dir / "submit.sh",
                                 dir / "README.md"};
  write_script(files[0], a.str());
  write_script(files[1], m.str());
  write_script(files[2], s.str());
  write_file_atomic(files[3], r.str());
  return files;
}

std::pair<std::string, std::string> submit_slurm_job(const fs::path& dir) {
  const std::string cmd = "sh " + quote((dir / "submit.sh").string());
  FILE* f = ::popen(cmd.c_str(), "r");
  if (!f) throw IoError(cmd + ": cannot run");
  std::string out;
  char buf[256];
  while (std::fgets(buf, sizeof buf, f)) out += buf;
  const int st = ::pclose(f);
  if (st != 0 || !WIFEXITED(st) || WEXITSTATUS(st) != 0)
    throw IoError((dir / "submit.sh").string() + ": sbatch failed (" + out + ")");
  std::string array, merge;
  std::istringstream in(out);
  std::string word, id;
  while (in >> word >> id) (word == "array" ? array : merge) = id;
  if (array.empty() || merge.empty())
    throw IoError((dir / "submit.sh").string() + ": no job ids in its output (" + out + ")");
  return {array, merge};
}

}  // namespace vox::harness
