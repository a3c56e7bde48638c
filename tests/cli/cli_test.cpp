// SPDX-License-Identifier: GPL-3.0-or-later
// End-to-end tests of the `vox` program: bad input gives one clear line and no output file;
// good input produces files that read back to what the library computes.

#include <gtest/gtest.h>

#include <sys/wait.h>
#include <nlohmann/json.hpp>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "support/process.hpp"
#include "support/shared_meshes.hpp"
#include "vox/io/points.hpp"
#include "vox/io/volume.hpp"
#include "vox/render/image.hpp"

namespace vox {
namespace {

namespace fs = std::filesystem;

using test::line_count;
using test::RunResult;
using test::TempDir;
using test::write_bytes;

/// Run the vox program with arguments (shell-quoted by the caller), capturing both streams.
RunResult vox(const std::string& args) {
  static const TempDir scratch("vox_cli_test");
  return test::run_vox(args, scratch.path());
}

std::size_t file_count(const fs::path& dir) {
  return static_cast<std::size_t>(std::distance(fs::directory_iterator(dir), {}));
}

/// One error line naming `what`, non-zero exit, no output written.
void expect_clean_failure(const std::string& input, const std::string& what) {
  TempDir t;
  const fs::path out = t / "scene.vol";
  const RunResult r = vox("voxelize '" + input + "' --res 16 -o '" + out.string() + "'");
  EXPECT_NE(r.status, 0) << input;
  EXPECT_EQ(line_count(r.err), 1) << r.err;
  EXPECT_NE(r.err.find(what), std::string::npos)
      << "error does not name '" << what << "': " << r.err;
  EXPECT_FALSE(fs::exists(out));
  EXPECT_EQ(file_count(t.path()), 0u) << "a temporary file was left behind";
}

TEST(CliBadInput, MissingPath) {
  expect_clean_failure("/nonexistent/mesh.obj", "/nonexistent/mesh.obj");
}

TEST(CliBadInput, UnknownExtension) {
  TempDir t;
  write_bytes(t / "mesh.xyz", "1 2 3\n");
  expect_clean_failure((t / "mesh.xyz").string(), "mesh.xyz");
}

TEST(CliBadInput, EmptyFile) {
  TempDir t;
  write_bytes(t / "empty.off", "");
  expect_clean_failure((t / "empty.off").string(), "empty.off");
}

TEST(CliBadInput, TruncatedFile) {
  TempDir t;
  write_bytes(t / "cut.off", "OFF\n8 12 0\n0 0 0\n1 0 0\n1 1 0\n");
  expect_clean_failure((t / "cut.off").string(), "cut.off");
}

TEST(CliBadInput, NanCoordinates) {
  TempDir t;
  write_bytes(t / "nan.obj",
              "v 0 0 0\nv 1 0 0\nv 0 nan 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 2 3 4\nf 3 1 4\n");
  expect_clean_failure((t / "nan.obj").string(), "nan.obj");
}

TEST(CliBadInput, SharedBadMeshes) {
  if (!test::have_shared_meshes())
    GTEST_SKIP() << "shared meshes not found at " << VOX_SHARED_MESHES;
  int n = 0;
  for (const fs::path& path : test::bad_shared_meshes()) {
    const std::string name = path.filename().string();
    SCOPED_TRACE(name);
    expect_clean_failure(path.string(), name);
    ++n;
  }
  EXPECT_GE(n, 5);
}

TEST(CliBadInput, OpenMeshAcceptedWithExplicitOption) {
  const fs::path mesh = fs::path(VOX_SHARED_MESHES) / "bad_open_cube_no_bottom.obj";
  if (!fs::exists(mesh)) GTEST_SKIP() << "shared meshes not found";
  TempDir t;
  const RunResult r = vox("voxelize '" + mesh.string() + "' --res 16 --allow-open -o '" +
                          (t / "s.vol").string() + "'");
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("--allow-open"), std::string::npos) << "report must say what it did";
  EXPECT_TRUE(fs::exists(t / "s.vol"));
}

TEST(CliBadInput, ImpossibleCamera) {
  TempDir t;
  const fs::path out = t / "p.ply";
  for (const std::string cam : {"--ortho 0,0,0", "--ortho 1,nan,0", "--ortho 1,2",
                                "--persp 0.4,0.42,0.35"}) {  // last: inside the far sphere
    const RunResult r =
        vox("visible paper:two-spheres --res 24 " + cam + " -o '" + out.string() + "'");
    EXPECT_NE(r.status, 0) << cam;
    EXPECT_EQ(line_count(r.err), 1) << cam << ": " << r.err;
    EXPECT_FALSE(fs::exists(out));
  }
}

TEST(CliBadInput, BadOptionValues) {
  for (const std::string args : {"visible paper:two-spheres --ortho 0,0,-1 --criterion nope",
                                 "visible paper:two-spheres --ortho 0,0,-1 --rays 7",
                                 "visible paper:two-spheres --ortho 0,0,-1 --normals tw:r=-1",
                                 "visible paper:two-spheres", "check paper:none"}) {
    const RunResult r = vox(args);
    EXPECT_NE(r.status, 0) << args;
    EXPECT_FALSE(r.err.empty()) << args;
  }
}

TEST(CliVoxelize, WritesVolumeThatReadsBack) {
  TempDir t;
  write_bytes(t / "box.off",
              "OFF\n8 12 0\n0 0 0\n4 0 0\n4 4 0\n0 4 0\n0 0 4\n4 0 4\n4 4 4\n0 4 4\n"
              "3 0 2 1\n3 0 3 2\n3 4 5 6\n3 4 6 7\n3 0 1 5\n3 0 5 4\n"
              "3 2 3 7\n3 2 7 6\n3 1 2 6\n3 1 6 5\n3 0 4 7\n3 0 7 3\n");
  const RunResult r = vox("voxelize '" + (t / "box.off").string() + "' --voxel-size 0.5 -o '" +
                          (t / "box.vol").string() + "'");
  ASSERT_EQ(r.status, 0) << r.err;
  const Scene s = read_vol(t / "box.vol");
  ASSERT_EQ(s.objects.size(), 1u);
  // Oracle: exactly the voxel centres in the closed box [0,4]^3 belong to the object.
  const GridSpec& g = s.spec();
  EXPECT_DOUBLE_EQ(g.h, 0.5);
  std::size_t expected = 0;
  for (std::size_t v = 0; v < g.size(); ++v) {
    const Vec3 w = g.world(g.coord(v));
    const bool in = (w.array() >= 0.0).all() && (w.array() <= 4.0).all();
    expected += in;
    EXPECT_EQ(s.ids[v] != 0, in) << w.transpose();
  }
  EXPECT_EQ(s.objects[0].voxels, expected);
  EXPECT_GE(expected, 512u);
}

TEST(CliVisible, PlyHasOneRowPerSurfacePointAndConsistentStates) {
  TempDir t;
  const fs::path out = t / "p.ply";
  const RunResult r = vox("visible paper:two-spheres --res 40 --ortho 0,0,-1 --normals true -o '" +
                          out.string() + "'");
  ASSERT_EQ(r.status, 0) << r.err;
  const PointsPly p = read_points_ply(out);
  ASSERT_GT(p.points.size(), 100u);
  std::size_t visible = 0;
  for (std::size_t n = 0; n < p.points.size(); ++n) {
    const auto& v = p.visibility[n];
    if (p.normals[n].z() < -1e-6) {  // viewer at +z: clearly back-facing
      EXPECT_EQ(v.state, PointState::BackFacing);
    }
    if (v.state == PointState::Visible) ++visible;
    const bool has_blocker = v.blocker.i >= 0;
    EXPECT_EQ(has_blocker,
              v.state == PointState::OccludedInside || v.state == PointState::OccludedSurface);
    const Vec3 w = p.spec.world(p.points.points[n]);
    EXPECT_NEAR(w.x(), p.spec.origin.x() + p.spec.h * p.points.points[n].i, 1e-12);
  }
  EXPECT_GT(visible, 50u);
  EXPECT_NE(r.out.find("visible"), std::string::npos);
  // ASCII and binary files carry the same data.
  const RunResult r2 =
      vox("visible paper:two-spheres --res 40 --ortho 0,0,-1 --normals true --ascii -o '" +
          (t / "a.ply").string() + "'");
  ASSERT_EQ(r2.status, 0) << r2.err;
  const PointsPly a = read_points_ply(t / "a.ply");
  ASSERT_EQ(a.points.size(), p.points.size());
  for (std::size_t n = 0; n < a.points.size(); ++n) {
    EXPECT_EQ(a.points.points[n], p.points.points[n]);
    EXPECT_EQ(a.visibility[n].state, p.visibility[n].state);
    EXPECT_EQ(a.visibility[n].blocker, p.visibility[n].blocker);
    EXPECT_EQ(a.normals[n], p.normals[n]);
  }
}

TEST(CliCheck, ReportsEveryCheckAsJson) {
  const RunResult r = vox("check paper:two-cuboids --res 20 --json -");
  ASSERT_EQ(r.status, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_TRUE(j.at("scene").is_string());
  ASSERT_EQ(j.at("objects").size(), 2u);  // the two cuboids
  std::string names;                      // "name name ..."
  for (const auto& c : j["objects"][0].at("checks")) {
    names += c.at("name").get<std::string>() + " ";
    EXPECT_TRUE(c.at("pass").is_boolean());
    EXPECT_LE(c.at("failed").get<std::size_t>(), c.at("tested").get<std::size_t>());
  }
  for (const char* name : {"o6_connected", "s26_touches_inside", "s6_touches_inside",
                           "separating(6)", "mr(26,6)", "mr(6,26)", "well_composed", "tunnels26"})
    EXPECT_NE(names.find(name), std::string::npos) << name;  // well_composed(O), (I)
}

TEST(CliCompare, JsonMetricsAreConsistentWithThePointFile) {
  TempDir t;
  const std::string view = " --res 32 --ortho 0,0,-1 --normals true --criterion tangent";
  const RunResult r = vox("compare paper:two-spheres" + view + " --reference cubes --json '" +
                          (t / "m.json").string() + "'");
  ASSERT_EQ(r.status, 0) << r.err;
  std::ifstream in(t / "m.json");
  const nlohmann::json js = nlohmann::json::parse(in);
  EXPECT_EQ(js.at("reference"), "cubes");
  const nlohmann::json& m = js.at("metrics");
  for (const char* key : {"tp", "fp", "intrusions", "coverage", "gaps"})
    EXPECT_TRUE(m.contains(key)) << key;
  EXPECT_TRUE(m.at("coverage").contains("median"));
  // The visible count in the metrics equals the count of state 3 in `vox visible`'s file.
  const RunResult v =
      vox("visible paper:two-spheres" + view + " -o '" + (t / "p.ply").string() + "'");
  ASSERT_EQ(v.status, 0) << v.err;
  const PointsPly p = read_points_ply(t / "p.ply");
  std::size_t visible = 0;
  for (const auto& x : p.visibility) visible += x.state == PointState::Visible;
  EXPECT_EQ(m.at("visible"), visible) << js.dump(2);
}

TEST(CliRender, PanelPngDecodesAndHasBothImages) {
  TempDir t;
  const fs::path a = t / "points.png", b = t / "panel.png";
  ASSERT_EQ(vox("render paper:two-spheres --res 32 --ortho 0,0,-1 -o '" + a.string() + "'").status,
            0);
  const RunResult r =
      vox("render paper:two-spheres --res 32 --ortho 0,0,-1 --image panel "
          "--reference cubes -o '" +
          b.string() + "'");
  ASSERT_EQ(r.status, 0) << r.err;
  const RgbImage pa = read_png(a), pb = read_png(b);
  EXPECT_GT(pb.width, 2 * pa.width);  // two panels side by side
  std::size_t coloured = 0;
  for (int y = 0; y < pa.height; ++y)
    for (int x = 0; x < pa.width; ++x) coloured += pa.at(x, y) != Rgb{255, 255, 255};
  EXPECT_GT(coloured, 200u);  // the spheres cover a good part of the 34 x 34 view
}

}  // namespace
}  // namespace vox
