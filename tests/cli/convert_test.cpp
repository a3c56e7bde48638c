// SPDX-License-Identifier: GPL-3.0-or-later
// End-to-end: `vox convert` between every volume format, every command reading every format,
// `vox export` meshes, `vox visible --reference` adding the exact flag, and bad volumes
// giving one line and exit code 1.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "support/process.hpp"
#include "vox/io/points.hpp"
#include "vox/io/volume.hpp"
#include "vox/mesh/mesh.hpp"

namespace vox {
namespace {

namespace fs = std::filesystem;

using RunOut = test::RunResult;
using test::slurp;

class ConvertCli : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir = fs::temp_directory_path() /
          ("vox_convert_cli_" + std::to_string(::getpid()) + "_" + info->name());
    fs::remove_all(dir);
    fs::create_directories(dir);
  }
  void TearDown() override { fs::remove_all(dir); }
  RunOut vox(const std::string& args) { return test::run_vox(args, dir); }
  std::string p(const std::string& name) const { return (dir / name).string(); }
  fs::path dir;
};

/// PLY text without the "comment vox scene" line (it names the input file).
std::string without_scene_comment(const std::string& ply) {
  const std::size_t a = ply.find("comment vox scene ");
  if (a == std::string::npos) return ply;
  return ply.substr(0, a) + ply.substr(ply.find('\n', a) + 1);
}

TEST_F(ConvertCli, ChainThroughEveryFormatGivesTheSameVol) {
  ASSERT_EQ(vox("voxelize paper:two-cuboids --res 14 -o " + p("a.vol")).status, 0);
  const char* chain[] = {"a.vol", "b.nrrd", "c.vti", "d.raw", "e.vol"};
  for (int n = 1; n < 5; ++n) {
    const RunOut r =
        vox("convert " + p(chain[n - 1]) + " " + p(chain[n]) + (n == 1 ? " --compress" : ""));
    ASSERT_EQ(r.status, 0) << r.err;
  }
  EXPECT_EQ(slurp(p("e.vol")), slurp(p("a.vol")));
  const RunOut b = vox("convert " + p("a.vol") + " " + p("f.binvox"));
  ASSERT_EQ(b.status, 0) << b.err;
  EXPECT_NE(b.out.find("padded"), std::string::npos) << b.out;  // the cuboids' grid is not a cube
}

TEST_F(ConvertCli, EveryCommandReadsEveryFormatAlike) {
  ASSERT_EQ(vox("voxelize paper:two-spheres --res 16 -o " + p("s.vol")).status, 0);
  for (const char* f : {"s.nrrd", "s.vti", "s.raw"})
    ASSERT_EQ(vox("convert " + p("s.vol") + " " + p(f)).status, 0);
  const std::string view = " --persp 0.5,0.5,3 --ascii -o ";
  ASSERT_EQ(vox("visible " + p("s.vol") + view + p("ref.ply")).status, 0);
  const std::string ref = without_scene_comment(slurp(p("ref.ply")));
  for (const char* f : {"s.nrrd", "s.vti", "s.raw"}) {
    SCOPED_TRACE(f);
    const RunOut r = vox("visible " + p(f) + view + p("x.ply"));
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_EQ(without_scene_comment(slurp(p("x.ply"))), ref);
    const RunOut c = vox(std::string("check ") + p(f));
    EXPECT_EQ(c.status, 0) << c.err;
  }
  // A volume under a foreign extension is recognised by its magic.
  fs::copy_file(p("s.nrrd"), p("s.data"));
  EXPECT_EQ(vox("check " + p("s.data")).status, 0);
}

TEST_F(ConvertCli, BadVolumesGiveOneLineAndNoOutput) {
  ASSERT_EQ(vox("voxelize paper:two-cuboids --res 10 -o " + p("a.vol")).status, 0);
  ASSERT_EQ(vox("convert " + p("a.vol") + " " + p("a.nrrd")).status, 0);
  const std::string full = slurp(p("a.nrrd"));
  std::ofstream(p("cut.nrrd"), std::ios::binary) << full.substr(0, full.size() - 10);
  const RunOut r = vox("convert " + p("cut.nrrd") + " " + p("out.vti"));
  EXPECT_EQ(r.status, 1);
  EXPECT_EQ(r.err.rfind("vox: error: " + p("cut.nrrd") + ": truncated", 0), 0u) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1);
  EXPECT_FALSE(fs::exists(p("out.vti")));
  const RunOut u = vox("convert " + p("a.vol") + " " + p("out.xyz"));
  EXPECT_EQ(u.status, 2);  // a usage error, found before the input is read
  EXPECT_NE(u.err.find("unsupported extension .xyz"), std::string::npos) << u.err;
  // binvox holds no classes: refused before the scene is loaded (was exit 1 after it).
  const RunOut c = vox("convert paper:two-spheres --res 2000 --labels class " + p("c.binvox"));
  EXPECT_EQ(c.status, 2) << c.err;
  EXPECT_EQ(c.err.rfind("vox: error: --labels class: .binvox cannot hold class labels", 0), 0u)
      << c.err;
  EXPECT_FALSE(fs::exists(p("c.binvox")));
}

TEST_F(ConvertCli, ExportAndVisibleNoteTheOptionsTheyIgnore) {
  const RunOut a = vox("export paper:two-cuboids --res 8 --ascii -o " + p("m.off"));
  ASSERT_EQ(a.status, 0) << a.err;
  EXPECT_NE(a.out.find("note: --ascii ignored: .off is always text"), std::string::npos) << a.out;
  const RunOut c = vox("export paper:two-cuboids --res 8 --ortho 0,0,1 -o " + p("m.ply"));
  ASSERT_EQ(c.status, 0) << c.err;
  EXPECT_NE(c.out.find("note: the camera is ignored without --color state"), std::string::npos)
      << c.out;
  const RunOut v = vox("visible paper:two-cuboids --res 8 --ortho 0,0,1 --ascii");
  ASSERT_EQ(v.status, 0) << v.err;
  EXPECT_NE(v.out.find("note: --ascii ignored: no -o"), std::string::npos) << v.out;
  const RunOut n = vox("export paper:two-cuboids --res 8 --ascii -o " + p("n.ply"));
  ASSERT_EQ(n.status, 0) << n.err;
  EXPECT_EQ(n.out.find("note:"), std::string::npos) << n.out;
}

TEST_F(ConvertCli, ExportWritesClosedColouredMeshes) {
  ASSERT_EQ(vox("voxelize paper:two-spheres --res 14 -o " + p("s.vol")).status, 0);
  const RunOut r =
      vox("export " + p("s.vol") + " -o " + p("m.ply") + " --color state --ortho 0,0,-1");
  ASSERT_EQ(r.status, 0) << r.err;
  const std::string ply = slurp(p("m.ply"));
  EXPECT_NE(ply.find("property uchar red"), std::string::npos);
  const TriangleMesh t = read_mesh(p("m.ply"));
  const MeshReport rep = validate(t);
  EXPECT_TRUE(rep.is_closed() && rep.is_oriented()) << rep.defects();
  EXPECT_GT(rep.signed_volume, 0);
  ASSERT_EQ(vox("export " + p("s.vol") + " -o " + p("m.obj") + " --color object").status, 0);
  EXPECT_NE(slurp(p("m.obj")).find("mtllib m.mtl"), std::string::npos);
  EXPECT_NE(slurp(p("m.mtl")).find("newmtl"), std::string::npos);
  EXPECT_EQ(read_mesh(p("m.obj")).num_faces(), t.num_faces());
  // state colouring needs a camera: a usage error
  EXPECT_EQ(vox("export " + p("s.vol") + " -o " + p("n.off") + " --color state").status, 2);
}

TEST_F(ConvertCli, VisibleReferenceAddsTheExactFlagOnlyWhenAsked) {
  const std::string base = "visible paper:two-spheres --res 16 --ortho 0.3,0.2,-1 -o ";
  ASSERT_EQ(vox(base + p("plain.ply")).status, 0);
  EXPECT_EQ(slurp(p("plain.ply")).find("exact"), std::string::npos);
  EXPECT_TRUE(read_points_ply(p("plain.ply")).exact.empty());
  for (const char* ref : {"mesh", "cubes"}) {
    SCOPED_TRACE(ref);
    const RunOut r = vox(base + p("ref.ply") + " --reference " + ref);
    ASSERT_EQ(r.status, 0) << r.err;
    const PointsPly a = read_points_ply(p("plain.ply")), b = read_points_ply(p("ref.ply"));
    ASSERT_EQ(b.exact.size(), b.points.size());
    EXPECT_EQ(a.points.points, b.points.points);
    std::size_t visible_exact = 0;
    for (auto e : b.exact) visible_exact += e;
    EXPECT_GT(visible_exact, 0u);
    EXPECT_LT(visible_exact, b.exact.size());
  }
}

}  // namespace
}  // namespace vox
