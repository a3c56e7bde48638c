// SPDX-License-Identifier: GPL-3.0-or-later
#include <gtest/gtest.h>

#include <random>

#include "support/surface_oracles.hpp"
#include "vox/core/error.hpp"
#include "vox/surface/surface.hpp"

namespace vox {
namespace {

Scene ball_scene(int n, double r, ObjectId id = 1) {
  const double c = (n - 1) / 2.0;
  return test::make_scene({n, n, n}, [&](Coord p) {
    const double x = p.i - c, y = p.j - c, z = p.k - c;
    return ObjectId(x * x + y * y + z * z <= r * r ? id : 0);
  });
}

TEST(Classify, BallBorder6IsSubsetOfBorder26AndInsideIsTheRest) {
  const Scene scene = ball_scene(17, 6.3);
  const ClassifiedScene s6 = classify(scene, Border::Six);
  const ClassifiedScene s26 = classify(scene, Border::TwentySix);
  EXPECT_EQ(s6.border, Border::Six);
  EXPECT_EQ(s26.border, Border::TwentySix);
  EXPECT_EQ(s6.scene.ids, scene.ids);
  const auto p6 = test::padded(scene, 1, Border::Six);
  const auto p26 = test::padded(scene, 1, Border::TwentySix);
  std::size_t n6 = 0, n26 = 0;
  for (std::size_t v = 0; v < scene.ids.size(); ++v) {
    const Coord c = scene.spec().coord(v);
    const Coord pc = c + Coord{p6.pad, p6.pad, p6.pad};
    const bool in_o = scene.ids[v] == 1;
    EXPECT_EQ(s6.labels[v] == Label::Surface, p6.in_s(pc));
    EXPECT_EQ(s26.labels[v] == Label::Surface, p26.in_s(pc));
    EXPECT_EQ(s6.labels[v] == Label::Inside, in_o && !p6.in_s(pc));
    EXPECT_EQ(s26.labels[v] == Label::Inside, in_o && !p26.in_s(pc));
    EXPECT_EQ(s6.labels[v] == Label::Empty, !in_o);
    if (s6.labels[v] == Label::Surface) {
      EXPECT_EQ(s26.labels[v], Label::Surface);
    }
    n6 += s6.labels[v] == Label::Surface;
    n26 += s26.labels[v] == Label::Surface;
  }
  EXPECT_LT(n6, n26);  // a ball's border26 is strictly thicker
}

TEST(Classify, OutOfGridCountsAsEmpty) {
  const Scene scene = test::make_scene({4, 4, 4}, [](Coord) { return ObjectId(1); });
  const ClassifiedScene cs = classify(scene);
  for (std::size_t v = 0; v < cs.labels.size(); ++v) {
    const Coord c = cs.spec().coord(v);
    const bool on_boundary = c.i == 0 || c.j == 0 || c.k == 0 || c.i == 3 || c.j == 3 || c.k == 3;
    EXPECT_EQ(cs.labels[v], on_boundary ? Label::Surface : Label::Inside);
  }
}

TEST(Classify, OtherObjectIsOutside) {
  // Two 4-thick slabs touching along x = 4|5: each contact layer is its object's surface.
  const Scene scene =
      test::make_scene({10, 6, 6}, [](Coord c) { return ObjectId(c.i < 5 ? 1 : 2); });
  const ClassifiedScene cs = classify(scene);
  EXPECT_EQ(cs.labels.at({4, 2, 2}), Label::Surface);
  EXPECT_EQ(cs.labels.at({5, 2, 2}), Label::Surface);
  EXPECT_EQ(cs.labels.at({3, 2, 2}), Label::Inside);
  EXPECT_EQ(cs.labels.at({6, 2, 2}), Label::Inside);
}

TEST(Classify, RandomScenesMatchBruteForce) {
  for (unsigned seed : {1u, 2u, 3u}) {
    std::mt19937 rng(seed);
    std::uniform_int_distribution<int> pick(0, 9);
    const Scene scene = test::make_scene({9, 7, 8}, [&](Coord) {
      const int v = pick(rng);
      return ObjectId(v < 6 ? 1 : (v < 8 ? 2 : 0));
    });
    for (Border b : {Border::Six, Border::TwentySix}) {
      const ClassifiedScene cs = classify(scene, b);
      EXPECT_EQ(cs.labels, classify(scene, b).labels);  // deterministic
      for (ObjectId id : {ObjectId(1), ObjectId(2)}) {
        const auto P = test::padded(scene, id, b);
        for (std::size_t v = 0; v < scene.ids.size(); ++v) {
          if (scene.ids[v] != id) continue;
          const Coord pc = scene.spec().coord(v) + Coord{P.pad, P.pad, P.pad};
          EXPECT_EQ(cs.labels[v], P.in_s(pc) ? Label::Surface : Label::Inside);
        }
      }
    }
  }
}

TEST(Classify, RejectsUnknownBorder) {
  EXPECT_THROW(classify(ball_scene(5, 1.5), static_cast<Border>(18)), InvalidInput);
}

}  // namespace
}  // namespace vox
