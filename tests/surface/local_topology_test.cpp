// SPDX-License-Identifier: GPL-3.0-or-later
#include <gtest/gtest.h>

#include <random>

#include "support/surface_oracles.hpp"
#include "vox/core/error.hpp"
#include "vox/surface/surface.hpp"

namespace vox {
namespace {

using test::nb_index;

std::array<bool, 27> nb_where(const std::function<bool(Coord)>& pred) {
  return test::nb_of({0, 0, 0}, pred);
}

TEST(TopologicalNumber, MatchesBruteForceOnRandomNeighbourhoods) {
  std::mt19937 rng(12345);
  for (int n = 0; n < 4000; ++n) {
    const auto X = test::random_nb(rng, 0.1 + 0.8 * (n % 9) / 8.0);
    EXPECT_EQ(topological_number(X, Connectivity::TwentySix),
              test::oracle_t(X, Connectivity::TwentySix));
    EXPECT_EQ(topological_number(X, Connectivity::Six), test::oracle_t(X, Connectivity::Six));
  }
}

TEST(TopologicalNumber, CentreEntryIsIgnored) {
  std::array<bool, 27> X{};
  X[nb_index({1, 0, 0})] = true;
  auto Y = X;
  Y[13] = true;
  EXPECT_EQ(topological_number(X, Connectivity::TwentySix),
            topological_number(Y, Connectivity::TwentySix));
  EXPECT_EQ(topological_number(X, Connectivity::Six), topological_number(Y, Connectivity::Six));
}

TEST(TopologicalNumber, SixCountsOnlyComponentsOfN18TouchingAFaceNeighbour) {
  // A lone edge neighbour is not 6-adjacent to x; a lone corner is not in N*18.
  std::array<bool, 27> X{};
  X[nb_index({1, 1, 0})] = true;
  X[nb_index({1, 1, 1})] = true;
  EXPECT_EQ(topological_number(X, Connectivity::Six), 0);
  EXPECT_EQ(topological_number(X, Connectivity::TwentySix), 1);
  // Two face neighbours joined only through a corner: two 6-components within N*18.
  std::array<bool, 27> Y{};
  Y[nb_index({1, 0, 0})] = Y[nb_index({1, 0, 1})] = Y[nb_index({1, 1, 1})] = true;
  Y[nb_index({0, 1, 1})] = Y[nb_index({0, 1, 0})] = true;
  EXPECT_EQ(topological_number(Y, Connectivity::Six), 2);
  EXPECT_EQ(topological_number(Y, Connectivity::TwentySix), 1);
}

TEST(TopologicalNumber, RejectsEighteen) {
  EXPECT_THROW(topological_number({}, Connectivity::Eighteen), InvalidInput);
  EXPECT_THROW(is_simple({}, Connectivity::Eighteen), InvalidInput);
  EXPECT_THROW(is_mr_surface_point({}, Connectivity::Eighteen), InvalidInput);
}

TEST(IsSimple, IsolatedPointIsNotSimple) {
  const std::array<bool, 27> X{};
  EXPECT_EQ(topological_number(X, Connectivity::TwentySix), 0);
  EXPECT_FALSE(is_simple(X, Connectivity::TwentySix));
  EXPECT_FALSE(is_simple(X, Connectivity::Six));
}

TEST(IsSimple, InteriorPointIsNotSimple) {
  std::array<bool, 27> X;
  X.fill(true);
  std::array<bool, 27> Xbar;
  for (int b = 0; b < 27; ++b) Xbar[b] = !X[b];
  EXPECT_EQ(topological_number(Xbar, Connectivity::Six), 0);
  EXPECT_EQ(topological_number(Xbar, Connectivity::TwentySix), 0);
  EXPECT_FALSE(is_simple(X, Connectivity::TwentySix));
  EXPECT_FALSE(is_simple(X, Connectivity::Six));
}

TEST(IsSimple, FlatFacePointIsSimpleForBothPairs) {
  const auto X = nb_where([](Coord o) { return o.k <= 0; });  // x on the face of a half-space
  EXPECT_TRUE(is_simple(X, Connectivity::TwentySix));
  EXPECT_TRUE(is_simple(X, Connectivity::Six));
}

TEST(IsSimple, PointOfOneVoxelPlaneIsNotSimple) {
  const auto X = nb_where([](Coord o) { return o.k == 0; });
  std::array<bool, 27> Xbar;
  for (int b = 0; b < 27; ++b) Xbar[b] = !X[b];
  EXPECT_EQ(topological_number(X, Connectivity::TwentySix), 1);
  EXPECT_EQ(topological_number(Xbar, Connectivity::Six), 2);
  EXPECT_FALSE(is_simple(X, Connectivity::TwentySix));
  EXPECT_FALSE(is_simple(X, Connectivity::Six));
}

TEST(IsSimple, MiddleOfDigitalLineIsNotSimpleEndPointIs) {
  const auto middle = nb_where([](Coord o) { return o.j == 0 && o.k == 0; });  // (±1,0,0)
  EXPECT_EQ(topological_number(middle, Connectivity::TwentySix), 2);
  EXPECT_FALSE(is_simple(middle, Connectivity::TwentySix));
  EXPECT_FALSE(is_simple(middle, Connectivity::Six));
  const auto diagonal = nb_where([](Coord o) { return o.i == o.j && o.j == o.k; });  // 26-line
  EXPECT_EQ(topological_number(diagonal, Connectivity::TwentySix), 2);
  EXPECT_FALSE(is_simple(diagonal, Connectivity::TwentySix));
  const auto end = nb_where([](Coord o) { return o == Coord{1, 0, 0}; });
  EXPECT_TRUE(is_simple(end, Connectivity::TwentySix));
  EXPECT_TRUE(is_simple(end, Connectivity::Six));
}

TEST(IsSimple, MatchesBruteForceAndComplementDuality) {
  std::mt19937 rng(777);
  for (int n = 0; n < 4000; ++n) {
    const auto X = test::random_nb(rng, 0.2 + 0.6 * (n % 7) / 6.0);
    std::array<bool, 27> Xbar;
    for (int b = 0; b < 27; ++b) Xbar[b] = b != 13 && !X[b];
    const bool s26 = is_simple(X, Connectivity::TwentySix);
    EXPECT_EQ(s26, test::oracle_simple(X, Connectivity::TwentySix));
    EXPECT_EQ(is_simple(X, Connectivity::Six), test::oracle_simple(X, Connectivity::Six));
    // x is (26,6)-simple for X iff it is (6,26)-simple for the complement.
    EXPECT_EQ(s26, is_simple(Xbar, Connectivity::Six));
  }
}

TEST(MrSurfacePoint, MatchesBruteForceOnRandomNeighbourhoods) {
  std::mt19937 rng(4242);
  int passes26 = 0, passes6 = 0;
  for (int n = 0; n < 6000; ++n) {
    // Random planes through p plus noise give a useful share of passing configurations.
    auto S = test::random_nb(rng, 0.05 + 0.3 * (n % 5) / 4.0);
    if (n % 2 == 0) {
      const int a = n % 3, sgn = (n / 3) % 2 ? 1 : -1;
      const auto plane =
          nb_where([&](Coord o) { return o[a] == 0 || (n % 4 == 0 && o[a] == sgn); });
      for (int b = 0; b < 27; ++b) S[b] = S[b] != plane[b];
    }
    const bool m26 = is_mr_surface_point(S, Connectivity::TwentySix);
    const bool m6 = is_mr_surface_point(S, Connectivity::Six);
    EXPECT_EQ(m26, test::oracle_mr(S, Connectivity::TwentySix)) << n;
    EXPECT_EQ(m6, test::oracle_mr(S, Connectivity::Six)) << n;
    passes26 += m26;
    passes6 += m6;
  }
  EXPECT_GT(passes26, 50);
  EXPECT_GT(passes6, 50);
}

TEST(MrSurfacePoint, PlaneIsSurfaceForBothPairs) {
  const auto S = nb_where([](Coord o) { return o.k == 0; });
  EXPECT_TRUE(is_mr_surface_point(S, Connectivity::TwentySix));
  EXPECT_TRUE(is_mr_surface_point(S, Connectivity::Six));
}

TEST(MrSurfacePoint, DiagonalNaivePlaneIsTwentySixSurfaceOnly) {
  // Naive plane x + y = 0: 18-connected staircase, 6-thin; Z^3 − S is one 26-component locally.
  const auto S = nb_where([](Coord o) { return o.i + o.j == 0; });
  EXPECT_TRUE(is_mr_surface_point(S, Connectivity::TwentySix));
  EXPECT_FALSE(is_mr_surface_point(S, Connectivity::Six));
}

TEST(MbaClassName, FollowsTheTable) {
  EXPECT_EQ(mba_class_name(3, 0), "interior");
  EXPECT_EQ(mba_class_name(0, 1), "isolated");
  EXPECT_EQ(mba_class_name(1, 1), "border");
  EXPECT_EQ(mba_class_name(2, 1), "curve");
  EXPECT_EQ(mba_class_name(3, 1), "curves junction");
  EXPECT_EQ(mba_class_name(1, 2), "surface");
  EXPECT_EQ(mba_class_name(2, 2), "surface-curve junction");
  EXPECT_EQ(mba_class_name(1, 3), "surfaces junction");
  EXPECT_EQ(mba_class_name(4, 5), "surfaces-curve junction");
  EXPECT_THROW(mba_class_name(-1, 2), InvalidInput);
}

}  // namespace
}  // namespace vox
