// SPDX-License-Identifier: GPL-3.0-or-later
// End-to-end tests of the `vox` program's outputs: every writer takes its format from the
// extension or refuses it before any work (exit 2, "vox: error:", the option named, no file
// written); voxelize writes every volume format with the same labels; check's summary line,
// --strict and --json FILE|-; render's default size, crop check and legend.

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

#include "support/process.hpp"
#include "vox/io/volume.hpp"
#include "vox/render/image.hpp"
#include "vox/render/render.hpp"
#include "vox/scene/load.hpp"

namespace vox {
namespace {

namespace fs = std::filesystem;

using test::RunResult;
using test::slurp;
using test::TempDir;

RunResult vox(const std::string& args) {
  static const TempDir scratch("vox_outputs_test");
  return test::run_vox(args, scratch.path());
}

/// `p` in single quotes (appends: GCC 12 warns falsely (-Wrestrict) on "literal" + string).
std::string q(const fs::path& p) {
  std::string s = "'";
  s += p.string();
  s += '\'';
  return s;
}

std::size_t file_count(const fs::path& dir) {
  return static_cast<std::size_t>(std::distance(fs::directory_iterator(dir), {}));
}

/// A scene on an n^3 grid (h = 1, origin 0) whose object 1 is the voxels `in` accepts.
template <class F>
Scene make_scene(int n, F&& in) {
  GridSpec g;
  g.dims = {n, n, n};
  Scene s;
  s.ids = IdGrid(g, 0);
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i)
        if (in(i, j, k)) s.ids[g.linear({i, j, k})] = 1;
  s.recount();
  return s;
}

/// The cube [2, 6]^3 in a 9^3 grid: at border 6 its S is a (6,26)-surface (mr(6,26),
/// separating(26) pass; s6_touches_inside fails at the edges; tests/surface/checks_test.cpp).
Scene thick_cube() {
  return make_scene(9, [](int i, int j, int k) {
    return i >= 2 && i <= 6 && j >= 2 && j <= 6 && k >= 2 && k <= 6;
  });
}

/// A one-voxel-thick sheet z = 4 over [1, 7]^2: every voxel is a surface point, I is empty.
Scene sheet() {
  return make_scene(
      9, [](int i, int j, int k) { return k == 4 && i >= 1 && i <= 7 && j >= 1 && j <= 7; });
}

/// The folder of inputs a test writes (kept apart from the output folder).
struct Inputs {
  TempDir dir{"vox_outputs_in"};
  fs::path cube = dir / "cube.vol";
  fs::path flat = dir / "sheet.vol";
  Inputs() {
    write_volume(cube, thick_cube());
    write_volume(flat, sheet());
  }
};

const Inputs& inputs() {
  static const Inputs in;
  return in;
}

// --- refusals before work ------------------------------------------------------------------

struct Refusal {
  std::string args;               ///< with @ for the output folder and VOL for a volume input
  std::vector<std::string> says;  ///< the error names these (the option first)
};

std::string expand(std::string s, const fs::path& out) {
  for (std::size_t p; (p = s.find('@')) != std::string::npos;) s.replace(p, 1, out.string());
  for (std::size_t p; (p = s.find("VOL")) != std::string::npos;) s.replace(p, 3, q(inputs().cube));
  return s;
}

TEST(CliOutputs, RefusalsExitTwoNameTheOptionAndWriteNothing) {
  // --res 2048 on the two spheres is seconds of voxelizing and gigabytes: the refusals come first.
  const std::string big = " paper:two-spheres --res 2048";
  const std::string cam = " --ortho 0,0,-1";
  const std::vector<Refusal> cases = {
      {"voxelize" + big + " -o @/x.xyz", {"-o", ".xyz", ".vol, .binvox, .nrrd, .vti, .raw"}},
      {"voxelize" + big + " -o @/mesh.nrrd.txt", {"-o", ".txt"}},
      {"voxelize" + big + " -o @/nodir/x.vol", {"-o", "does not exist"}},
      {"voxelize" + big + " -o @/x.raw --compress", {"--compress", ".raw", ".vol, .nrrd, .vti"}},
      {"voxelize" + big + " -o @/x.binvox --compress", {"--compress", ".binvox"}},
      {"convert" + big + " @/x.stl", {"OUT", ".stl"}},
      {"convert" + big + " @/x.dat --format binvox --compress", {"--compress", ".binvox"}},
      {"export" + big + " -o @/x.stl", {"-o", ".stl", ".off, .obj, .ply"}},
      {"export" + big + " -o @/nodir/x.ply", {"-o", "does not exist"}},
      {"export" + big + " --color state -o @/x.ply", {"--color state", "camera"}},
      {"compare" + big + cam + " --json @/m.txt", {"--json", ".txt", ".json"}},
      {"compare VOL --reference mesh" + cam + " --json @/m.json", {"--reference mesh", "volume"}},
      {"compare" + big, {"camera", "--ortho"}},
      {"render" + big + cam + " -o @/r.jpg", {"-o", ".jpg", ".png"}},
      {"render VOL --reference mesh" + cam + " -o @/r.png", {"--reference mesh", "volume"}},
      {"render" + big + cam + " --crop 0,0,0,4,2 -o @/r.png", {"--crop 0,0,0,4,2"}},
      {"render" + big + cam + " --size 300 --pixels-per-voxel 2 -o @/r.png",
       {"--pixels-per-voxel", "--size"}},
      {"view" + big + cam + " -o @/v.pdf", {"-o", ".pdf", ".html"}},
      {"check" + big + " --json @/r.csv", {"--json", ".csv"}},
      {"check" + big + " --require nope --strict", {"--require nope", "mr(6,26)"}},
      // After loading (the image size and the object ids need the scene), before the work.
      {"render paper:two-spheres --res 16" + cam + " --crop 10,10,600,4,2 -o @/r.png",
       {"--crop 10,10,600,4,2", "pixel image"}},
      {"export paper:two-spheres --res 12 --object 99 -o @/x.ply", {"--object 99", "ids 1, 2"}},
  };
  for (const auto& c : cases) {
    TempDir out("vox_outputs_out");
    const std::string args = expand(c.args, out.path());
    SCOPED_TRACE(args);
    const RunResult r = vox(args);
    EXPECT_EQ(r.status, 2) << r.err;
    EXPECT_EQ(r.err.rfind("vox: error: ", 0), 0u) << r.err;
    for (const auto& s : c.says) EXPECT_NE(r.err.find(s), std::string::npos) << r.err;
    EXPECT_EQ(file_count(out.path()), 0u) << "an output was written";
  }
}

// --- volumes -------------------------------------------------------------------------------

TEST(CliOutputs, VoxelizeWritesEveryVolumeFormatWithTheLabelsOfTheVolRoute) {
  TempDir t("vox_outputs_vox");
  // Oracle: the scene layer's voxelization of the same source in this process.
  LoadOptions lo;
  lo.resolution = 20;
  const LoadedScene want = load_scene(std::vector<std::string>{"paper:two-cuboids"}, lo);
  const Scene& ws = want.dense().scene;
  ASSERT_EQ(ws.objects.size(), 2u);
  for (const char* name : {"a.vol", "a.nrrd", "a.vti", "a.raw", "z.vol", "z.nrrd", "z.vti"}) {
    SCOPED_TRACE(name);
    const bool z = name[0] == 'z';
    const RunResult r =
        vox("voxelize paper:two-cuboids --res 20 -o " + q(t / name) + (z ? " --compress" : ""));
    ASSERT_EQ(r.status, 0) << r.err;
    const Volume v = read_volume(t / name);
    EXPECT_EQ(v.format, *volume_format_from_extension(name));
    EXPECT_EQ(v.scene.ids, ws.ids);  // values, dims, origin and h
    EXPECT_EQ(v.scene.objects.size(), 2u);
    EXPECT_NE(r.out.find("wrote " + (t / name).string() + " (" + to_string(v.format)),
              std::string::npos)
        << r.out;
  }
  // The NRRD says its byte order (docs/formats.md), also for one-byte samples.
  EXPECT_NE(slurp(t / "a.nrrd").find("\nendian: little\n"), std::string::npos);
  // Compression is real where it is accepted.
  EXPECT_LT(fs::file_size(t / "z.vti"), fs::file_size(t / "a.vti") / 2);
  EXPECT_NE(slurp(t / "z.vti").find("compressor=\"vtkZLibDataCompressor\""), std::string::npos);
  EXPECT_NE(slurp(t / "z.nrrd").find("encoding: gzip"), std::string::npos);
  // binvox pads to a cube; its voxels are those of the other routes, shifted by nothing.
  ASSERT_EQ(vox("voxelize paper:two-cuboids --res 20 -o " + q(t / "a.binvox")).status, 0);
  const Volume b = read_volume(t / "a.binvox");
  const GridSpec& g = ws.spec();
  for (std::size_t n = 0; n < g.size(); ++n)
    ASSERT_EQ(b.scene.ids[b.scene.spec().linear(g.coord(n))], ws.ids[n]);
}

TEST(CliOutputs, NrrdEndianIsCheckedWhenPresent) {
  TempDir t("vox_outputs_nrrd");
  const std::string head =
      "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 2 1 1\nencoding: raw\nendian: ";
  test::write_bytes(t / "ok.nrrd", head + "big\n\n" + std::string("\x01\x00", 2));
  EXPECT_EQ(read_volume(t / "ok.nrrd").scene.objects.size(), 1u);
  test::write_bytes(t / "bad.nrrd", head + "middle\n\n" + std::string("\x01\x00", 2));
  const std::string e = test::error_of<IoError>([&] { read_volume(t / "bad.nrrd"); });
  EXPECT_NE(e.find("bad endian"), std::string::npos) << e;
}

// --- check ---------------------------------------------------------------------------------

TEST(CliCheck, SummaryLineCountsTheChecksOfTheReport) {
  const RunResult j = vox("check " + q(inputs().cube) + " --json -");
  ASSERT_EQ(j.status, 0) << j.err;
  const nlohmann::json js = nlohmann::json::parse(j.out);  // stdout is the JSON alone
  std::size_t checks = 0, passed = 0;
  for (const auto& o : js.at("objects"))
    for (const auto& c : o.at("checks")) ++checks, passed += c.at("pass").get<bool>();
  ASSERT_EQ(checks, 17u);
  const RunResult r = vox("check " + q(inputs().cube));
  ASSERT_EQ(r.status, 0) << r.err;
  // The thick cube's border-6 surface is a (6,26)-surface, not the paper's class (its edge
  // points have no 6-neighbour inside) nor a (26,6)-surface.
  const std::string want = "summary: 1 object, " + std::to_string(passed) +
                           " of 17 checks passed; surface class: dt(6,26)\n";
  EXPECT_NE(r.out.find(want), std::string::npos) << r.out;
  EXPECT_EQ(r.out.substr(r.out.size() - want.size()), want) << "the summary is the last line";
  // The sheet meets no claimed class (no inside points, not separating).
  const RunResult s = vox("check " + q(inputs().flat));
  EXPECT_NE(s.out.find("surface class: none of paper, dt(26,6), dt(6,26)"), std::string::npos)
      << s.out;
}

TEST(CliCheck, StrictExitsOneWhenARequiredCheckFails) {
  const std::string cube = "check " + q(inputs().cube);
  // --strict alone: the surface must be in one of the claimed classes. The thick cube is a
  // (6,26)-surface (5 of its 17 checks fail: the (26,6) family), so it passes ...
  RunResult r = vox(cube + " --strict");
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(r.err.empty()) << r.err;
  // ... and the sheet (no inside point, not separating) is in none: exit 1.
  r = vox("check " + q(inputs().flat) + " --strict");
  EXPECT_EQ(r.status, 1);
  EXPECT_EQ(r.err.rfind("vox: error: ", 0), 0u) << r.err;
  EXPECT_NE(r.err.find("the surface is in none of the classes paper, dt(26,6), dt(6,26)"),
            std::string::npos)
      << r.err;
  EXPECT_NE(r.out.find("summary: "), std::string::npos) << "the report is still printed";
  // --require names the checks: a (26,6) check fails on the cube.
  r = vox(cube + " --require 'o6_connected,mr(26,6)'");
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.err.find("1 of 2 checks failed (--strict): mr(26,6) (object 1)"), std::string::npos)
      << r.err;
  // The checks of its class pass: exit 0.
  r = vox(cube + " --strict --require 'o6_connected,separating(26),mr(6,26),mba_class(6,26)'");
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(r.err.empty()) << r.err;
  EXPECT_NE(r.out.find("(required: 4 of 4)"), std::string::npos) << r.out;
  // Without --strict a failing check does not change the exit code.
  EXPECT_EQ(vox(cube).status, 0);
  // The sheet has no inside point: s26_touches_inside fails at every point (--require implies
  // --strict).
  r = vox("check " + q(inputs().flat) + " --require o6_connected,s26_touches_inside");
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.err.find("1 of 2 checks failed (--strict): s26_touches_inside (object 1)"),
            std::string::npos)
      << r.err;
}

TEST(CliCheck, JsonDashIsTheJsonFileOnStdout) {
  TempDir t("vox_outputs_json");
  const RunResult a = vox("check paper:two-cuboids --res 20 --json -");
  ASSERT_EQ(a.status, 0) << a.err;
  const RunResult b = vox("check paper:two-cuboids --res 20 --json " + q(t / "r.json"));
  ASSERT_EQ(b.status, 0) << b.err;
  EXPECT_EQ(a.out, slurp(t / "r.json"));  // byte for byte: one document, one line
  EXPECT_EQ(std::count(a.out.begin(), a.out.end(), '\n'), 1);
  // The file route keeps the text report on stdout.
  EXPECT_NE(b.out.find("summary: 2 objects"), std::string::npos) << b.out;
  EXPECT_NE(b.out.find("wrote " + (t / "r.json").string()), std::string::npos) << b.out;
  const nlohmann::json j = nlohmann::json::parse(a.out);
  for (const char* key : {"scene", "border", "dims", "objects"}) EXPECT_TRUE(j.contains(key));
  EXPECT_EQ(j.at("objects").size(), 2u);
}

// --- compare -------------------------------------------------------------------------------

TEST(CliCompare, VolumesDefaultToTheCubeReferenceAndJsonDashIsStdout) {
  const RunResult r = vox("compare " + q(inputs().cube) + " --ortho 0,0,-1 --json -");
  ASSERT_EQ(r.status, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);  // stdout is the JSON alone
  EXPECT_EQ(j.at("reference"), "cubes");
  // A mesh source still defaults to its meshes.
  const RunResult m = vox("compare paper:two-spheres --res 16 --ortho 0,0,-1 --json -");
  ASSERT_EQ(m.status, 0) << m.err;
  EXPECT_EQ(nlohmann::json::parse(m.out).at("reference"), "mesh");
}

// --- render --------------------------------------------------------------------------------

TEST(CliRender, DefaultImageIsAboutFiveHundredPixelsOnTheLongSide) {
  TempDir t("vox_outputs_render");
  const std::string base = "render paper:two-spheres --res 32 --ortho 0,0,-1 -o ";
  ASSERT_EQ(vox(base + q(t / "a.png")).status, 0);
  const RgbImage a = read_png(t / "a.png");
  EXPECT_GE(std::max(a.width, a.height), 500);
  EXPECT_LE(std::max(a.width, a.height), 520);
  // --pixels-per-voxel gives the exact depth-image frame: one pixel per voxel of the 34-voxel
  // box (32 + padding) seen along z.
  ASSERT_EQ(vox(base + q(t / "b.png") + " --pixels-per-voxel 1").status, 0);
  const RgbImage b = read_png(t / "b.png");
  EXPECT_LE(std::max(b.width, b.height), 40);
  EXPECT_GE(std::max(b.width, b.height), 30);
  // --size sets the long side.
  ASSERT_EQ(vox(base + q(t / "c.png") + " --size 200").status, 0);
  const RgbImage c = read_png(t / "c.png");
  EXPECT_GE(std::max(c.width, c.height), 190);
  EXPECT_LE(std::max(c.width, c.height), 210);
  // Splats cover a voxel's footprint: the spheres fill about as much of the image at 512 as
  // at one pixel per voxel (no dotted image).
  auto coloured = [](const RgbImage& im) {
    std::size_t n = 0;
    for (int y = 0; y < im.height; ++y)
      for (int x = 0; x < im.width; ++x) n += im.at(x, y) != Rgb{255, 255, 255};
    return static_cast<double>(n) / (static_cast<double>(im.width) * im.height);
  };
  EXPECT_NEAR(coloured(a), coloured(b), 0.1);
}

/// Pixels of exactly colour `c` in rows [y0, y1).
std::size_t count_colour(const RgbImage& im, Rgb c, int y0, int y1) {
  std::size_t n = 0;
  for (int y = y0; y < y1; ++y)
    for (int x = 0; x < im.width; ++x) n += im.at(x, y) == c;
  return n;
}

TEST(CliRender, OverlayCarriesALegendOfItsColours) {
  TempDir t("vox_outputs_legend");
  const std::string base = "render paper:two-spheres --res 24 --ortho 1,1,-1 --size 256 -o ";
  ASSERT_EQ(vox(base + q(t / "p.png")).status, 0);
  const RunResult r = vox(base + q(t / "o.png") + " --image overlay");
  ASSERT_EQ(r.status, 0) << r.err;
  const RgbImage p = read_png(t / "p.png"), o = read_png(t / "o.png");
  ASSERT_EQ(o.width, p.width);
  ASSERT_GT(o.height, p.height + 10);  // a strip below the image
  // The strip holds a filled square of each mark colour (7×7 inside a 9×9 outline) and text.
  for (const auto& e : error_overlay_legend()) {
    SCOPED_TRACE(e.label);
    EXPECT_GE(count_colour(o, e.colour, p.height, o.height), 49u);
  }
  EXPECT_GT(count_colour(o, {0, 0, 0}, p.height, o.height), 50u);  // the labels
  // The points image has no legend.
  EXPECT_EQ(count_colour(p, kIntrusionColour, 0, p.height), 0u);
}

}  // namespace
}  // namespace vox
