// SPDX-License-Identifier: GPL-3.0-or-later
// `vox mesh` end to end: the written mesh reads back to what the library's decimate_quadric /
// subdivide_loop give, usage errors exit 2 with one "vox: error:" line before any work, broken
// inputs exit 1 naming the file, and nothing is left behind on failure.

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "support/process.hpp"
#include "vox/mesh/mesh.hpp"
#include "vox/mesh/primitive.hpp"
#include "vox/mesh/remesh.hpp"

namespace vox {
namespace {

namespace fs = std::filesystem;
using test::line_count;
using test::RunResult;
using test::TempDir;

RunResult vox(const std::string& args) {
  static const TempDir scratch("vox_mesh_cli_test");
  return test::run_vox(args, scratch.path());
}

TEST(CliMesh, DecimateThenSubdivideMatchesTheLibrary) {
  TempDir t;
  const fs::path in = t / "sphere.off";
  const TriangleMesh sphere = icosphere(Vec3(0.5, 0.5, 0.5), 0.4, 4);  // 5120 faces
  write_mesh(in, sphere);
  for (const std::string ext : {".off", ".obj", ".ply"}) {
    SCOPED_TRACE(ext);
    const fs::path out = t / ("family" + ext);
    const RunResult r =
        vox("mesh '" + in.string() + "' -o '" + out.string() + "' --decimate 600 --subdivide 1");
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_NE(r.out.find("decimated to 600 faces"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("subdivided 1 times: 2400 faces"), std::string::npos) << r.out;
    const TriangleMesh got = read_mesh(out);
    const TriangleMesh want = subdivide_loop(decimate_quadric(sphere, 600), 1);
    EXPECT_EQ(got.F, want.F);
    EXPECT_EQ(got.V, want.V);  // every format round-trips doubles exactly
    EXPECT_TRUE(validate(got).is_watertight());
  }
  // Neither option: the validated mesh, unchanged.
  const fs::path copy = t / "copy.ply";
  ASSERT_EQ(vox("mesh '" + in.string() + "' -o '" + copy.string() + "'").status, 0);
  EXPECT_EQ(read_mesh(copy).V, sphere.V);
}

TEST(CliMesh, UsageErrorsExit2BeforeAnyWork) {
  TempDir t;
  const fs::path in = t / "sphere.off";
  write_mesh(in, icosphere(Vec3::Zero(), 1.0, 1));
  // Quoted paths built by appends (GCC 12's -Wrestrict misfires on "'" + std::string).
  auto q = [](const fs::path& p) {
    std::string s(1, '\'');
    s.append(p.string()).push_back('\'');
    return s;
  };
  const std::string mesh = std::string("mesh ").append(q(in));
  const std::string out = std::string(" -o ").append(q(t / "out.off"));
  const std::vector<std::pair<std::string, std::string>> cases = {
      {mesh + " -o " + q(t / "out.stl"), "--output"},
      {mesh + " -o " + q(t / "missing" / "out.off"), "--output"},
      {mesh + out + " --subdivide 9", "--subdivide"},
      {mesh + out + " --decimate 3", "--decimate"},
      {mesh + out + " --decimate many", "--decimate"},
      {std::string("mesh ").append(q(t / "scene.vol")).append(out), "IN"},
      {mesh, "--output"},
  };
  for (const auto& [args, what] : cases) {
    SCOPED_TRACE(args);
    const RunResult r = vox(args);
    EXPECT_EQ(r.status, 2) << r.err;
    EXPECT_EQ(r.err.rfind("vox: error: ", 0), 0u) << r.err;
    EXPECT_NE(r.err.find(what), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(t / "out.off"));
  }
}

TEST(CliMesh, BrokenInputExits1NamingTheFile) {
  TempDir t;
  TriangleMesh open = box_mesh(Vec3::Zero(), Vec3(1, 1, 1));
  open.F.conservativeResize(10, 3);  // one side missing
  const fs::path in = t / "open_box.obj", out = t / "out.off";
  write_mesh(in, open);
  const RunResult r = vox("mesh '" + in.string() + "' -o '" + out.string() + "' --subdivide 1");
  EXPECT_EQ(r.status, 1);
  EXPECT_EQ(line_count(r.err), 1) << r.err;
  EXPECT_EQ(r.err.rfind("vox: error: ", 0), 0u) << r.err;
  EXPECT_NE(r.err.find("open_box.obj"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("boundary edges"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out));
  EXPECT_EQ(std::distance(fs::directory_iterator(t.path()), {}), 1);  // no temporary left
}

TEST(CliMesh, RangeErrorsReadAsTheOtherVerbs) {
  TempDir t;
  const fs::path in = t / "sphere.off";
  write_mesh(in, icosphere(Vec3::Zero(), 1.0, 1));
  const std::string mesh = "mesh '" + in.string() + "' -o '" + (t / "out.off").string() + "'";
  EXPECT_EQ(vox(mesh + " --decimate 3").err, "vox: error: --decimate: 3 is not in 4..33554432\n");
  EXPECT_EQ(vox(mesh + " --subdivide 9").err, "vox: error: --subdivide: 9 is not in 0..8\n");
}

TEST(CliMesh, TheFlagTheRefusalNamesIsAccepted) {
  // The policy's refusal of an open mesh says "pass --allow-open": vox mesh takes it, and Loop
  // subdivision of the open box gives 4x the faces with the same 4 boundary edges split in two.
  TempDir t;
  TriangleMesh open = box_mesh(Vec3::Zero(), Vec3(1, 1, 1));
  open.F.conservativeResize(10, 3);  // one side missing: 4 boundary edges
  const fs::path in = t / "open_box.obj", out = t / "out.off";
  write_mesh(in, open);
  const std::string args = "mesh '" + in.string() + "' -o '" + out.string() + "' --subdivide 1";
  const RunResult refused = vox(args);
  ASSERT_EQ(refused.status, 1);
  EXPECT_NE(refused.err.find("--allow-open"), std::string::npos) << refused.err;
  const RunResult r = vox(args + " --allow-open");
  ASSERT_EQ(r.status, 0) << r.err;
  const TriangleMesh got = read_mesh(out);
  EXPECT_EQ(got.num_faces(), 40u);
  EXPECT_EQ(validate(got).boundary_edges, 8u);
  EXPECT_EQ(got.F, subdivide_loop(open, 1).F);
}

}  // namespace
}  // namespace vox
