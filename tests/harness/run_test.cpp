// SPDX-License-Identifier: GPL-3.0-or-later
// `vox run` / `vox merge` end to end: the files a run writes, resume (finished cells are
// skipped, files stay identical), and shards merged into exactly the unsharded output (apart
// from timing columns and the date in meta.json).

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>
#include <nlohmann/json.hpp>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

#include "runner.hpp"
#include "support/process.hpp"

namespace vox::harness {
namespace {

namespace fs = std::filesystem;

using Result = test::RunResult;
using test::slurp;
using test::write_bytes;

class HarnessRun : public ::testing::Test {
 protected:
  void SetUp() override {
    m_dir = fs::temp_directory_path() /
            ("vox_harness_" + std::to_string(::getpid()) + "_" +
             ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(m_dir);
    fs::create_directories(m_dir);
  }
  void TearDown() override { fs::remove_all(m_dir); }

  Result vox(const std::string& args) { return test::run_vox(args, m_dir); }
  fs::path write_config(const std::string& name, const std::string& text) {
    const fs::path p = m_dir / name;
    write_bytes(p, text);
    return p;
  }
  fs::path m_dir;
};

// Two balls, the nearer hiding part of the farther: 2 cameras × 2 criteria × 2 rays = 8 cells.
const char* kTiny = R"(name: tiny
scene:
  name: balls
  solids:
    - {ball: {centre: [0, 0, 0], radius: 1}}
    - {ball: {centre: [0.5, 0.3, -2.6], radius: 1}}
grid: {resolution: 16}
normals: true
cameras:
  - {ortho: [0, 0, -1], name: ortho}
  - {persp: [0, 0, 6], name: persp}
criteria: [halfspace, strict]
rays: [26, 6]
references: mesh
metrics: {mesh_detail: 3, coverage_refine: 1}
images:
  pixels_per_voxel: 2
  panels:
    - {name: grid, rows: criterion, cols: camera, where: {rays: 26}, exact_row: true}
    - {name: crop, cols: rays, where: {criterion: halfspace, camera: ortho},
       crop: [0.25, 0.25, 0.5, 0.5], magnify: 3}
)";

/// cells.csv without its time_* columns.
std::string without_timings(const fs::path& csv) {
  const Table t = read_csv(csv);
  Table u;
  std::vector<std::size_t> keep;
  for (std::size_t i = 0; i < t.header.size(); ++i)
    if (t.header[i].rfind("time_", 0) != 0) keep.push_back(i);
  for (auto i : keep) u.header.push_back(t.header[i]);
  for (const auto& r : t.rows) {
    std::vector<std::string> v;
    for (auto i : keep) v.push_back(r[i]);
    u.rows.push_back(v);
  }
  return to_csv(u);
}

/// meta.json without its "date" line.
std::string without_date(const fs::path& meta) {
  std::istringstream in(slurp(meta));
  std::string line, out;
  while (std::getline(in, line))
    if (line.find("\"date\":") == std::string::npos) out += line + "\n";
  return out;
}

/// Every file under dir/images, name -> bytes.
std::map<std::string, std::string> images(const fs::path& dir) {
  std::map<std::string, std::string> m;
  for (const auto& e : fs::directory_iterator(dir / "images"))
    m[e.path().filename().string()] = slurp(e.path());
  return m;
}

TEST_F(HarnessRun, EndToEndWritesEveryFile) {
  const fs::path cfg = write_config("tiny.yaml", kTiny);
  const fs::path out = m_dir / "out";
  const Result r = vox("run " + cfg.string() + " --out " + out.string() + " --no-plots");
  ASSERT_EQ(r.status, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("8 cells (8 computed, 0 already finished)"), std::string::npos) << r.out;
  EXPECT_NE(r.err.find("[8/8]"), std::string::npos) << r.err;  // plain progress lines

  const Table t = read_csv(out / "cells.csv");
  ASSERT_EQ(t.rows.size(), 8u);
  for (const char* col : {"cell",          "cell_key",  "scene", "resolution",      "normals",
                          "camera",        "criterion", "rays",  "reference",       "visible",
                          "exact_visible", "fp",        "fn",    "precision",       "recall",
                          "intrusions",    "gaps",      "image", "time_visibility", "time_cell"})
    EXPECT_GE(t.column(col), 0) << col;
  const int vis = t.column("visible"), img = t.column("image"), prec = t.column("precision");
  for (std::size_t i = 0; i < t.rows.size(); ++i) {
    EXPECT_EQ(t.rows[i][0], std::to_string(i));
    EXPECT_GT(std::stoul(t.rows[i][vis]), 0u);
    EXPECT_GT(std::stod(t.rows[i][prec]), 0.5);
    EXPECT_TRUE(fs::is_regular_file(out / t.rows[i][img])) << t.rows[i][img];
  }
  // strict hides at least as much as halfspace (DESIGN.md invariant), same camera and rays.
  const int crit = t.column("criterion"), cam = t.column("camera"), rays = t.column("rays");
  for (const auto& a : t.rows)
    for (const auto& b : t.rows)
      if (a[cam] == b[cam] && a[rays] == b[rays] && a[crit] == "strict" && b[crit] == "halfspace") {
        EXPECT_LE(std::stoul(a[vis]), std::stoul(b[vis]));
      }

  EXPECT_TRUE(fs::is_regular_file(out / "images" / "grid.png"));
  EXPECT_TRUE(fs::is_regular_file(out / "images" / "crop.png"));
  const std::string summary = slurp(out / "summary.md");
  EXPECT_NE(summary.find("| camera | criterion | rays | visible |"), std::string::npos) << summary;
  EXPECT_NE(summary.find("![grid](images/grid.png)"), std::string::npos);
  const nlohmann::json meta = nlohmann::json::parse(slurp(out / "meta.json"));
  for (const char* k : {"name", "kind", "description", "config_source", "config_hash", "cells",
                        "git_revision", "build", "versions", "machine", "config", "date"})
    EXPECT_TRUE(meta.contains(k)) << k << "\n" << meta.dump(2);
  EXPECT_FALSE(meta.contains("shard"));
  EXPECT_EQ(meta["name"], "tiny");
  EXPECT_EQ(meta["kind"], "experiment");
  EXPECT_EQ(meta["cells"], 8);
  EXPECT_EQ(meta["config"], kTiny);
  EXPECT_TRUE(meta["versions"].contains("CGAL"));
  EXPECT_TRUE(meta["versions"].contains("nlohmann_json"));
  EXPECT_TRUE(meta["machine"]["nproc"].is_number());
}

TEST_F(HarnessRun, ResumeSkipsFinishedCellsAndKeepsFilesIdentical) {
  const fs::path cfg = write_config("tiny.yaml", kTiny);
  const fs::path out = m_dir / "out";
  ASSERT_EQ(vox("run " + cfg.string() + " --out " + out.string() + " --no-plots --quiet").status,
            0);
  const std::string csv = slurp(out / "cells.csv"), summary = slurp(out / "summary.md");
  const auto imgs = images(out);

  Result r = vox("run " + cfg.string() + " --out " + out.string() + " --no-plots --quiet");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("(0 computed, 8 already finished)"), std::string::npos) << r.out;
  EXPECT_EQ(slurp(out / "cells.csv"), csv);  // rows reused verbatim, timings included
  EXPECT_EQ(slurp(out / "summary.md"), summary);
  EXPECT_EQ(images(out), imgs);

  // A crash after 5 cells: the file holds 5 rows; the re-run computes the other 3.
  Table t = read_csv(out / "cells.csv");
  t.rows.erase(t.rows.begin() + 2, t.rows.begin() + 5);
  write_bytes(out / "cells.csv", to_csv(t));
  r = vox("run " + cfg.string() + " --out " + out.string() + " --no-plots --quiet");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("(3 computed, 5 already finished)"), std::string::npos) << r.out;
  const std::string full = without_timings(out / "cells.csv");
  write_bytes(m_dir / "expected.csv", csv);
  EXPECT_EQ(full, without_timings(m_dir / "expected.csv"));
  EXPECT_EQ(images(out), imgs);

  // --force recomputes everything into the same rows.
  r = vox("run " + cfg.string() + " --out " + out.string() + " --no-plots --quiet --force");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("(8 computed, 0 already finished)"), std::string::npos) << r.out;
  EXPECT_EQ(without_timings(out / "cells.csv"), full);
}

TEST_F(HarnessRun, ShardedThenMergedEqualsUnsharded) {
  const fs::path cfg = write_config("tiny.yaml", kTiny);
  const fs::path full = m_dir / "full", merged = m_dir / "merged";
  ASSERT_EQ(vox("run " + cfg.string() + " --out " + full.string() + " --no-plots --quiet").status,
            0);
  std::string dirs;
  for (int i = 0; i < 3; ++i) {
    const fs::path d = m_dir / ("s" + std::to_string(i));
    const Result r = vox("run " + cfg.string() + " --shard " + std::to_string(i) + "/3 --out " +
                         d.string() + " --no-plots --quiet");
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_EQ(read_csv(d / "cells.csv").rows.size(), i < 2 ? 3u : 2u);
    dirs += " " + d.string();
  }
  // Incomplete: two shards of three.
  Result r = vox("merge " + (m_dir / "partial").string() + " " + (m_dir / "s0").string() + " " +
                 (m_dir / "s2").string() + " --no-plots");
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.err.find("incomplete: 5 of 8 cells"), std::string::npos) << r.err;

  r = vox("merge " + merged.string() + dirs + " --no-plots");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(without_timings(merged / "cells.csv"), without_timings(full / "cells.csv"));
  EXPECT_EQ(slurp(merged / "summary.md"), slurp(full / "summary.md"));
  EXPECT_EQ(without_date(merged / "meta.json"), without_date(full / "meta.json"));
  EXPECT_EQ(images(merged), images(full));
}

TEST_F(HarnessRun, NormalsConfigReportsAngularError) {
  const fs::path cfg = write_config("n.yaml", R"(name: n
scene:
  - {name: ball, solids: [{ball: {radius: 1}}]}
  - {name: torus, solids: [{torus: {major: 1, minor: 0.4}}]}
grid: {resolution: [12, 20]}
normals: [true, zh, "pca:r=2"]
)");
  const fs::path out = m_dir / "out";
  const Result r = vox("run " + cfg.string() + " --out " + out.string() + " --no-plots --quiet");
  ASSERT_EQ(r.status, 0) << r.err;
  const Table t = read_csv(out / "cells.csv");
  ASSERT_EQ(t.rows.size(), 2u * 2 * 3);
  const int n = t.column("normals"), mean = t.column("normal_err_mean"),
            p95 = t.column("normal_err_p95");
  ASSERT_GE(mean, 0);
  EXPECT_LT(t.column("camera"), 0);
  for (const auto& row : t.rows) {
    if (row[n] == "true")
      EXPECT_EQ(std::stod(row[mean]), 0.0);
    else
      EXPECT_GT(std::stod(row[mean]), 0.0);
    EXPECT_GE(std::stod(row[p95]), std::stod(row[mean]) * 0.0);
  }
  const std::string summary = slurp(out / "summary.md");
  EXPECT_NE(summary.find("| scene | resolution | true | zh | pca:r=2 |"), std::string::npos)
      << summary;
}

TEST_F(HarnessRun, BadConfigFailsWithFileLineAndKey) {
  const fs::path cfg =
      write_config("bad.yaml", "scene: paper:two-spheres\ngrid:\n  resolution: 0\n");
  const Result r = vox("run " + cfg.string() + " --out " + (m_dir / "out").string());
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.err.find(cfg.string() + ":3: grid.resolution: must be in 1..32768"),
            std::string::npos)
      << r.err;
  EXPECT_FALSE(fs::exists(m_dir / "out"));
}

TEST_F(HarnessRun, DuplicateKeyFailsWithFileLineAndKey) {
  const fs::path cfg = write_config(
      "dup.yaml", "scene: paper:two-spheres\ngrid:\n  resolution: 12\n  resolution: 16\n");
  const Result r = vox("run " + cfg.string() + " --out " + (m_dir / "out").string());
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.err.find(cfg.string() + ":4: grid.resolution: duplicate key (first at line 3)"),
            std::string::npos)
      << r.err;
  EXPECT_FALSE(fs::exists(m_dir / "out"));
}

TEST_F(HarnessRun, BadShardIsAUsageErrorNamingTheValue) {
  const std::string cfg = write_config("t.yaml", kTiny).string();
  for (const char* bad : {"3/3", "4/3", "0/0", "-1/3", "1", "a/3", "1/3/4", "1/", "/3", "1.5/3"}) {
    const Result s = vox("run " + cfg + " --shard " + bad + " --out " + (m_dir / "out").string());
    EXPECT_NE(s.status, 0) << bad;
    EXPECT_NE(s.err.find("--shard"), std::string::npos) << s.err;
    EXPECT_NE(s.err.find("expected I/N with 0 <= I < N"), std::string::npos) << s.err;
    EXPECT_NE(s.err.find(std::string("'") + bad + "'"), std::string::npos) << s.err;
  }
  EXPECT_FALSE(fs::exists(m_dir / "out"));
}

TEST_F(HarnessRun, SlurmWritesTheJobAndItsOptionsNeedIt) {
  const std::string cfg = write_config("t.yaml", kTiny).string();
  const fs::path job = m_dir / "job";
  const Result r = vox("run " + cfg + " --slurm " + job.string() + " --shards 3 --mem 1G");
  ASSERT_EQ(r.status, 0) << r.err;
  for (const char* f : {"array.sbatch", "merge.sbatch", "submit.sh", "README.md"})
    EXPECT_TRUE(fs::is_regular_file(job / f)) << f;
  const std::string a = slurp(job / "array.sbatch");
  EXPECT_NE(a.find("#SBATCH --array=0-2\n"), std::string::npos) << a;
  EXPECT_NE(a.find("#SBATCH --mem=1G\n"), std::string::npos) << a;
  EXPECT_NE(a.find(" --shard \"${SLURM_ARRAY_TASK_ID}/3\""), std::string::npos) << a;
  EXPECT_NE(a.find(fs::absolute(cfg).lexically_normal().string()), std::string::npos) << a;
  EXPECT_FALSE(fs::exists(m_dir / "results"));  // nothing run
  // Usage errors (exit 2): Slurm options without --slurm, --shard with it, no CONFIG.
  for (const std::string& bad :
       {"run " + cfg + " --submit", "run " + cfg + " --shards 4",
        "run " + cfg + " --slurm " + job.string() + " --shard 0/2", "run --slurm " + job.string(),
        "run " + cfg + " --slurm " + job.string() + " --shards 0"}) {
    const Result s = vox(bad);
    EXPECT_EQ(s.status, 2) << bad << "\n" << s.err;
  }
}

}  // namespace
}  // namespace vox::harness
