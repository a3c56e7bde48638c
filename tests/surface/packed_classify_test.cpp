// SPDX-License-Identifier: GPL-3.0-or-later
// classify (parallel) and classify_packed (2-bit labels from bit boxes) against the plain
// serial reference classify(.., {.reference = true}), on random multi-object volumes, both borders,
// 1 and 2 threads, grids whose rows are not multiples of 32 or 64 voxels.
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <random>
#include <string>
#include <vector>

#include "support/surface_oracles.hpp"
#include "vox/surface/surface.hpp"
#include "vox/voxelize/voxelize.hpp"

namespace vox {
namespace {

/// Random blobs of several objects touching each other and the grid boundary: each voxel
/// takes the id of the nearest of a few random centres if within its radius, plus noise.
Scene random_scene(std::array<int, 3> dims, unsigned seed, int objects) {
  std::mt19937 g(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  struct Blob {
    Vec3 c;
    double r;
  };
  std::vector<Blob> blobs;
  for (int n = 0; n < objects; ++n)
    blobs.push_back({Vec3(u(g) * dims[0], u(g) * dims[1], u(g) * dims[2]),
                     0.2 * dims[0] + 0.3 * u(g) * dims[0]});
  std::bernoulli_distribution flip(0.03);
  return test::make_scene(dims, [&](Coord p) {
    int best = -1;
    double bd = 1e300;
    for (int n = 0; n < objects; ++n) {
      const double d = (p.vec() - blobs[n].c).norm() / blobs[n].r;
      if (d < 1.0 && d < bd) {
        bd = d;
        best = n;
      }
    }
    ObjectId id = best < 0 ? 0 : static_cast<ObjectId>(best + 1);
    if (flip(g)) id = id ? 0 : static_cast<ObjectId>(1 + (p.i + p.j + p.k) % objects);
    return id;
  });
}

::testing::AssertionResult same_labels(const LabelGrid2& packed, const Grid3<Label>& dense) {
  if (!(packed.spec() == dense.spec())) return ::testing::AssertionFailure() << "specs differ";
  std::size_t diffs = 0;
  for (std::size_t v = 0; v < dense.size(); ++v) diffs += packed.label(v) != dense[v];
  if (diffs) return ::testing::AssertionFailure() << diffs << " labels differ";
  // Nothing beyond the grid in the last word.
  if (dense.size() % 32 && (packed.words().back() >> (2 * (dense.size() % 32))))
    return ::testing::AssertionFailure() << "bits beyond the grid";
  return ::testing::AssertionSuccess();
}

TEST(ClassifyParallel, EqualsSerialReferenceOnRandomVolumes) {
  unsigned seed = 0;
  for (const auto& dims : {std::array<int, 3>{23, 17, 19}, std::array<int, 3>{70, 9, 13},
                           std::array<int, 3>{1, 5, 7}, std::array<int, 3>{33, 33, 33}})
    for (int objects : {1, 3}) {
      const Scene scene = random_scene(dims, ++seed, objects);
      for (Border b : {Border::Six, Border::TwentySix}) {
        const ClassifiedScene ref = classify(scene, b, {.reference = true});
        for (int threads : {1, 2}) {
          const tbb::global_control limit(tbb::global_control::max_allowed_parallelism,
                                          static_cast<std::size_t>(threads));
          const ClassifiedScene got = classify(scene, b);
          EXPECT_EQ(got.labels, ref.labels) << "seed " << seed << " border " << int(b);
          EXPECT_EQ(got.scene.ids, ref.scene.ids);
          const LabelGrid2 packed = classify_packed(to_packed(scene), b);
          EXPECT_TRUE(same_labels(packed, ref.labels))
              << "seed " << seed << " border " << int(b) << " threads " << threads;
        }
      }
    }
}

/// Every field of every check of object `id`, memoized and parallel (1 and 2 threads) vs
/// direct and serial.
void expect_parallel_equals_reference(const ClassifiedScene& cs, ObjectId id,
                                      const std::string& what) {
  const auto want = check_object(cs, id, {.max_examples = 4, .reference = true});
  for (int threads : {1, 2}) {
    const tbb::global_control limit(tbb::global_control::max_allowed_parallelism,
                                    static_cast<std::size_t>(threads));
    const auto got = check_object(cs, id, {.max_examples = 4});
    ASSERT_EQ(got.size(), want.size());
    for (std::size_t n = 0; n < want.size(); ++n) {
      SCOPED_TRACE(want[n].name + " " + what);
      EXPECT_EQ(got[n].name, want[n].name);
      EXPECT_EQ(got[n].pass, want[n].pass);
      EXPECT_EQ(got[n].tested, want[n].tested);
      EXPECT_EQ(got[n].failed, want[n].failed);
      EXPECT_EQ(got[n].fraction, want[n].fraction);
      EXPECT_EQ(got[n].examples, want[n].examples);
      EXPECT_EQ(got[n].histogram, want[n].histogram);
      EXPECT_EQ(got[n].detail, want[n].detail);
    }
  }
}

TEST(ChecksParallel, EqualSerialReferenceOnRandomVolumes) {
  // Every field of every check, memoized and parallel vs direct and serial.
  unsigned seed = 100;
  for (const auto& dims : {std::array<int, 3>{21, 18, 16}, std::array<int, 3>{40, 12, 11}})
    for (int objects : {1, 2}) {
      const Scene scene = random_scene(dims, ++seed, objects);
      for (Border b : {Border::Six, Border::TwentySix}) {
        const ClassifiedScene cs = classify(scene, b);
        for (const ObjectInfo& o : cs.scene.objects) {
          if (o.voxels == 0) continue;
          expect_parallel_equals_reference(cs, o.id, "seed " + std::to_string(seed));
        }
      }
    }
}

TEST(ChecksParallel, EqualSerialReferenceOnRowsOfOneToThreeWords) {
  // The tunnel checks run 64 voxels per word on the default path: boxes whose rows are just
  // under, at and over one and two words (the box is the bounding box grown by one).
  unsigned seed = 300;
  std::size_t tunnels[2] = {0, 0};
  for (int w : {61, 62, 63, 64, 65, 126, 127, 130})
    for (Border b : {Border::Six, Border::TwentySix}) {
      const Scene scene = random_scene({w, 7, 6}, ++seed, 1);
      const ClassifiedScene cs = classify(scene, b);
      expect_parallel_equals_reference(
          cs, 1, "width " + std::to_string(w) + " border " + std::to_string(static_cast<int>(b)));
      for (const CheckResult& r : check_object(cs, 1)) {
        if (r.name == "tunnels26") tunnels[0] += r.failed;
        if (r.name == "i_tunnels26") tunnels[1] += r.failed;
      }
    }
  // Not vacuous: tunnels of both kinds were found (and compared).
  EXPECT_GT(tunnels[0], 0u);
  EXPECT_GT(tunnels[1], 0u);
  RecordProperty("tunnels26", static_cast<int>(tunnels[0]));
  RecordProperty("i_tunnels26", static_cast<int>(tunnels[1]));
}

TEST(ChecksParallel, EqualSerialReferenceOnNestedShellsWithCavities) {
  // Onions: concentric shells of random thickness separated by empty layers, so S has several
  // nested components (outer and inner boundary of each shell) and the graph of S- and
  // complement components is a long path; plus random cavities and, for odd seeds, noise
  // (many one-voxel components). The reference floods Z^3 − C once per S-component.
  for (unsigned seed = 1; seed <= 6; ++seed) {
    std::mt19937 g(seed);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    const int n = 30;
    const double cx = 14.5 + u(g), cy = 14.2 + u(g), cz = 14.7 + u(g);
    const Vec3 c(cx, cy, cz);
    std::vector<double> radii;  // alternating in / out, decreasing
    for (double r = 13.5; r > 1.0; r -= 3.8 + 1.2 * u(g)) radii.push_back(r);
    std::vector<std::pair<Vec3, double>> holes;
    for (int h = 0; h < static_cast<int>(seed % 3); ++h) {
      const double x = 4 + 22 * u(g), y = 4 + 22 * u(g), z = 4 + 22 * u(g);
      holes.push_back({Vec3(x, y, z), 0.8 + 1.2 * u(g)});
    }
    std::bernoulli_distribution flip(seed % 2 ? 0.004 : 0.0);
    const Scene scene = test::make_scene({n, n, n}, [&](Coord p) {
      const double d = (p.vec() - c).norm();
      int layer = 0;
      while (layer < static_cast<int>(radii.size()) && d <= radii[layer]) ++layer;
      bool in = layer % 2 == 1;
      for (auto& [hc, hr] : holes) in = in && (p.vec() - hc).norm() > hr;
      if (flip(g)) in = !in;
      return ObjectId(in ? 1 : 0);
    });
    for (Border b : {Border::Six, Border::TwentySix}) {
      expect_parallel_equals_reference(
          classify(scene, b), 1,
          "onion seed " + std::to_string(seed) + " border " + std::to_string(static_cast<int>(b)));
    }
  }
}

TEST(ClassifyPacked, PackedSceneRoundTripsAndObjectsTouchingEachOtherAreSurface) {
  // Two slabs side by side: the voxels of A next to B are on A's surface (per-object Z^3 − O).
  const Scene scene =
      test::make_scene({12, 6, 6}, [](Coord p) { return ObjectId(p.i < 6 ? 1 : 2); });
  const PackedScene packed = to_packed(scene);
  ASSERT_EQ(packed.objects.size(), 2u);
  EXPECT_EQ(packed.objects[0].info.voxels, 6u * 6 * 6);
  EXPECT_EQ(to_scene(packed).ids, scene.ids);
  const LabelGrid2 labels = classify_packed(packed, Border::Six);
  EXPECT_EQ(labels.at({5, 2, 2}), Label::Surface);
  EXPECT_EQ(labels.at({6, 2, 2}), Label::Surface);
  EXPECT_EQ(labels.at({4, 2, 2}), Label::Inside);
  EXPECT_TRUE(same_labels(labels, classify(scene, Border::Six, {.reference = true}).labels));
}

TEST(ClassifyPacked, RejectsBadBorder) {
  const Scene scene = test::make_scene({4, 4, 4}, [](Coord) { return ObjectId(1); });
  EXPECT_THROW(classify_packed(to_packed(scene), static_cast<Border>(18)), InvalidInput);
  EXPECT_THROW(classify(scene, static_cast<Border>(18), {.reference = true}), InvalidInput);
}

}  // namespace
}  // namespace vox
