// SPDX-License-Identifier: GPL-3.0-or-later
// The committed results cannot drift from the code: the main job's configs (paper-fig6,
// paper-fig7, normals) are rerun into a temporary folder and every non-time column of their
// cells.csv (and Fig. 7's ray_pairs.csv) must equal results/<name>/; a slice of the canonical
// conjecture study (shard 0 of 400) must reproduce its rows of results/conjecture/shapes.csv
// and cases.csv exactly (apart from time_s). A failure means: regenerate the results (README,
// "Results") in the same commit as the code change.

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <map>
#include <string>

#include "runner.hpp"
#include "support/process.hpp"
#include "support/tables.hpp"

namespace vox::harness {
namespace {

using test::without_time;

namespace fs = std::filesystem;

const fs::path kResults = fs::path(VOX_SOURCE_DIR) / "results";

class ResultsDrift : public ::testing::Test {
 protected:
  int vox(const std::string& args) {
    return test::run_shell("cd " + std::string(VOX_SOURCE_DIR) + " && " + VOX_CLI + " " + args,
                           m_dir.path())
        .status;
  }
  test::TempDir m_dir{"vox_drift"};
};

void expect_same(const fs::path& fresh, const fs::path& committed) {
  ASSERT_TRUE(fs::is_regular_file(committed)) << committed;
  const Table a = without_time(fresh), b = without_time(committed);
  ASSERT_EQ(a.header, b.header) << committed << ": columns differ from a fresh run";
  ASSERT_EQ(a.rows.size(), b.rows.size()) << committed;
  for (std::size_t r = 0; r < a.rows.size(); ++r)
    for (std::size_t c = 0; c < a.header.size(); ++c)
      EXPECT_EQ(a.rows[r][c], b.rows[r][c])
          << committed << ": row " << r << " column " << a.header[c] << " differs from a fresh run";
}

TEST_F(ResultsDrift, MainJobMatchesTheCommittedResults) {
  for (const std::string name : {"paper-fig6", "paper-fig7", "normals"}) {
    SCOPED_TRACE(name);
    // normals also reads meshes of ../shared/meshes (optional): other cells without them.
    if (name == "normals" && !fs::is_directory(VOX_SHARED_MESHES)) continue;
    const fs::path out = m_dir / name;
    ASSERT_EQ(vox(std::string("run ") + name + " --out " + out.string() + " --no-plots --quiet"),
              0);
    expect_same(out / "cells.csv", kResults / name / "cells.csv");
    if (fs::is_regular_file(kResults / name / "ray_pairs.csv"))
      expect_same(out / "ray_pairs.csv", kResults / name / "ray_pairs.csv");
  }
}

TEST_F(ResultsDrift, ConjectureSliceMatchesTheCommittedStudy) {
  // The study's mesh family lists ../shared/meshes: without it the shape list is another one.
  if (!fs::is_directory(VOX_SHARED_MESHES))
    GTEST_SKIP() << VOX_SHARED_MESHES << " absent: the study's shape list differs without it";
  const fs::path out = m_dir / "slice";
  ASSERT_EQ(vox("conjecture canonical --shard 0/400 --out " + out.string() + " --quiet"), 0);
  for (const char* file : {"shapes.csv", "cases.csv"}) {
    SCOPED_TRACE(file);
    const Table fresh = without_time(out / file);
    const Table all = without_time(kResults / "conjecture" / file);
    ASSERT_EQ(fresh.header, all.header) << "columns differ from a fresh run";
    std::map<std::string, std::vector<std::vector<std::string>>> by_order;
    for (const auto& r : all.rows) by_order[r[0]].push_back(r);
    ASSERT_FALSE(fresh.rows.empty());
    std::map<std::string, std::size_t> seen;
    for (const auto& r : fresh.rows) {
      const auto it = by_order.find(r[0]);
      ASSERT_NE(it, by_order.end()) << "shape order " << r[0] << " missing from the study";
      const std::size_t k = seen[r[0]]++;
      ASSERT_LT(k, it->second.size());
      EXPECT_EQ(r, it->second[k]) << "shape order " << r[0] << " differs from a fresh run";
    }
  }
}

}  // namespace
}  // namespace vox::harness
