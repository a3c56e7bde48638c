// SPDX-License-Identifier: GPL-3.0-or-later
// Resume of `vox run` and `vox conjecture` (issue 15): a cell whose inputs changed is
// recomputed (the cell key covers the scene's full definition, its files' contents and the
// grid, metrics and images settings), unchanged cells resume; a run killed at any commit
// (VOX_FAULT_RENAME=N, vox/core/file.hpp) or interrupted by SIGINT / SIGTERM resumes to
// exactly what a clean run writes (every non-time column), with no temporary file left.
// The oracle is always a fresh run of the same config into an empty folder.

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <csignal>
#include <filesystem>
#include <functional>
#include <map>
#include <string>
#include <thread>
#include <vector>

#include "runner.hpp"
#include "support/process.hpp"
#include "support/tables.hpp"

namespace vox::harness {
namespace {

using test::without_time;

namespace fs = std::filesystem;

using test::RunResult;
using test::slurp;
using test::write_bytes;

/// Every regular file below `dir` (relative name -> bytes), `skip` names left out.
std::map<std::string, std::string> files_below(const fs::path& dir,
                                               const std::vector<std::string>& skip = {}) {
  std::map<std::string, std::string> m;
  if (!fs::is_directory(dir)) return m;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (!e.is_regular_file()) continue;
    const std::string rel = e.path().lexically_relative(dir).string();
    if (std::find(skip.begin(), skip.end(), rel) == skip.end()) m[rel] = slurp(e.path());
  }
  return m;
}

/// Names of temporary files ("*.tmp-XXXXXX", "*.tmp.PID") below `dir`.
std::vector<std::string> temporaries(const fs::path& dir) {
  std::vector<std::string> v;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    const std::string n = e.path().filename().string();
    if (n.find(".tmp-") != std::string::npos || n.find(".tmp.") != std::string::npos)
      v.push_back(e.path().string());
  }
  return v;
}

void expect_same_table(const fs::path& got, const fs::path& want, const std::string& what) {
  ASSERT_TRUE(fs::is_regular_file(got)) << what << ": " << got << " missing";
  const Table a = without_time(got), b = without_time(want);
  ASSERT_EQ(a.header, b.header) << what;
  ASSERT_EQ(a.rows.size(), b.rows.size()) << what << ": " << got;
  for (std::size_t r = 0; r < a.rows.size(); ++r)
    EXPECT_EQ(a.rows[r], b.rows[r]) << what << ": " << got << " row " << r;
}

class Resume : public ::testing::Test {
 public:
  const fs::path& scratch() const { return m_dir.path(); }
  RunResult vox(const std::string& args, const std::string& env = "") {
    return test::run_shell(env + (env.empty() ? "" : " ") + VOX_CLI + " " + args, m_dir.path());
  }

 protected:
  fs::path config(const std::string& name, const std::string& text) {
    const fs::path p = m_dir / name;
    write_bytes(p, text);
    return p;
  }
  test::TempDir m_dir{"vox_resume"};
};

// --- the cell key covers every input ----------------------------------------------------------

/// A ball seen by one camera, with the mesh reference: `@R@`, `@PAD@`, `@PPV@`, `@DETAIL@`,
/// `@IPPV@` are replaced per test.
const char* kBall = R"(name: s
scene: {name: s, solids: [{ball: {radius: @R@}}, {box: {centre: [0.6, 0, -0.6], half: [0.15, 0.15, 0.15]}}]}
grid: {resolution: 16, padding: @PAD@}
normals: true
cameras: [{ortho: [0.3, 0.2, -1], name: a}]
references: mesh
metrics: {pixels_per_voxel: @PPV@, mesh_detail: @DETAIL@}
images: {pixels_per_voxel: @IPPV@}
)";

std::string ball(std::map<std::string, std::string> v) {
  const std::map<std::string, std::string> defaults = {
      {"R", "0.3"}, {"PAD", "1"}, {"PPV", "1"}, {"DETAIL", "3"}, {"IPPV", "2"}};
  for (const auto& [k, d] : defaults) v.emplace(k, d);
  std::string s = kBall;
  for (const auto& [k, x] : v)
    for (auto p = s.find("@" + k + "@"); p != std::string::npos; p = s.find("@" + k + "@"))
      s.replace(p, k.size() + 2, x);
  return s;
}

TEST_F(Resume, ChangedInputsAreRecomputedAndEqualAFreshRun) {
  const fs::path base = config("base.yaml", ball({}));
  const fs::path out = m_dir / "out";
  ASSERT_EQ(vox("run " + base.string() + " --out " + out.string() + " --quiet --no-plots").status,
            0);
  const Table first = without_time(out / "cells.csv");
  // Each change alone, run into the folder of the previous one (the issue's repro: the ball's
  // radius 0.3 -> 0.45, then grid.padding, metrics.pixels_per_voxel, metrics.mesh_detail and
  // images.pixels_per_voxel, which changes only the image).
  const std::vector<std::pair<std::string, std::string>> changes = {
      {"R", "0.45"}, {"PAD", "3"}, {"PPV", "2"}, {"DETAIL", "5"}, {"IPPV", "3"}};
  std::map<std::string, std::string> now;
  Table previous = first;
  std::string previous_image = slurp(out / first.rows[0][first.column("image")]);
  for (const auto& [key, value] : changes) {
    SCOPED_TRACE(key + "=" + value);
    now[key] = value;
    const fs::path cfg = config(key + ".yaml", ball(now));
    const RunResult r =
        vox("run " + cfg.string() + " --out " + out.string() + " --quiet --no-plots");
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_NE(r.out.find("1 cells (1 computed, 0 already finished)"), std::string::npos) << r.out;
    const fs::path fresh = m_dir / ("fresh-" + key);
    ASSERT_EQ(
        vox("run " + cfg.string() + " --out " + fresh.string() + " --quiet --no-plots").status, 0);
    expect_same_table(out / "cells.csv", fresh / "cells.csv", "resumed vs fresh");
    // The same files as the fresh run (stale images of the old key are removed).
    const auto files = files_below(out, {"meta.json", "summary.md", "cells.csv"});
    const auto want = files_below(fresh, {"meta.json", "summary.md", "cells.csv"});
    EXPECT_EQ(files.size(), want.size());
    for (const auto& [name, bytes] : want) {
      ASSERT_TRUE(files.count(name)) << name;
      EXPECT_EQ(files.at(name), bytes) << name;
    }
    // The change matters (the test is not vacuous): a value or the image differs.
    const Table t = without_time(out / "cells.csv");
    const int img = t.column("image");
    const bool image_changed =
        slurp(out / t.rows[0][img]) != previous_image && !previous_image.empty();
    std::size_t differing = 0;
    for (std::size_t c = 0; c < t.header.size(); ++c)
      if (t.header[c] != "cell_key" && t.header[c] != "image" &&
          t.rows[0][c] != previous.rows[0][c])
        ++differing;
    EXPECT_TRUE(differing > 0 || (key == "IPPV" && image_changed));
    if (key == "R") {  // the issue's h: the grid fits the bigger ball
      const int h = t.column("h");
      EXPECT_NE(t.rows[0][h], first.rows[0][h]);
    }
    // And a rerun of the same config resumes.
    const RunResult again =
        vox("run " + cfg.string() + " --out " + out.string() + " --quiet --no-plots");
    EXPECT_NE(again.out.find("1 cells (0 computed, 1 already finished)"), std::string::npos)
        << again.out;
    previous = t;
    previous_image = slurp(out / t.rows[0][img]);
  }
}

TEST_F(Resume, AChangedMeshFileIsRecomputedUnderTheSamePath) {
  // A tetrahedron, then the same file rewritten larger: same path, same config text.
  const fs::path mesh = m_dir / "t.off";
  auto tetra = [&](double s) {
    write_bytes(mesh, "OFF\n4 4 0\n0 0 0\n" + std::to_string(s) + " 0 0\n0 " + std::to_string(s) +
                          " 0\n0 0 " + std::to_string(s) +
                          "\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n");
  };
  tetra(1.0);
  const fs::path cfg = config("m.yaml",
                              "name: m\nscene: t.off\ngrid: {resolution: 12}\n"
                              "cameras: [{ortho: [0.2, 0.3, -1]}]\n");
  const fs::path out = m_dir / "out";
  ASSERT_EQ(vox("run " + cfg.string() + " --out " + out.string() + " --quiet --no-plots").status,
            0);
  const Table before = without_time(out / "cells.csv");
  tetra(2.5);
  const RunResult r = vox("run " + cfg.string() + " --out " + out.string() + " --quiet --no-plots");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("(1 computed, 0 already finished)"), std::string::npos) << r.out;
  ASSERT_EQ(
      vox("run " + cfg.string() + " --out " + (m_dir / "fresh").string() + " --quiet --no-plots")
          .status,
      0);
  expect_same_table(out / "cells.csv", m_dir / "fresh" / "cells.csv", "resumed vs fresh");
  EXPECT_NE(without_time(out / "cells.csv").rows, before.rows);
}

TEST_F(Resume, AddingACellRecomputesOnlyTheNewOne) {
  const std::string head =
      "name: add\nscene: {solids: [{ball: {radius: 0.4}}]}\n"
      "grid: {resolution: 12}\nreferences: cubes\n";
  const fs::path one = config("one.yaml", head + "cameras: [{ortho: [0, 0, -1]}]\n");
  const fs::path two =
      config("two.yaml", head + "cameras: [{ortho: [0, 0, -1]}, {ortho: [1, 0.2, -0.3]}]\n");
  const fs::path out = m_dir / "out";
  ASSERT_EQ(vox("run " + one.string() + " --out " + out.string() + " --quiet --no-plots").status,
            0);
  const RunResult r = vox("run " + two.string() + " --out " + out.string() + " --quiet --no-plots");
  EXPECT_NE(r.out.find("2 cells (1 computed, 1 already finished)"), std::string::npos) << r.out;
  ASSERT_EQ(
      vox("run " + two.string() + " --out " + (m_dir / "fresh").string() + " --quiet --no-plots")
          .status,
      0);
  expect_same_table(out / "cells.csv", m_dir / "fresh" / "cells.csv", "resumed vs fresh");
}

// --- killed at every commit ------------------------------------------------------------------

/// Run `args` (with `--out OUT` appended, the extra environment `env`) killed at the N-th
/// commit for N = 1, 2, ... until a run completes; after each kill, rerun without the fault
/// into the same folder and compare `tables` with the clean run `clean` (and no temporary file
/// may stay). Returns the number of commits a clean run makes (-1 after a fatal failure).
int kill_at_every_commit(Resume& t, const std::string& args, const std::string& env,
                         const fs::path& clean, const std::vector<std::string>& tables) {
  for (int n = 1; n < 500; ++n) {
    SCOPED_TRACE("VOX_FAULT_RENAME=" + std::to_string(n));
    const fs::path out = t.scratch() / ("k" + std::to_string(n));
    const RunResult killed =
        t.vox(args + " --out " + out.string(), env + " VOX_FAULT_RENAME=" + std::to_string(n));
    if (killed.status == 0) {
      fs::remove_all(out);
      return n - 1;  // the run made fewer than n commits
    }
    EXPECT_TRUE(killed.status == -1 || killed.status == 128 + SIGKILL) << killed.status;
    const RunResult resumed = t.vox(args + " --out " + out.string(), env);
    EXPECT_EQ(resumed.status, 0) << resumed.err;
    for (const auto& f : tables) expect_same_table(out / f, clean / f, f);
    EXPECT_EQ(temporaries(out), std::vector<std::string>{});
    fs::remove_all(out);
    if (::testing::Test::HasFailure()) return -1;
  }
  ADD_FAILURE() << "no run completed";
  return -1;
}

// Two cameras x two ray models with the mesh reference, images and a panel: 4 cells.
const char* kSmallRun = R"(name: small
scene:
  name: balls
  solids:
    - {ball: {centre: [0, 0, 0], radius: 1}}
    - {ball: {centre: [0.5, 0.3, -2.6], radius: 1}}
grid: {resolution: 12}
normals: true
cameras: [{ortho: [0, 0, -1], name: o}, {persp: [0, 0, 6], name: p}]
rays: [26, 6]
references: mesh
metrics: {mesh_detail: 3, coverage_refine: 1}
images:
  panels:
    - {name: grid, rows: rays, cols: camera}
)";

TEST_F(Resume, VoxRunKilledAtEveryCommitResumesToTheCleanResult) {
  const fs::path cfg = config("small.yaml", kSmallRun);
  const std::string args = "run " + cfg.string() + " --quiet --no-plots";
  const fs::path clean = m_dir / "clean";
  ASSERT_EQ(vox(args + " --out " + clean.string()).status, 0);
  const int commits = kill_at_every_commit(*this, args, "", clean, {"cells.csv"});
  // meta.json, cells.csv after resume and after each of the 4 cells, summary.md at least.
  EXPECT_GE(commits, 7);
}

// A small study: 2 shapes at 16^3, 4 views each, 1 witness (shrunk, with its files).
const char* kSmallStudy = R"(kind: conjecture
name: small
seed: 5
resolutions: [16]
views: {ortho: 2, persp: 2}
mesh_reference: {enabled: true, detail: 3}
witnesses: {per_kind: 1, max_trials: 50, classes: all}
families:
  - {family: ball, count: 2}
)";

TEST_F(Resume, VoxConjectureKilledAtEveryCommitResumesToTheCleanResult) {
  const fs::path cfg = config("study.yaml", kSmallStudy);
  const std::string args = "conjecture " + cfg.string() + " --quiet";
  const fs::path clean = m_dir / "clean";
  ASSERT_EQ(vox(args + " --out " + clean.string()).status, 0);
  ASSERT_GT(read_csv(clean / "cases.csv").rows.size(), 0u);
  // Save after every shape, so that kills fall between the saves of the tables mid-run too.
  const int commits =
      kill_at_every_commit(*this, args, "VOX_CONJECTURE_FLUSH_SECONDS=0", clean,
                           {"shapes.csv", "cases.csv", "disagreements.csv", "witnesses.csv"});
  // meta.json, 3 tables per shape and at the end, a witness's 5 files, witnesses.csv, summary.md
  EXPECT_GE(commits, 1 + 3 * 2 + 3 + 5 + 2);
}

TEST_F(Resume, AFolderWithAFinishedShapeMissingItsCasesIsRepaired) {
  // What an older vox left when killed between the shapes.csv and cases.csv renames: every
  // shape in shapes.csv, cases.csv of a previous save (here: without the last shapes' rows).
  const fs::path cfg = config("study.yaml", kSmallStudy);
  const std::string args = "conjecture " + cfg.string() + " --quiet";
  const fs::path clean = m_dir / "clean", out = m_dir / "out";
  ASSERT_EQ(vox(args + " --out " + clean.string()).status, 0);
  ASSERT_EQ(vox(args + " --out " + out.string()).status, 0);
  Table cases = read_csv(out / "cases.csv");
  const std::string last = cases.rows.back()[0];
  while (!cases.rows.empty() && cases.rows.back()[0] == last) cases.rows.pop_back();
  write_bytes(out / "cases.csv", to_csv(cases));
  write_bytes(out / "cases.csv.tmp-AbC123", "half");
  const RunResult r = vox(args + " --out " + out.string());
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("1 shape of "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("(1 computed, 1 already finished)"), std::string::npos) << r.out;
  for (const char* f : {"shapes.csv", "cases.csv", "disagreements.csv", "witnesses.csv"})
    expect_same_table(out / f, clean / f, f);
  EXPECT_EQ(temporaries(out), std::vector<std::string>{});
}

// --- SIGINT / SIGTERM --------------------------------------------------------------------------

/// Start `args`, wait until its progress (stderr, one line per item) shows item `after` + 1
/// started, send `sig`; returns the wait status.
int interrupt_after(const std::vector<std::string>& args, const fs::path& scratch,
                    std::size_t after, int sig, const std::vector<std::string>& env = {}) {
  const test::Spawned p = test::spawn(args, scratch, env);
  const std::string mark = "[" + std::to_string(after + 1) + "/";
  for (int i = 0; i < 30000; ++i) {  // at most 5 min
    if (slurp(p.err).find(mark) != std::string::npos) break;
    int st = 0;
    if (::waitpid(p.pid, &st, WNOHANG) == p.pid) return st;  // ended before the mark
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ::kill(p.pid, sig);
  return test::wait_raw(p.pid);
}

// 40 shapes: long enough (seconds) to be interrupted in the middle.
const char* kLongerStudy = R"(kind: conjecture
name: longer
seed: 3
resolutions: [16, 24]
views: {ortho: 3, persp: 3}
mesh_reference: {enabled: true, detail: 3}
witnesses: {per_kind: 1, shrink_seconds: 60, max_trials: 50}
families:
  - {family: slab, count: 8}
  - {family: ball, count: 6}
  - {family: polycube, count: 6}
)";

TEST_F(Resume, VoxConjectureSavesOnSigintAndSigtermAndResumesToTheCleanResult) {
  const fs::path cfg = config("longer.yaml", kLongerStudy);
  const fs::path clean = m_dir / "clean";
  ASSERT_EQ(vox("conjecture " + cfg.string() + " --quiet --out " + clean.string()).status, 0);
  for (const int sig : {SIGINT, SIGTERM}) {
    SCOPED_TRACE(sig);
    const fs::path out = m_dir / ("sig" + std::to_string(sig));
    // Saves every 5 s by default: what is on disk after the signal was saved for the signal.
    const int st = interrupt_after({VOX_CLI, "conjecture", cfg.string(), "--out", out.string()},
                                   m_dir.path(), 4, sig);
    ASSERT_TRUE(WIFSIGNALED(st)) << "the run ended before the signal (status " << st << ")";
    EXPECT_EQ(WTERMSIG(st), sig);
    EXPECT_EQ(temporaries(out), std::vector<std::string>{});
    ASSERT_TRUE(fs::is_regular_file(out / "shapes.csv"));
    const std::size_t saved = read_csv(out / "shapes.csv").rows.size();
    EXPECT_GE(saved, 4u);
    const RunResult r = vox("conjecture " + cfg.string() + " --quiet --out " + out.string());
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_NE(r.out.find(std::to_string(saved) + " already finished"), std::string::npos) << r.out;
    for (const char* f : {"shapes.csv", "cases.csv", "disagreements.csv", "witnesses.csv"})
      expect_same_table(out / f, clean / f, f);
  }
}

// 8 cells of about 0.1 s each: long enough to be interrupted in the middle.
const char* kSlowerRun = R"(name: slower
scene:
  name: balls
  solids:
    - {ball: {centre: [0, 0, 0], radius: 1}}
    - {ball: {centre: [0.5, 0.3, -2.6], radius: 1}}
grid: {resolution: 64}
normals: true
cameras: [{random: {count: 8, seed: 2}}]
references: mesh
metrics: {mesh_detail: 3, coverage_refine: 1}
)";

TEST_F(Resume, VoxRunStopsAfterTheCurrentCellOnSigint) {
  const fs::path cfg = config("slower.yaml", kSlowerRun);
  const fs::path clean = m_dir / "clean", out = m_dir / "out";
  ASSERT_EQ(vox("run " + cfg.string() + " --quiet --no-plots --out " + clean.string()).status, 0);
  const int st = interrupt_after(
      {VOX_CLI, "run", cfg.string(), "--no-plots", "--out", out.string()}, m_dir.path(), 1, SIGINT);
  ASSERT_TRUE(WIFSIGNALED(st)) << "the run ended before the signal (status " << st << ")";
  EXPECT_EQ(WTERMSIG(st), SIGINT);
  EXPECT_EQ(temporaries(out), std::vector<std::string>{});
  const std::size_t saved = read_csv(out / "cells.csv").rows.size();
  EXPECT_GE(saved, 1u);
  const RunResult r = vox("run " + cfg.string() + " --quiet --no-plots --out " + out.string());
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find(std::to_string(saved) + " already finished"), std::string::npos) << r.out;
  expect_same_table(out / "cells.csv", clean / "cells.csv", "cells.csv");
}

// --- errors before work ------------------------------------------------------------------------

TEST_F(Resume, AnOutFolderThatCannotBeCreatedIsAUsageError) {
  const fs::path cfg = config("small.yaml", kSmallRun);
  const RunResult r = vox("run " + cfg.string() + " --out /proc/vox-no/such --quiet");
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err.rfind("vox: error: --out /proc/vox-no/such: cannot create folder (", 0), 0u)
      << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  const fs::path study = config("study.yaml", kSmallStudy);
  const RunResult c = vox("conjecture " + study.string() + " --out /proc/vox-no/such --quiet");
  EXPECT_EQ(c.status, 2);
  EXPECT_EQ(c.err.rfind("vox: error: --out /proc/vox-no/such: cannot create folder (", 0), 0u)
      << c.err;
}

TEST_F(Resume, SummaryNamesTheConfigFileToRegenerate) {
  const fs::path cfg = config("my-file.yaml", kSmallRun);  // its name: is "small"
  ASSERT_EQ(
      vox("run " + cfg.string() + " --quiet --no-plots --out " + (m_dir / "o").string()).status, 0);
  EXPECT_NE(slurp(m_dir / "o" / "summary.md").find("Regenerate: `vox run " + cfg.string() + "`"),
            std::string::npos);
}

TEST_F(Resume, DuplicateNormalsKeyIsRefused) {
  const fs::path cfg = config("dup.yaml", "scene: paper:two-spheres\nnormals: true\nnormals: tw\n");
  const RunResult r = vox("run " + cfg.string() + " --out " + (m_dir / "o").string());
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.err.find(cfg.string() + ":3: normals: duplicate key (first at line 2)"),
            std::string::npos)
      << r.err;
}

}  // namespace
}  // namespace vox::harness
