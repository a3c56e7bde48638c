// SPDX-License-Identifier: GPL-3.0-or-later
// write_vol of a packed scene: byte-identical to write_vol of its dense form (raw and zlib).
#include <gtest/gtest.h>

#include <random>

#include "support/files.hpp"
#include "vox/core/error.hpp"
#include "vox/io/volume.hpp"
#include "vox/mesh/primitive.hpp"
#include "vox/voxelize/voxelize.hpp"

namespace vox {
namespace {

TEST(PackedVol, ByteIdenticalToTheDenseWriter) {
  test::TempDir dir("packed_vol");
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(0.2, 0.8), r(0.05, 0.25);
  int ran = 0;
  for (int trial = 0; trial < 12; ++trial) {
    // Odd dims (rows not a multiple of 64 bits), several touching or separate objects.
    const GridSpec spec{{37 + trial * 11, 23 + trial, 19 + 2 * trial}, Vec3(0.1, -2, 3), 0.031};
    std::vector<SceneInput> in;
    const int balls = 1 + trial % 4;
    for (int b = 0; b < balls; ++b) {
      const Vec3 c =
          spec.world(Vec3(u(rng) * spec.dims[0], u(rng) * spec.dims[1], u(rng) * spec.dims[2]));
      std::string name = "b";
      name.append(std::to_string(b));
      in.push_back({name, make_ball(c, r(rng) * spec.dims[1] * spec.h)});
    }
    Voxelized<PackedScene> p;
    try {
      p = voxelize_scene<PackedScene>(in, spec);
    } catch (const InvalidInput&) {
      continue;  // overlapping or empty balls: another trial
    }
    const Scene dense = to_scene(p.scene);
    ++ran;
    for (bool z : {false, true}) {
      const auto a = dir / "dense.vol", b = dir / "packed.vol";
      write_vol(a, dense, {.compress = z});
      write_vol(b, p.scene, {.compress = z});
      EXPECT_EQ(test::slurp(a), test::slurp(b)) << "trial " << trial << " compress " << z;
      EXPECT_EQ(read_vol(b).ids.data(), dense.ids.data());
    }
  }
  EXPECT_GE(ran, 6);
}

TEST(PackedVol, RefusesIdsAboveAByte) {
  test::TempDir dir("packed_vol_ids");
  PackedScene s;
  s.spec = GridSpec{{4, 4, 4}, Vec3::Zero(), 1.0};
  PackedObject o;
  o.info.id = 300;
  o.bits = BoxBits({1, 1, 1}, {1, 1, 1});
  o.bits.set({1, 1, 1});
  s.objects.push_back(o);
  EXPECT_THROW(write_vol(dir / "x.vol", s), InvalidInput);
  EXPECT_FALSE(std::filesystem::exists(dir / "x.vol"));
}

}  // namespace
}  // namespace vox
