// SPDX-License-Identifier: GPL-3.0-or-later
// The command line's contract (README "Command line"): usage errors exit 2 with one
// "vox: error:" line naming the option, before any work and without output; --version; the
// notes a user needs (one-voxel walls, a perspective eye inside the grid); one normals default
// (`auto`: the configs' rule) for every verb.

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "support/process.hpp"
#include "vox/io/points.hpp"

namespace vox {
namespace {

namespace fs = std::filesystem;

using test::line_count;
using test::RunResult;
using test::TempDir;

RunResult vox(const std::string& args) {
  static const TempDir scratch("vox_options_test");
  return test::run_vox(args, scratch.path());
}

/// Exit 2, stderr starting with "vox: error: " and naming `what`, nothing on stdout.
void expect_usage_error(const std::string& args, const std::string& what) {
  const RunResult r = vox(args);
  EXPECT_EQ(r.status, 2) << args << "\n" << r.err;
  EXPECT_EQ(r.err.rfind("vox: error: ", 0), 0u) << args << ": " << r.err;
  EXPECT_NE(r.err.find(what), std::string::npos) << args << ": '" << what << "' not in " << r.err;
  EXPECT_EQ(line_count(r.err), 1) << r.err;  // one line, CLI11's parse errors too
  EXPECT_EQ(r.out, "") << args;
}

TEST(CliOptions, UsageErrorsExitTwoNamingTheOption) {
  const std::string s = "paper:two-spheres --res 16 ";
  expect_usage_error("visible " + s + "--ortho 0,0,1 --criterion foo", "--criterion foo");
  expect_usage_error("visible " + s + "--ortho 0,0,1 --rays 7", "--rays 7");
  expect_usage_error("visible " + s + "--ortho 0,0,1 --normals foo", "--normals foo");
  expect_usage_error("visible " + s + "--persp 1,2", "--persp 1,2");
  expect_usage_error("visible " + s + "--ortho 0,0,0", "--ortho 0,0,0");
  expect_usage_error("visible " + s, "a camera is required");
  expect_usage_error("visible " + s + "--ortho 0,0,1 --persp 0,0,3", "--persp");  // CLI11
  expect_usage_error("visible " + s + "--ortho 0,0,1 --no-such-option", "--no-such-option");
  expect_usage_error("visible " + s + "--ortho 0,0,1 --res 0", "--res");
  expect_usage_error("visible " + s + "--ortho 0,0,1 --res 40000", "--res");
  expect_usage_error("visible " + s + "--threads -1 --ortho 0,0,1", "--threads");
  expect_usage_error("run --shard 3/2", "--shard");
  expect_usage_error("no-such-verb", "");
  // was "fit_grid: 680002 voxels along axis 0 (more than 65536)...", exit 1
  expect_usage_error("check paper:two-cuboids --voxel-size 1e-6",
                     "--voxel-size 1e-06: paper:two-cuboids: ");
  // was "unknown mesh file extension ''", exit 1
  expect_usage_error(
      "check paper:two-sphere",
      "paper:two-sphere: no such built-in scene (paper:two-spheres, paper:two-cuboids)");
}

TEST(CliOptions, NumericRangesAreStatedReadably) {
  // CLI11's own checks printed "Value -1 not in range 0.000000 to 1797693...": the largest
  // double written out in full.
  const std::string s = "paper:two-spheres --res 16 --ortho 0,0,1 ";
  expect_usage_error("compare " + s + "--tau-image -1", "--tau-image: -1 is not >= 0");
  expect_usage_error("compare " + s + "--tau-depth x", "--tau-depth: x is not a number");
  expect_usage_error("visible " + s + "--voxel-size -1", "--voxel-size: -1 is not > 0");
  expect_usage_error("visible " + s + "--voxel-size 0", "--voxel-size: 0 is not > 0");
  expect_usage_error("visible " + s + "--res abc", "--res: abc is not an integer (1..32768)");
  expect_usage_error("visible " + s + "--res 40000", "--res: 40000 is not in 1..32768");
  expect_usage_error("compare " + s + "--pixels-per-voxel 100", "100 is not in 0.05..16");
  expect_usage_error("render " + s + "-o r.png --size 10", "--size: 10 is not in 16..8192");
  expect_usage_error("render " + s + "-o r.png --splat 0", "--splat: 0 is not in 0.1..64");
  expect_usage_error("check paper:two-spheres --examples -1", "--examples: -1 is not in 0..1000");
  expect_usage_error("export paper:two-spheres -o x.ply --object 1.5",
                     "--object: 1.5 is not an integer (0..65535)");
  for (const std::string& args :
       {"visible " + s + "--tau-image -1", "compare " + s + "--min-inside -2"}) {
    const RunResult r = vox(args);
    EXPECT_EQ(r.err.find("179769"), std::string::npos) << r.err;
  }
  const RunResult h = vox("render --help");
  EXPECT_NE(h.out.find("INT in [16 - 8192]"), std::string::npos) << h.out;
  EXPECT_NE(h.out.find("NONNEGATIVE"), std::string::npos);
}

TEST(CliOptions, OutputPathsCheckedBeforeWork) {
  TempDir t;
  // A grid of 1024^3 would take seconds to load: the refusal comes first, and writes nothing.
  const std::string s = "paper:two-spheres --res 1024 --ortho 0,0,1 ";
  expect_usage_error("visible " + s + "-o '" + (t / "no/such/dir/p.ply").string() + "'",
                     "does not exist");
  expect_usage_error("visible " + s + "-o '" + (t / "p.xyz").string() + "'", ".xyz");
  expect_usage_error("visible " + s + "-o '" + t.path().string() + "'", "");
  // /proc takes no new files, even from root (for whom access(W_OK) says yes).
  expect_usage_error("voxelize " + s.substr(0, s.find("--ortho")) + "-o /proc/x.vol",
                     "folder /proc is not writable");
  EXPECT_TRUE(fs::is_empty(t.path()));
}

TEST(CliOptions, ARefusedMergeLeavesNoOutputFolder) {
  TempDir t;
  const fs::path out = t / "merged" / "deeper";
  const RunResult r = vox("merge '" + out.string() + "' '" + (t / "no-shard").string() + "'");
  EXPECT_EQ(r.status, 1) << r.err;
  EXPECT_NE(r.err.find("no-shard/meta.json: not found"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(t / "merged"));
  // A folder that was there before stays.
  fs::create_directories(t / "kept");
  EXPECT_EQ(vox("merge '" + (t / "kept").string() + "' '" + (t / "no-shard").string() + "'").status,
            1);
  EXPECT_TRUE(fs::is_directory(t / "kept"));
  // A shard given twice: the merge has made OUT/images/ before it finds the duplicate cell.
  const fs::path cfg = t / "b.yaml", shard = t / "shard";
  test::write_bytes(cfg,
                    "name: b\nscene: paper:two-cuboids\ngrid: {resolution: 8}\n"
                    "cameras: [{ortho: [0, 0, -1]}]\n");
  ASSERT_EQ(
      vox("run '" + cfg.string() + "' --out '" + shard.string() + "' --no-plots --quiet").status,
      0);
  const RunResult d = vox("merge '" + (t / "m2").string() + "' '" + shard.string() + "' '" +
                          shard.string() + "' --no-plots");
  EXPECT_EQ(d.status, 1) << d.err;
  EXPECT_NE(d.err.find("appears in two shards"), std::string::npos) << d.err;
  EXPECT_FALSE(fs::exists(t / "m2"));
  // An OUT that existed keeps nothing of a refused merge (images are copied after the checks).
  fs::create_directories(t / "m3");
  EXPECT_EQ(vox("merge '" + (t / "m3").string() + "' '" + shard.string() + "' '" + shard.string() +
                "' --no-plots")
                .status,
            1);
  EXPECT_TRUE(fs::is_empty(t / "m3"));
  // -q is the short --quiet of run, as of every scene verb.
  EXPECT_EQ(vox("run '" + cfg.string() + "' --out '" + shard.string() + "' --no-plots -q").status,
            0);
}

TEST(CliOptions, ARefusedConjectureMergeLeavesNoOutputFolder) {
  TempDir t;
  const std::string study =
      std::string(VOX_SOURCE_DIR) + "/experiments/configs/conjecture/canonical.yaml";
  const fs::path out = t / "cj" / "merged";
  RunResult r = vox("conjecture '" + study + "' --merge '" + (t / "nothere").string() +
                    "' --out '" + out.string() + "'");
  EXPECT_EQ(r.status, 1) << r.err;
  EXPECT_FALSE(fs::exists(t / "cj"));
  // `--merge --out X` (no folder before the option): --out is not taken as a shard folder.
  r = vox("conjecture '" + study + "' --merge --out '" + out.string() + "'");
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("--merge --out: a shard folder, not an option"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(t / "cj"));
}

TEST(CliOptions, MeshReferenceOfAVolumeRefusedBeforeWork) {
  TempDir t;
  const fs::path vol = t / "s.vol";
  ASSERT_EQ(vox("voxelize paper:two-spheres --res 12 -q -o '" + vol.string() + "'").status, 0);
  expect_usage_error("visible '" + vol.string() + "' --ortho 0,0,1 --reference mesh",
                     "--reference mesh");
  EXPECT_EQ(vox("visible '" + vol.string() + "' --ortho 0,0,1 --reference cubes").status, 0);
  // --normals true / true:phong of a volume: exit 2 naming the option (was exit 1, "normals
  // 'true' need the source mesh").
  for (const std::string n : {"true", "true:phong"})
    expect_usage_error("compare '" + vol.string() + "' --ortho 0,0,1 --normals " + n,
                       "--normals " + n + ": ");
  EXPECT_EQ(vox("compare '" + vol.string() + "' --ortho 0,0,1 --normals tw").status, 0);
}

TEST(CliOptions, VersionAndHelpExitZero) {
  const RunResult v = vox("--version");
  EXPECT_EQ(v.status, 0);
  EXPECT_EQ(v.out.rfind("vox 0.", 0), 0u) << v.out;
  EXPECT_NE(v.out.find("CGAL"), std::string::npos) << v.out;
  const RunResult h = vox("visible --help");
  EXPECT_EQ(h.status, 0);
  EXPECT_NE(h.out.find("world units"), std::string::npos);  // --persp says its units
  EXPECT_NE(h.out.find("mixed-6s"), std::string::npos);
  EXPECT_NE(h.out.find("UX,UY,UZ]"), std::string::npos);  // the 6-number --ortho
  // view writes .htm as well as .html (check_output_path's list); the help says both
  EXPECT_NE(vox("view --help").out.find("Output page (.html or .htm)"), std::string::npos);
  // render --size is not exact (513 x 280 for spot at 64^3): the help says so
  EXPECT_NE(vox("render --help").out.find("within a few"), std::string::npos);
}

/// An OFF box [0,1]^2 x [0,t].
std::string box_off(double t) {
  return "OFF\n8 12 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n0 0 " + std::to_string(t) + "\n1 0 " +
         std::to_string(t) + "\n1 1 " + std::to_string(t) + "\n0 1 " + std::to_string(t) +
         "\n3 0 2 1\n3 0 3 2\n3 4 5 6\n3 4 6 7\n3 0 1 5\n3 0 5 4\n3 1 2 6\n3 1 6 5\n3 2 3 7\n"
         "3 2 7 6\n3 3 0 4\n3 3 4 7\n";
}

TEST(CliOptions, ThinWallsNoteSuggestsAHigherResolution) {
  TempDir t;
  // At --res 32 the plate 0.6 h thick is one voxel thick (its centre is a voxel centre): every
  // surface point has both z-neighbours outside. A cube has no such point.
  const fs::path plate = t / "plate.off", cube = t / "cube.off";
  test::write_bytes(plate, box_off(0.6 / 32));
  test::write_bytes(cube, box_off(1.0));
  const RunResult p = vox("check '" + plate.string() + "' --res 32");
  ASSERT_EQ(p.status, 0) << p.err;
  EXPECT_NE(p.out.find("note: 100 % of the surface points lie on walls one voxel thick"),
            std::string::npos)
      << p.out;
  EXPECT_NE(p.out.find("higher --res"), std::string::npos);
  const RunResult c = vox("check '" + cube.string() + "' --res 32");
  ASSERT_EQ(c.status, 0) << c.err;
  EXPECT_EQ(c.out.find("one voxel thick"), std::string::npos) << c.out;
}

TEST(CliOptions, PerspectiveEyeInsideTheGridIsNoted) {
  TempDir t;
  // At --res 16 the grid box of Fig. 6's spheres is [0.075, 0.93] x [0.1, 0.89] x [0.04, 0.98]
  // (origin minus half a voxel); (0.11, 0.13, 0.07) is in its corner, outside both spheres;
  // (0.5, 0.5, 3) is outside the box.
  const RunResult in = vox("visible paper:two-spheres --res 16 --persp 0.11,0.13,0.07");
  ASSERT_EQ(in.status, 0) << in.err;
  EXPECT_NE(in.out.find("note: the --persp eye"), std::string::npos) << in.out;
  // An eye at the origin is valid (checked before loading against two look-ats, then looking
  // at the grid centre).
  EXPECT_EQ(vox("visible paper:two-spheres --res 16 --persp 0,0,0").status, 0);
  const RunResult out = vox("visible paper:two-spheres --res 16 --persp 0.5,0.5,3");
  ASSERT_EQ(out.status, 0) << out.err;
  EXPECT_EQ(out.out.find("note: the --persp eye"), std::string::npos) << out.out;
}

TEST(CliOptions, NotesGoToStderrWhenStdoutHoldsTheJson) {
  TempDir t;
  // compare --json -: the eye note used to precede the JSON on stdout (not parseable).
  const RunResult c = vox("compare paper:two-spheres --res 16 --persp 0.11,0.13,0.07 --json -");
  ASSERT_EQ(c.status, 0) << c.err;
  EXPECT_EQ(c.out.rfind("{", 0), 0u) << c.out.substr(0, 200);
  EXPECT_EQ(c.out.find("note:"), std::string::npos);
  EXPECT_NE(c.err.find("note: the --persp eye"), std::string::npos) << c.err;
  // check --json -: the scene layer's notes (here a one-voxel wall) on stderr, not dropped.
  const fs::path plate = t / "plate.off";
  test::write_bytes(plate, box_off(0.6 / 32));
  const RunResult k = vox("check '" + plate.string() + "' --res 32 --json -");
  ASSERT_EQ(k.status, 0) << k.err;
  EXPECT_EQ(k.out.rfind("{", 0), 0u) << k.out.substr(0, 200);
  EXPECT_NE(k.err.find("note: 100 % of the surface points lie on walls one voxel thick"),
            std::string::npos)
      << k.err;
}

TEST(CliOptions, StatsOnEverySceneVerbAndOnStderrUnderJsonDash) {
  TempDir t;
  // compare, render, convert, export and view took --stats and printed nothing.
  const std::string s = "paper:two-spheres --res 12 --stats ";
  const std::string cam = "--ortho 0,0,1 ";
  for (const std::string& args :
       {"voxelize " + s + "-o '" + (t / "a.vol").string() + "'", "check " + s, "visible " + s + cam,
        "compare " + s + cam, "render " + s + cam + "-o '" + (t / "a.png").string() + "'",
        "convert " + s + "'" + (t / "b.vol").string() + "'",
        "export " + s + "-o '" + (t / "a.off").string() + "'",
        "view " + s + cam + "-o '" + (t / "a.html").string() + "'"}) {
    const RunResult r = vox(args);
    ASSERT_EQ(r.status, 0) << args << "\n" << r.err;
    EXPECT_NE(r.out.find("stats: total"), std::string::npos) << args << "\n" << r.out;
  }
  for (const std::string& args : {"compare " + s + cam + "--json -", "check " + s + "--json -"}) {
    const RunResult r = vox(args);
    ASSERT_EQ(r.status, 0) << args << "\n" << r.err;
    EXPECT_EQ(r.out.rfind("{", 0), 0u) << args;
    EXPECT_EQ(r.out.find("stats:"), std::string::npos) << args;
    EXPECT_NE(r.err.find("stats: total"), std::string::npos) << args << "\n" << r.err;
  }
}

TEST(CliOptions, AnEmptyRequireListIsAUsageError) {
  // It used to turn --strict off silently (exit 0 where --strict alone exits 1).
  expect_usage_error("check paper:two-spheres --res 16 --strict --require ''", "--require ''");
  expect_usage_error("check paper:two-spheres --res 16 --require ,", "names no check");
}

TEST(CliOptions, NormalsDefaultIsTheConfigsRule) {
  TempDir t;
  auto ply = [&](const std::string& scene, const std::string& normals, const std::string& name) {
    const fs::path p = t / name;
    const RunResult r = vox("visible " + scene + " --res 16 --ortho 0.3,0.2,-1 " + normals +
                            " -o '" + p.string() + "'");
    EXPECT_EQ(r.status, 0) << r.err;
    return read_points_ply(p);
  };
  auto same_normals = [](const PointsPly& a, const PointsPly& b) {
    if (a.normals.size() != b.normals.size() || a.normals.empty()) return false;
    for (std::size_t n = 0; n < a.normals.size(); ++n)
      if (a.normals[n] != b.normals[n]) return false;
    return true;
  };
  // Built-in scene (source geometry): auto = true.
  const PointsPly a = ply("paper:two-spheres", "", "a.ply");
  EXPECT_TRUE(same_normals(a, ply("paper:two-spheres", "--normals true", "b.ply")));
  EXPECT_FALSE(same_normals(a, ply("paper:two-spheres", "--normals tw:r=2", "c.ply")));
  // Volume file (no geometry): auto = tw:r=2,win=cube,w=one.
  const fs::path vol = t / "s.vol";
  ASSERT_EQ(vox("voxelize paper:two-spheres --res 16 -q -o '" + vol.string() + "'").status, 0);
  const std::string v = "'" + vol.string() + "'";
  EXPECT_TRUE(same_normals(ply(v, "", "d.ply"), ply(v, "--normals tw:r=2", "e.ply")));
}

}  // namespace
}  // namespace vox
