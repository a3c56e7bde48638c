// SPDX-License-Identifier: GPL-3.0-or-later
// The progress line of the `vox` program (experiments/cli/progress_sink.cpp): on stderr only,
// forced by VOX_PROGRESS=1 (stderr is a file here, not a terminal), off with --quiet or
// VOX_PROGRESS=0; stdout and the output files do not change.

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <regex>
#include <string>
#include <vector>

#include "support/process.hpp"

namespace vox {
namespace {

namespace fs = std::filesystem;

using test::RunResult;
using test::TempDir;

RunResult vox_env(const std::string& env, const std::string& args) {
  static const TempDir scratch("vox_progress_test");
  return test::run_shell(env + " " + std::string(VOX_CLI) + " " + args, scratch.path());
}

/// stdout with the wall-clock times ("(0.04 s)") masked: the only part that may differ.
std::string untimed(const std::string& out) {
  static const std::regex seconds(R"([0-9]+\.[0-9]+ s\b)");
  return std::regex_replace(out, seconds, "T s");
}

/// The pieces of stderr between carriage returns that are not blank: each must be a progress
/// line "STAGE  NN%  T.T s"; returns the stage names.
std::vector<std::string> progress_stages(const std::string& err) {
  static const std::regex line(R"(([a-z][a-z ]*[a-z]) +([0-9]{1,3})% +[0-9]+\.[0-9] s *)");
  std::vector<std::string> stages;
  std::size_t pos = 0;
  while (pos <= err.size()) {
    std::size_t cr = err.find('\r', pos);
    if (cr == std::string::npos) cr = err.size();
    const std::string piece = err.substr(pos, cr - pos);
    pos = cr + 1;
    if (piece.find_first_not_of(' ') == std::string::npos) continue;
    std::smatch m;
    EXPECT_TRUE(std::regex_match(piece, m, line)) << "not a progress line: '" << piece << "'";
    if (!m.empty()) {
      stages.push_back(m[1]);
      EXPECT_LE(std::stoi(m[2]), 100);
    }
  }
  return stages;
}

bool contains(const std::vector<std::string>& v, const std::string& s) {
  return std::find(v.begin(), v.end(), s) != v.end();
}

TEST(CliProgress, ForcedProgressGoesToStderrOnlyAndChangesNothingElse) {
  const TempDir t;
  const std::string args = "voxelize paper:two-spheres --res 48 -o ";
  const RunResult on = vox_env("VOX_PROGRESS=1", args + (t / "on.vol").string());
  const RunResult off = vox_env("VOX_PROGRESS=0", args + (t / "off.vol").string());
  ASSERT_EQ(on.status, 0) << on.err;
  ASSERT_EQ(off.status, 0) << off.err;
  EXPECT_EQ(off.err, "");
  ASSERT_NE(on.err, "");
  EXPECT_EQ(on.err.find('\n'), std::string::npos) << "progress writes no line breaks";
  EXPECT_EQ(on.out.find('\r'), std::string::npos) << "progress on stdout";
  const auto stages = progress_stages(on.err);
  EXPECT_TRUE(contains(stages, "voxelize"));
  EXPECT_TRUE(contains(stages, "classify"));
  EXPECT_TRUE(contains(stages, "write volume"));
  // The line is cleared at the end: the last thing written is a carriage return.
  EXPECT_EQ(on.err.back(), '\r');
  EXPECT_EQ(untimed(on.out.substr(0, on.out.find("wrote "))),
            untimed(off.out.substr(0, off.out.find("wrote "))));
  EXPECT_EQ(test::slurp(t / "on.vol"), test::slurp(t / "off.vol"));
}

TEST(CliProgress, QuietWinsOverTheEnvironment) {
  const TempDir t;
  for (const char* q : {"--quiet", "-q"}) {
    const RunResult r =
        vox_env("VOX_PROGRESS=1", std::string("voxelize paper:two-spheres --res 32 ") + q + " -o " +
                                      (t / "q.vol").string());
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_EQ(r.err, "") << q;
  }
}

TEST(CliProgress, OffWhenStderrIsNotATerminal) {
  // VOX_PROGRESS unset; run_shell sends stderr to a file.
  const RunResult r = vox_env("env -u VOX_PROGRESS", "check paper:two-spheres --res 32");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.err, "");
}

TEST(CliProgress, CheckAndCompareShowTheirStages) {
  const RunResult check = vox_env("VOX_PROGRESS=1", "check paper:two-spheres --res 32");
  ASSERT_EQ(check.status, 0) << check.err;
  EXPECT_TRUE(contains(progress_stages(check.err), "check"));
  const RunResult quiet = vox_env("VOX_PROGRESS=0", "check paper:two-spheres --res 32");
  EXPECT_EQ(untimed(check.out), untimed(quiet.out));

  const RunResult cmp =
      vox_env("VOX_PROGRESS=1", "compare paper:two-spheres --res 32 --ortho 1,0.5,2");
  ASSERT_EQ(cmp.status, 0) << cmp.err;
  const auto stages = progress_stages(cmp.err);
  EXPECT_TRUE(contains(stages, "normals"));
  EXPECT_TRUE(contains(stages, "visibility"));
  EXPECT_TRUE(contains(stages, "exact reference"));
  EXPECT_TRUE(contains(stages, "depth image"));
}

}  // namespace
}  // namespace vox
