// SPDX-License-Identifier: GPL-3.0-or-later
#include <gtest/gtest.h>

#include "vox/core/grid.hpp"

namespace vox {
namespace {

TEST(GridSpec, LinearIndexRoundTripsXFastest) {
  GridSpec s{{3, 4, 5}, Vec3(1, 2, 3), 0.5};
  for (std::size_t idx = 0; idx < s.size(); ++idx) EXPECT_EQ(s.linear(s.coord(idx)), idx);
  EXPECT_EQ(s.linear({1, 0, 0}), 1u);
  EXPECT_EQ(s.linear({0, 1, 0}), 3u);
  EXPECT_EQ(s.linear({0, 0, 1}), 12u);
}

TEST(GridSpec, WorldAndIndexAreInverse) {
  GridSpec s{{3, 4, 5}, Vec3(1, 2, 3), 0.5};
  EXPECT_TRUE(s.world(Coord{2, 1, 0}).isApprox(Vec3(2, 2.5, 3)));
  EXPECT_TRUE(s.index(Vec3(2, 2.5, 3)).isApprox(Vec3(2, 1, 0)));
}

TEST(Offsets, NestedNeighbourhoodsHaveExpectedSizes) {
  int six = 0, eighteen = 0;
  for (int n = 0; n < 26; ++n) {
    const Coord c = kOffsets26[n];
    const int l1 = std::abs(c.i) + std::abs(c.j) + std::abs(c.k);
    if (n < 6)
      EXPECT_EQ(l1, 1);
    else if (n < 18)
      EXPECT_EQ(l1, 2);
    else
      EXPECT_EQ(l1, 3);
    six += adjacent({0, 0, 0}, c, Connectivity::Six);
    eighteen += adjacent({0, 0, 0}, c, Connectivity::Eighteen);
    EXPECT_TRUE(adjacent({0, 0, 0}, c, Connectivity::TwentySix));
  }
  EXPECT_EQ(six, 6);
  EXPECT_EQ(eighteen, 18);
  EXPECT_FALSE(adjacent({0, 0, 0}, {0, 0, 0}, Connectivity::TwentySix));
  EXPECT_FALSE(adjacent({0, 0, 0}, {2, 0, 0}, Connectivity::TwentySix));
}

}  // namespace
}  // namespace vox
