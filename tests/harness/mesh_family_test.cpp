// SPDX-License-Identifier: GPL-3.0-or-later
// Mesh families in configs: the `decimate` / `subdivide` keys of a mesh solid (parsed, refused
// on primitives and out of range, part of the cell key), a normals run over a coarse icosphere
// and its Loop subdivisions reporting the error against `true` and `true:phong`, and a
// non-manifold mesh refused naming the file.

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <string>

#include "config.hpp"
#include "support/process.hpp"
#include "table.hpp"
#include "vox/mesh/mesh.hpp"
#include "vox/mesh/primitive.hpp"

namespace vox::harness {
namespace {

namespace fs = std::filesystem;

class MeshFamily : public ::testing::Test {
 protected:
  void SetUp() override {
    m_dir = fs::temp_directory_path() /
            ("vox_mesh_family_" + std::to_string(::getpid()) + "_" +
             ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(m_dir);
    fs::create_directories(m_dir);
    write_mesh(m_dir / "ico.off", icosphere(Vec3::Zero(), 1.0, 1));  // 80 faces
  }
  void TearDown() override { fs::remove_all(m_dir); }
  test::RunResult vox(const std::string& args) { return test::run_vox(args, m_dir); }
  Config parse(const std::string& text) { return parse_config(text, "family.yaml", m_dir); }
  fs::path m_dir;
};

TEST_F(MeshFamily, KeysAreParsedCheckedAndInTheCellKey) {
  const Config cfg = parse(R"(scene:
  - {name: coarse, solids: [{mesh: ico.off}]}
  - {name: fine, solids: [{mesh: ico.off, subdivide: 2}]}
  - {name: both, solids: [{mesh: ico.off, decimate: 40, subdivide: 1}]}
)");
  ASSERT_EQ(cfg.scenes.size(), 3u);
  EXPECT_EQ(cfg.scenes[0].solids[0].subdivide, 0);
  EXPECT_EQ(cfg.scenes[0].solids[0].decimate, 0);
  EXPECT_EQ(cfg.scenes[1].solids[0].subdivide, 2);
  EXPECT_EQ(cfg.scenes[2].solids[0].decimate, 40);
  EXPECT_EQ(cfg.scenes[2].solids[0].subdivide, 1);

  // The same scene name with other family parameters is another cell key (resume recomputes).
  auto key_of = [&](const std::string& solid) {
    return expand(parse("scene: {name: s, solids: [" + solid + "]}\n")).at(0).key;
  };
  const std::string plain = key_of("{mesh: ico.off}");
  EXPECT_NE(key_of("{mesh: ico.off, subdivide: 1}"), plain);
  EXPECT_NE(key_of("{mesh: ico.off, subdivide: 1}"), key_of("{mesh: ico.off, subdivide: 2}"));
  EXPECT_NE(key_of("{mesh: ico.off, decimate: 40}"), plain);
  EXPECT_EQ(key_of("{mesh: ico.off, subdivide: 0}"), plain);  // 0 means none

  for (const auto& [solid, what] : std::vector<std::pair<std::string, std::string>>{
           {"{ball: {radius: 1}, subdivide: 1}", "only meshes"},
           {"{box: {half: [1, 1, 1]}, decimate: 100}", "only meshes"},
           {"{mesh: ico.off, subdivide: 9}", "subdivide"},
           {"{mesh: ico.off, decimate: 3}", "decimate"},
           {"{mesh: ico.off, decimate: many}", "decimate"}}) {
    try {
      parse("scene: {name: s, solids: [" + solid + "]}\n");
      ADD_FAILURE() << solid;
    } catch (const InvalidInput& e) {
      const std::string w = e.what();
      EXPECT_EQ(w.rfind("family.yaml:1:", 0), 0u) << w;
      EXPECT_NE(w.find(what), std::string::npos) << w;
    }
  }
}

TEST_F(MeshFamily, NormalsRunReportsBothTruthsAndSubdivisionSmooths) {
  fs::path cfg = m_dir / "family.yaml";
  test::write_bytes(cfg, R"(name: family
scene:
  - {name: ico-s0, solids: [{mesh: ico.off}]}
  - {name: ico-s2, solids: [{mesh: ico.off, subdivide: 2}]}
  - {name: ico-d40-s1, solids: [{mesh: ico.off, decimate: 40, subdivide: 1}]}
  - {name: ball, solids: [{ball: {radius: 1}}]}
grid: {resolution: 32}
normals: [true, "true:phong", zh]
)");
  const fs::path out = m_dir / "out";
  const auto r = vox("run '" + cfg.string() + "' --out '" + out.string() + "' --no-plots --quiet");
  ASSERT_EQ(r.status, 0) << r.err;
  const Table t = read_csv(out / "cells.csv");
  ASSERT_EQ(t.rows.size(), 12u);
  const int sc = t.column("scene"), nc = t.column("normals"), mean = t.column("normal_err_mean"),
            phong = t.column("normal_err_phong_mean");
  ASSERT_GE(phong, 0);
  auto value = [&](const std::string& scene, const std::string& normals, int col) {
    for (const auto& row : t.rows)
      if (row[sc] == scene && row[nc] == normals) return std::stod(row[col]);
    ADD_FAILURE() << scene << " " << normals;
    return 0.0;
  };
  for (const std::string s : {"ico-s0", "ico-s2", "ico-d40-s1", "ball"}) {
    SCOPED_TRACE(s);
    EXPECT_EQ(value(s, "true", mean), 0.0);                            // against itself
    EXPECT_EQ(value(s, "true:phong", phong), 0.0);                     // against itself
    EXPECT_EQ(value(s, "true", phong), value(s, "true:phong", mean));  // symmetric
  }
  // The ball's truth is exact either way; the coarse icosphere's face normals are far from its
  // Phong surface, two Loop steps much nearer.
  EXPECT_EQ(value("ball", "zh", mean), value("ball", "zh", phong));
  EXPECT_GT(value("ico-s0", "true", phong), 5.0);
  EXPECT_LT(value("ico-s2", "true", phong), 0.5 * value("ico-s0", "true", phong));
  EXPECT_GT(value("ico-d40-s1", "true", phong), 0.0);
}

TEST_F(MeshFamily, NonManifoldMeshIsRefusedNamingTheFile) {
  TriangleMesh m;  // two tetrahedra sharing an edge
  m.V.resize(6, 3);
  m.V << 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 0, -1, 0, 0, 0, -1;
  m.F.resize(8, 3);
  m.F << 0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3, 0, 1, 4, 0, 5, 1, 0, 4, 5, 1, 5, 4;
  write_mesh(m_dir / "joined.obj", m);
  const fs::path cfg = m_dir / "bad.yaml";
  test::write_bytes(cfg, R"(name: bad
scene: {name: j, allow_open: true, solids: [{mesh: joined.obj, subdivide: 1}]}
grid: {resolution: 16}
)");
  const auto r =
      vox("run '" + cfg.string() + "' --out '" + (m_dir / "out").string() + "' --no-plots --quiet");
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.err.find("subdivide_loop: mesh '"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("joined.obj"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("non-manifold edge"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace vox::harness
