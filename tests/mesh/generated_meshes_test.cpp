// SPDX-License-Identifier: GPL-3.0-or-later
// The small meshes committed under meshes/ are made by the generators; this test checks that
// they still match. Regenerate them with
//   VOX_REGENERATE_MESHES=1 ./build/tests/test_mesh --gtest_filter='GeneratedMeshes.*'
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "vox/mesh/mesh.hpp"
#include "vox/mesh/primitive.hpp"

namespace vox {
namespace {

namespace fs = std::filesystem;

struct Generated {
  const char* file;
  TriangleMesh mesh;
};

std::vector<Generated> generated_meshes() {
  std::vector<TriangleMesh> spheres;
  for (const Primitive& p : paper_two_spheres()) spheres.push_back(p.mesh(2));
  std::vector<TriangleMesh> cuboids;
  for (const Primitive& p : paper_two_cuboids()) cuboids.push_back(p.mesh());
  return {
      {"icosphere_s3.off", icosphere(Vec3::Zero(), 1.0, 3)},
      {"box.obj", box_mesh(Vec3::Zero(), Vec3(1.0, 0.5, 0.25))},
      {"box_rotated.off", box_mesh(Vec3::Zero(), Vec3(1.0, 0.5, 0.25), random_rotation(1))},
      {"torus.off", torus_mesh(Vec3::Zero(), 1.0, 0.25, 48, 16)},
      {"cylinder.obj", cylinder_mesh(Vec3::Zero(), 0.5, 1.0, 32)},
      {"ellipsoid.ply", ellipsoid_mesh(Vec3::Zero(), Vec3(1.0, 0.6, 0.3), 2)},
      {"paper_two_spheres.off", concatenate(spheres)},
      {"paper_two_cuboids.off", concatenate(cuboids)},
  };
}

TEST(GeneratedMeshes, CommittedFilesMatchGenerators) {
  const fs::path dir = fs::path(VOX_SOURCE_DIR) / "meshes";
  const bool regenerate = std::getenv("VOX_REGENERATE_MESHES") != nullptr;
  for (const auto& [file, mesh] : generated_meshes()) {
    SCOPED_TRACE(file);
    const fs::path p = dir / file;
    if (regenerate) write_mesh(p, mesh);
    ASSERT_TRUE(fs::exists(p)) << "missing; regenerate with VOX_REGENERATE_MESHES=1";
    EXPECT_LT(fs::file_size(p), 100u * 1024u);
    const TriangleMesh m = read_mesh(p);
    ASSERT_EQ(m.V.rows(), mesh.V.rows());
    EXPECT_EQ(m.F, mesh.F);
    // libm's sin/cos may differ in the last bit between platforms: compare with a tolerance.
    EXPECT_LT((m.V - mesh.V).cwiseAbs().maxCoeff(), 1e-12);
    const MeshReport r = validate(m);
    EXPECT_TRUE(r.is_watertight()) << r.defects();
    EXPECT_GT(r.signed_volume, 0.0);
  }
}

}  // namespace
}  // namespace vox
