// SPDX-License-Identifier: GPL-3.0-or-later
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <functional>
#include <random>
#include <set>

#include "support/surface_oracles.hpp"
#include "vox/core/error.hpp"
#include "vox/surface/surface.hpp"

namespace vox {
namespace {

using test::PaddedObject;

const Connectivity k6 = Connectivity::Six, k26 = Connectivity::TwentySix;

std::string oracle_mba_name(int C, int Cbar) {
  if (Cbar == 0) return "interior";
  if (C == 0) return "isolated";
  if (Cbar == 1) return C == 1 ? "border" : (C == 2 ? "curve" : "curves junction");
  if (Cbar == 2) return C == 1 ? "surface" : "surface-curve junction";
  return C == 1 ? "surfaces junction" : "surfaces-curve junction";
}

/// Every check recomputed by brute force on the whole grid padded by two layers.
std::vector<CheckResult> oracle_checks(const Scene& scene, ObjectId id, Border border,
                                       std::size_t max_ex) {
  const PaddedObject P = test::padded(scene, id, border);
  std::vector<Coord> O, S;  // padded coordinates, linear order
  P.for_each([&](Coord c) {
    if (P.in_o(c)) O.push_back(c);
    if (P.in_s(c)) S.push_back(c);
  });
  Coord lo = O.front(), hi = O.front();
  for (Coord c : O)
    for (int a = 0; a < 3; ++a) lo[a] = std::min(lo[a], c[a]), hi[a] = std::max(hi[a], c[a]);

  std::vector<CheckResult> out;
  auto finish = [&](CheckResult r) {
    r.fraction = r.tested ? double(r.tested - r.failed) / double(r.tested) : 1.0;
    out.push_back(std::move(r));
  };
  auto per_point = [&](std::string name, const std::function<bool(Coord)>& ok) {
    CheckResult r;
    r.name = std::move(name);
    r.tested = S.size();
    for (Coord p : S)
      if (!ok(p)) {
        ++r.failed;
        if (r.examples.size() < max_ex) r.examples.push_back(P.to_grid(p));
      }
    r.pass = r.failed == 0;
    return r;
  };
  auto nbhd = [&](Coord p, const std::function<bool(Coord)>& f) { return test::nb_of(p, f); };
  const auto in_s = [&](Coord c) { return P.in_s(c); };
  const auto in_o = [&](Coord c) { return P.in_o(c); };

  {  // o6_connected
    std::vector<int> label;
    const int n = test::flood(P, in_o, k6, label);
    std::vector<std::size_t> size(n, 0);
    for (Coord c : O) ++size[label[P.at(c)]];
    const int big = int(std::max_element(size.begin(), size.end()) - size.begin());
    CheckResult r;
    r.name = "o6_connected";
    r.tested = O.size();
    for (Coord c : O)
      if (label[P.at(c)] != big) {
        ++r.failed;
        if (r.examples.size() < max_ex) r.examples.push_back(P.to_grid(c));
      }
    r.pass = n == 1;
    finish(r);
  }
  for (Connectivity a : {k26, k6}) {
    finish(per_point(a == k26 ? "s26_touches_inside" : "s6_touches_inside", [&](Coord p) {
      for (Coord q : O)
        if (P.in_i(q) && adjacent(p, q, a)) return true;
      return false;
    }));
  }
  for (Connectivity a : {k6, k26}) {
    std::vector<int> label;
    const int n = test::flood(
        P, [&](Coord c) { return !P.in_s(c); }, a, label);
    CheckResult r = per_point(a == k6 ? "separating(6)" : "separating(26)", [&](Coord p) {
      std::set<int> seen;
      for (int q = 0; q < 26; ++q) {
        const Coord d = p + kOffsets26[q];
        if (adjacent(p, d, a) && !P.in_s(d)) seen.insert(label[P.at(d)]);
      }
      return seen.size() == 2;
    });
    r.pass = r.pass && n == 2;
    finish(r);
  }
  finish(per_point("mr(26,6)", [&](Coord p) { return test::oracle_mr(nbhd(p, in_s), k26); }));
  finish(per_point("mr(6,26)", [&](Coord p) { return test::oracle_mr(nbhd(p, in_s), k6); }));
  for (Connectivity kappa : {k26, k6}) {
    const Connectivity lambda = kappa == k26 ? k6 : k26;
    std::map<std::string, std::size_t> hist;
    CheckResult r = per_point(kappa == k26 ? "mba_class(26,6)" : "mba_class(6,26)", [&](Coord p) {
      const auto X = nbhd(p, in_s);
      const std::string name =
          oracle_mba_name(test::oracle_t(X, kappa), test::oracle_t(X, lambda, true));
      ++hist[name];
      return name == "surface";
    });
    r.histogram = hist;
    finish(r);
  }
  finish(
      per_point("simple(26,6)", [&](Coord p) { return test::oracle_simple(nbhd(p, in_o), k26); }));
  finish(
      per_point("simple(6,26)", [&](Coord p) { return test::oracle_simple(nbhd(p, in_o), k6); }));

  for (int which = 0; which < 2; ++which) {  // well_composed(O), well_composed(I)
    auto in = [&](Coord c) { return which == 0 ? P.in_o(c) : P.in_i(c); };
    CheckResult r;
    r.name = which == 0 ? "well_composed(O)" : "well_composed(I)";
    for (int k = lo.k - 1; k <= hi.k; ++k)
      for (int j = lo.j - 1; j <= hi.j; ++j)
        for (int i = lo.i - 1; i <= hi.i; ++i) {
          const Coord c{i, j, k};
          std::size_t crit = 0;
          // Squares: the window's two free axes a, b.
          for (auto [a, b] : {std::pair{0, 1}, std::pair{0, 2}, std::pair{1, 2}}) {
            std::vector<Coord> inside;
            for (int u = 0; u < 2; ++u)
              for (int v = 0; v < 2; ++v) {
                Coord q = c;
                q[a] += u;
                q[b] += v;
                if (in(q)) inside.push_back(q);
              }
            if (inside.size() == 2 && inside[0][a] != inside[1][a] && inside[0][b] != inside[1][b])
              ++crit;
          }
          std::vector<Coord> cin, cout;
          for (int u = 0; u < 8; ++u) {
            const Coord q = c + Coord{u & 1, (u >> 1) & 1, u >> 2};
            (in(q) ? cin : cout).push_back(q);
          }
          for (auto* two : {&cin, &cout})
            if (two->size() == 2 && test::linf((*two)[0] - (*two)[1]) == 1 &&
                test::l1((*two)[0] - (*two)[1]) == 3)
              ++crit;
          r.tested += 4;
          r.failed += crit;
          if (crit && r.examples.size() < max_ex) r.examples.push_back(P.to_grid(c));
        }
    r.pass = r.failed == 0;
    finish(r);
  }
  // tunnels26 / i_tunnels26: BFS inside the spanned box, over the whole padded grid, for the
  // 26-steps that cross X = O / X = I.
  auto tunnels = [&](std::string name, const std::function<bool(Coord)>& in_x) {
    CheckResult r;
    r.name = std::move(name);
    P.for_each([&](Coord a) {
      if (in_x(a)) return;
      for (int q = 0; q < 26; ++q) {
        const Coord b = a + kOffsets26[q];
        if (!(a < b) || !P.contains(b) || in_x(b) || adjacent(a, b, k6)) continue;
        Coord blo, bhi;
        for (int ax = 0; ax < 3; ++ax)
          blo[ax] = std::min(a[ax], b[ax]), bhi[ax] = std::max(a[ax], b[ax]);
        bool inner = true;  // both ends in the bbox of O grown by 1
        for (int ax = 0; ax < 3; ++ax)
          inner =
              inner && std::min(a[ax], b[ax]) >= lo[ax] - 1 && std::max(a[ax], b[ax]) <= hi[ax] + 1;
        std::set<Coord> seen{a};
        std::vector<Coord> todo{a};
        while (!todo.empty()) {
          const Coord c = todo.back();
          todo.pop_back();
          for (int f = 0; f < 6; ++f) {
            const Coord d = c + kOffsets26[f];
            bool in_box = true;
            for (int ax = 0; ax < 3; ++ax) in_box = in_box && d[ax] >= blo[ax] && d[ax] <= bhi[ax];
            if (in_box && !in_x(d) && seen.insert(d).second) todo.push_back(d);
          }
        }
        r.tested += inner;
        if (!seen.count(b)) {
          EXPECT_TRUE(inner);
          ++r.failed;
          if (r.examples.size() < max_ex) r.examples.push_back(P.to_grid(a));
        }
      }
    });
    r.pass = r.failed == 0;
    return r;
  };
  finish(tunnels("tunnels26", in_o));
  {  // separating_components(α): per 26-component C of S, flood Z^3 − C on the padded grid.
    std::vector<int> s_label;
    const int K = test::flood(P, in_s, k26, s_label);
    for (Connectivity a : {k6, k26}) {
      std::vector<char> ok(P.o.size(), 0);
      for (int c = 0; c < K; ++c) {
        std::vector<int> label;
        const auto not_c = [&](Coord x) { return !(P.in_s(x) && s_label[P.at(x)] == c); };
        const int n = test::flood(P, not_c, a, label);
        for (Coord p : S) {
          if (s_label[P.at(p)] != c) continue;
          std::set<int> seen;
          for (int q = 0; q < 26; ++q) {
            const Coord d = p + kOffsets26[q];
            if (adjacent(p, d, a) && not_c(d)) seen.insert(label[P.at(d)]);
          }
          ok[P.at(p)] = n == 2 && seen.size() == 2;
        }
      }
      CheckResult r = per_point(a == k6 ? "separating_components(6)" : "separating_components(26)",
                                [&](Coord p) { return ok[P.at(p)] != 0; });
      finish(r);
    }
  }
  finish(tunnels("i_tunnels26", [&](Coord c) { return P.in_i(c); }));
  return out;
}

void expect_same(const std::vector<CheckResult>& got, const std::vector<CheckResult>& want,
                 bool compare_examples, const std::string& what) {
  ASSERT_EQ(got.size(), want.size()) << what;
  for (std::size_t n = 0; n < got.size(); ++n) {
    SCOPED_TRACE(what + " " + want[n].name);
    EXPECT_EQ(got[n].name, want[n].name);
    EXPECT_EQ(got[n].pass, want[n].pass);
    EXPECT_EQ(got[n].tested, want[n].tested);
    EXPECT_EQ(got[n].failed, want[n].failed);
    EXPECT_DOUBLE_EQ(got[n].fraction, want[n].fraction);
    EXPECT_EQ(got[n].histogram, want[n].histogram);
    if (compare_examples) {
      EXPECT_EQ(got[n].examples, want[n].examples);
    }
  }
}

const CheckResult& find(const std::vector<CheckResult>& rs, const std::string& name) {
  for (const auto& r : rs)
    if (r.name == name) return r;
  throw std::runtime_error("no check " + name);
}

/// Random blob: noise (object 1 and a few voxels of object 2) or a union of random balls.
Scene random_scene(unsigned seed, int n, bool balls) {
  std::mt19937 rng(seed);
  if (!balls) {
    std::uniform_int_distribution<int> pick(0, 19);
    return test::make_scene({n, n, n}, [&](Coord) {
      const int v = pick(rng);
      return ObjectId(v < 11 ? 1 : (v < 13 ? 2 : 0));
    });
  }
  std::uniform_real_distribution<double> pos(1.0, n - 2.0), rad(1.0, 2.6);
  std::vector<std::pair<Vec3, double>> bs;
  for (int b = 0; b < 4; ++b) bs.push_back({Vec3(pos(rng), pos(rng), pos(rng)), rad(rng)});
  return test::make_scene({n, n, n}, [&](Coord c) {
    for (auto& [ctr, r] : bs)
      if ((c.vec() - ctr).squaredNorm() <= r * r) return ObjectId(1);
    return ObjectId(0);
  });
}

TEST(CheckObject, ReturnsTheNamedChecksInOrder) {
  const auto rs = check_object(classify(random_scene(1, 6, true)), 1);
  const std::vector<std::string> names = {"o6_connected",
                                          "s26_touches_inside",
                                          "s6_touches_inside",
                                          "separating(6)",
                                          "separating(26)",
                                          "mr(26,6)",
                                          "mr(6,26)",
                                          "mba_class(26,6)",
                                          "mba_class(6,26)",
                                          "simple(26,6)",
                                          "simple(6,26)",
                                          "well_composed(O)",
                                          "well_composed(I)",
                                          "tunnels26",
                                          "separating_components(6)",
                                          "separating_components(26)",
                                          "i_tunnels26"};
  ASSERT_EQ(rs.size(), names.size());
  for (std::size_t n = 0; n < names.size(); ++n) {
    EXPECT_EQ(rs[n].name, names[n]);
    EXPECT_FALSE(rs[n].detail.empty());
    EXPECT_LE(rs[n].examples.size(), 5u);
  }
}

TEST(CheckObject, MatchesBruteForceOnRandomNoise) {
  for (unsigned seed = 1; seed <= 6; ++seed)
    for (Border b : {Border::Six, Border::TwentySix}) {
      const Scene scene = random_scene(seed, 6, false);
      const ClassifiedScene cs = classify(scene, b);
      for (ObjectId id : {ObjectId(1), ObjectId(2)}) {
        const std::string what = "seed " + std::to_string(seed) + " border " +
                                 std::to_string(int(b)) + " id " + std::to_string(id);
        expect_same(check_object(cs, id, {.max_examples = 1000}), oracle_checks(scene, id, b, 1000),
                    true, what);
        expect_same(check_object(cs, id), oracle_checks(scene, id, b, 5), true, what + " (5)");
      }
    }
}

TEST(CheckObject, MatchesBruteForceOnRandomBallUnions) {
  for (unsigned seed = 1; seed <= 8; ++seed)
    for (Border b : {Border::Six, Border::TwentySix}) {
      const Scene scene = random_scene(seed, 8, true);
      const std::string what = "seed " + std::to_string(seed) + " border " + std::to_string(int(b));
      expect_same(check_object(classify(scene, b), 1, {.max_examples = 1000}),
                  oracle_checks(scene, 1, b, 1000), true, what);
    }
}

Scene transformed(const Scene& s, int kind) {
  const int n = s.spec().dims[0];
  return test::make_scene(s.spec().dims, [&](Coord c) {
    Coord src;
    switch (kind) {
      case 0:
        src = {c.j, n - 1 - c.i, c.k};
        break;  // 90° about z
      case 1:
        src = {c.i, c.k, n - 1 - c.j};
        break;  // 90° about x
      default:
        src = {n - 1 - c.i, c.j, c.k};
        break;  // mirror x
    }
    return s.ids.at(src);
  });
}

TEST(CheckObject, InvariantUnderRotationsAndMirror) {
  for (unsigned seed = 11; seed <= 14; ++seed) {
    const Scene base = random_scene(seed, 9, seed % 2 == 0);
    for (Border b : {Border::Six, Border::TwentySix}) {
      const auto want = check_object(classify(base, b), 1);
      for (int kind = 0; kind < 3; ++kind)
        expect_same(check_object(classify(transformed(base, kind), b), 1), want, false,
                    "seed " + std::to_string(seed) + " transform " + std::to_string(kind));
    }
  }
}

TEST(CheckObject, ThrowsOnEmptyObjectOrUnclassifiedScene) {
  const Scene scene = random_scene(3, 6, true);
  EXPECT_THROW(check_object(classify(scene), 7), InvalidInput);
  ClassifiedScene bad{scene, Grid3<Label>(scene.spec(), Label::Empty), Border::Six};
  EXPECT_THROW(check_object(bad, 1), InvalidInput);
}

/// Solid box [lo, hi] in an n^3 grid.
Scene box_scene(int n, Coord lo, Coord hi) {
  return test::make_scene({n, n, n}, [&](Coord c) {
    for (int a = 0; a < 3; ++a)
      if (c[a] < lo[a] || c[a] > hi[a]) return ObjectId(0);
    return ObjectId(1);
  });
}

std::set<Coord> failing(const std::vector<CheckResult>& rs, const std::string& name) {
  const CheckResult& r = find(rs, name);
  EXPECT_EQ(r.examples.size(), r.failed) << name << ": raise max_examples";
  return {r.examples.begin(), r.examples.end()};
}

TEST(CheckObjectFixture, ThickCubeBorder6PassesMr626FailsMr266AtEdgesAndCorners) {
  const Coord lo{2, 2, 2}, hi{7, 7, 7};  // 6×6×6
  const auto rs = check_object(classify(box_scene(10, lo, hi)), 1, {.max_examples = 10000});
  EXPECT_TRUE(find(rs, "mr(6,26)").pass);
  EXPECT_TRUE(find(rs, "o6_connected").pass);
  EXPECT_TRUE(find(rs, "separating(26)").pass);
  EXPECT_TRUE(find(rs, "tunnels26").pass);
  EXPECT_TRUE(find(rs, "well_composed(O)").pass);
  const auto fails = failing(rs, "mr(26,6)");
  // By construction: the edge and corner points (two or three coordinates extreme) fail (I is not
  // 6-adjacent to them), and so do the face points next to an edge: their surface neighbour q
  // across the edge is 6-adjacent to I but not to the outside part of N*26(p) (condition iii).
  auto extreme = [&](int v, int a) { return v == lo[a] || v == hi[a]; };
  auto near = [&](int v, int a) { return v <= lo[a] + 1 || v >= hi[a] - 1; };
  std::set<Coord> want, edges;
  for (int k = lo.k; k <= hi.k; ++k)
    for (int j = lo.j; j <= hi.j; ++j)
      for (int i = lo.i; i <= hi.i; ++i) {
        const Coord c{i, j, k};
        int ext = 0, close = 0;
        for (int a = 0; a < 3; ++a) ext += extreme(c[a], a), close += near(c[a], a);
        if (ext >= 2) edges.insert(c);
        if (ext >= 1 && close >= 2) want.insert(c);
      }
  EXPECT_EQ(fails, want);
  // Edge and corner points are not 6-adjacent to I: separating(6) and s6 fail exactly there.
  EXPECT_EQ(failing(rs, "separating(6)"), edges);
  EXPECT_EQ(failing(rs, "s6_touches_inside"), edges);
  EXPECT_EQ(edges.size(), 12u * 4u + 8u);
  for (Coord c : edges) EXPECT_TRUE(fails.count(c));
  // Face points away from the edges pass.
  EXPECT_FALSE(fails.count({4, 4, lo.k}));
}

Scene l_prism_scene() {
  // L-shaped prism: [2,11]^2 minus the quadrant x,y ≥ 7, extruded over z ∈ [2,11].
  return test::make_scene({14, 14, 14}, [](Coord c) {
    const bool in_box = c.i >= 2 && c.i <= 11 && c.j >= 2 && c.j <= 11 && c.k >= 2 && c.k <= 11;
    return ObjectId(in_box && !(c.i >= 7 && c.j >= 7) ? 1 : 0);
  });
}

TEST(CheckObjectFixture, ConcaveEdgeFailsMr626ForBorder6NotBorder26) {
  const Scene scene = l_prism_scene();
  const auto r6 = check_object(classify(scene, Border::Six), 1, {.max_examples = 10000});
  const auto r26 = check_object(classify(scene, Border::TwentySix), 1, {.max_examples = 10000});
  const auto fails6 = failing(r6, "mr(6,26)");
  const auto fails26 = failing(r26, "mr(6,26)");
  // The concave edge runs along (6,6,z); with border6 it is inside, and its two surface
  // neighbours (6,7,z), (7,6,z) see S ∩ N*26 split in two 6-components.
  for (int z = 4; z <= 9; ++z) {
    EXPECT_TRUE(fails6.count({6, 7, z})) << z;
    EXPECT_TRUE(fails6.count({7, 6, z})) << z;
    for (int dx = -1; dx <= 2; ++dx)
      for (int dy = -1; dy <= 2; ++dy) EXPECT_FALSE(fails26.count({6 + dx, 6 + dy, z}));
  }
  // Away from the concave edge border6 passes (z in the middle of the prism).
  for (Coord c : fails6)
    if (c.k >= 4 && c.k <= 9) {
      EXPECT_TRUE(c.i >= 5 && c.i <= 8 && c.j >= 5 && c.j <= 8) << c.i << "," << c.j;
    }
}

TEST(CheckObjectFixture, OneVoxelPlaneIsTwentySixSixSurfaceAwayFromItsRim) {
  const Scene scene = box_scene(16, {1, 1, 7}, {14, 14, 7});
  const auto rs = check_object(classify(scene), 1, {.max_examples = 10000});
  const CheckResult& mr = find(rs, "mr(26,6)");
  EXPECT_EQ(mr.tested, 14u * 14u);
  for (Coord c : failing(rs, "mr(26,6)"))
    EXPECT_TRUE(c.i == 1 || c.j == 1 || c.i == 14 || c.j == 14) << c.i << "," << c.j;
  EXPECT_GT(mr.fraction, 0.7);
  EXPECT_FALSE(find(rs, "s26_touches_inside").pass);  // no inside points at all
  EXPECT_EQ(find(rs, "mba_class(26,6)").histogram.at("surface"), 12u * 12u);
  EXPECT_EQ(find(rs, "simple(26,6)").failed, 12u * 12u);  // plane points are not simple
}

TEST(CheckObjectFixture, ThinDiagonalPlaneHasTunnelsThickBallHasNone) {
  // Staircase plane 15 ≤ x+y+z ≤ 16: 6-connected, but a 26-step along (1,1,1) crosses it.
  const Scene plane = test::make_scene({12, 12, 12}, [](Coord c) {
    const int s = c.i + c.j + c.k;
    const bool in = c.i >= 1 && c.j >= 1 && c.k >= 1 && c.i <= 10 && c.j <= 10 && c.k <= 10;
    return ObjectId(in && s >= 15 && s <= 16 ? 1 : 0);
  });
  const auto rp = check_object(classify(plane), 1);
  EXPECT_TRUE(find(rp, "o6_connected").pass);
  EXPECT_GT(find(rp, "tunnels26").failed, 0u);
  EXPECT_FALSE(find(rp, "tunnels26").pass);

  const double c = 8.0, r = 6.2;
  const Scene ball = test::make_scene({17, 17, 17}, [&](Coord p) {
    return ObjectId((p.vec() - Vec3(c, c, c)).squaredNorm() <= r * r ? 1 : 0);
  });
  const auto rb = check_object(classify(ball), 1);
  EXPECT_TRUE(find(rb, "o6_connected").pass);
  EXPECT_EQ(find(rb, "tunnels26").failed, 0u);
  EXPECT_TRUE(find(rb, "s26_touches_inside").pass);
  EXPECT_TRUE(find(rb, "separating(6)").pass);
}

TEST(CheckObjectFixture, Fig2aBridgeOverACheckerboardHasTwoTunnels) {
  // (5,5,5) and (6,6,5) joined over the top: the free diagonal (6,5,5)-(5,6,5) (edge pair) and
  // the free antipodes (6,5,5)-(5,6,6) of the 2×2×2 cube (corner pair) are crossed by 26-steps
  // through surface points only.
  const std::set<Coord> o = {{5, 5, 5}, {5, 5, 6}, {6, 5, 6}, {6, 6, 6}, {6, 6, 5}};
  const Scene scene =
      test::make_scene({12, 12, 12}, [&](Coord c) { return ObjectId(o.count(c) ? 1 : 0); });
  const auto rs = check_object(classify(scene), 1);
  const CheckResult& t = find(rs, "tunnels26");
  EXPECT_EQ(t.failed, 2u);
  EXPECT_EQ(t.examples, (std::vector<Coord>{{6, 5, 5}, {6, 5, 5}}));
}

// --- separating_components(α) and i_tunnels26 -------------------------------------------------

/// Ball of radius r about c minus the ball of radius rc about cc (a cavity when inside).
Scene hollow_ball_scene(int n, Vec3 c, double r, Vec3 cc, double rc) {
  return test::make_scene({n, n, n}, [&](Coord p) {
    const bool in = (p.vec() - c).squaredNorm() <= r * r;
    const bool cavity = (p.vec() - cc).squaredNorm() <= rc * rc;
    return ObjectId(in && !cavity ? 1 : 0);
  });
}

/// Box [lo, hi] minus the cavity box [clo, chi].
Scene hollow_box_scene(int n, Coord lo, Coord hi, Coord clo, Coord chi) {
  auto in = [](Coord c, Coord a, Coord b) {
    for (int ax = 0; ax < 3; ++ax)
      if (c[ax] < a[ax] || c[ax] > b[ax]) return false;
    return true;
  };
  return test::make_scene(
      {n, n, n}, [&](Coord c) { return ObjectId(in(c, lo, hi) && !in(c, clo, chi) ? 1 : 0); });
}

/// Every check against the brute-force oracle, with all examples.
void expect_oracle(const Scene& scene, Border b, const std::string& what) {
  expect_same(check_object(classify(scene, b), 1, {.max_examples = 100000}),
              oracle_checks(scene, 1, b, 100000), true, what);
}

TEST(SeparatingComponents, HollowBallQualifiesPerComponentButNotGlobally) {
  // Ball of radius 9.3 with a concentric cavity of radius 5.2 (a shell about 4 voxels thick).
  // S (border6) has two 26-components, the outer and the inner boundary, with I between them.
  // Globally Z^3 − S has three 6-components (outside, I, cavity), so separating(6) fails; but
  // Z^3 − C_outer = {outside} ∪ {I, C_inner, cavity} and Z^3 − C_inner = {cavity} ∪ {the rest}
  // are two 6-components each, and every point of each C is 6-adjacent to both sides (a thick
  // ball's 6-border is 6-adjacent to I everywhere, outside as inside the cavity).
  const Vec3 c(11, 11, 11);
  const Scene scene = hollow_ball_scene(23, c, 9.3, c, 5.2);
  const auto rs = check_object(classify(scene), 1);
  EXPECT_TRUE(find(rs, "o6_connected").pass);
  const CheckResult& global = find(rs, "separating(6)");
  EXPECT_FALSE(global.pass);
  EXPECT_NE(global.detail.find("Z^3-S has 3 6-components"), std::string::npos) << global.detail;
  const CheckResult& per = find(rs, "separating_components(6)");
  EXPECT_TRUE(per.pass) << per.detail;
  EXPECT_EQ(per.failed, 0u);
  EXPECT_EQ(per.tested, global.tested);
  EXPECT_NE(per.detail.find("S has 2 26-components, 0 fail"), std::string::npos) << per.detail;
  // The 6-border of a ball is a staircase that a 26-path crosses: not 26-separating, per
  // component either.
  EXPECT_FALSE(find(rs, "separating(26)").pass);
  EXPECT_FALSE(find(rs, "separating_components(26)").pass);
  expect_oracle(scene, Border::Six, "hollow ball");
}

TEST(SeparatingComponents, HollowCubeShell) {
  // [2,13]^3 minus the cavity [5,10]^3: walls three voxels thick, no S point 26-adjacent to the
  // other boundary. Z^3 − S has three components for both α (outside, I, cavity; see border26).
  const Coord lo{2, 2, 2}, hi{13, 13, 13}, clo{5, 5, 5}, chi{10, 10, 10};
  const Scene scene = hollow_box_scene(16, lo, hi, clo, chi);
  {
    // border26: S = the outer layer (a coordinate 2 or 13) and the whole box surface of
    // [4,11]^3 around the cavity; I = the layer in between. Each is a closed box surface that
    // 26-separates: separating(26) fails globally (3 components), per component it passes.
    const auto rs = check_object(classify(scene, Border::TwentySix), 1);
    EXPECT_FALSE(find(rs, "separating(26)").pass);
    EXPECT_NE(find(rs, "separating(26)").detail.find("Z^3-S has 3 26-components"),
              std::string::npos);
    EXPECT_TRUE(find(rs, "separating_components(26)").pass)
        << find(rs, "separating_components(26)").detail;
    // α = 6 fails at the convex edges and corners of both boxes (not 6-adjacent to I / to the
    // cavity, as on a solid cube).
    EXPECT_FALSE(find(rs, "separating_components(6)").pass);
    expect_oracle(scene, Border::TwentySix, "hollow cube border26");
  }
  {
    // border6: the inner S is the six faces of the cavity only (a point with one coordinate
    // 4 or 11, the other two in [5,10]); the faces meet only diagonally across the concave
    // edges, one 26-component (six 6-components: hence 26-components, not 6-components).
    const auto rs = check_object(classify(scene, Border::Six), 1, {.max_examples = 100000});
    EXPECT_NE(find(rs, "separating_components(6)").detail.find("S has 2 26-components"),
              std::string::npos);
    // α = 6: exactly the outer edge and corner points fail (as separating(6) on a solid cube,
    // they are not 6-adjacent to I); the inner component passes.
    std::set<Coord> edges;
    for (int k = lo.k; k <= hi.k; ++k)
      for (int j = lo.j; j <= hi.j; ++j)
        for (int i = lo.i; i <= hi.i; ++i) {
          int ext = 0;
          for (int a = 0; a < 3; ++a)
            ext += Coord{i, j, k}[a] == lo[a] || Coord{i, j, k}[a] == hi[a];
          if (ext >= 2) edges.insert({i, j, k});
        }
    EXPECT_EQ(failing(rs, "separating_components(6)"), edges);
    EXPECT_NE(find(rs, "separating_components(6)").detail.find("2 26-components, 1 fail (0 with"),
              std::string::npos)
        << find(rs, "separating_components(6)").detail;
    // α = 26: the cavity is 26-adjacent to I past the concave edges, e.g. (5,5,5) to the inside
    // point (4,4,4), so Z^3 − C_inner is one 26-component: every inner point fails; the outer
    // component (a closed box surface) passes.
    const CheckResult& c26 = find(rs, "separating_components(26)");
    EXPECT_EQ(c26.failed, 6u * 6u * 6u);
    EXPECT_NE(c26.detail.find("1 fail (1 with Z^3-C not two 26-components)"), std::string::npos)
        << c26.detail;
    for (Coord p : failing(rs, "separating_components(26)"))
      EXPECT_TRUE(p.i >= 4 && p.i <= 11 && p.j >= 4 && p.j <= 11 && p.k >= 4 && p.k <= 11);
    expect_oracle(scene, Border::Six, "hollow cube border6");
  }
}

TEST(SeparatingComponents, SolidShapesAgreeWithGlobalSeparating) {
  // One S-component and Z^3 − S = {outside, I}: the per-component check is the global one.
  const Scene box = box_scene(10, {2, 2, 2}, {7, 7, 7});
  const double c = 8.0, r = 6.2;
  const Scene ball = test::make_scene({17, 17, 17}, [&](Coord p) {
    return ObjectId((p.vec() - Vec3(c, c, c)).squaredNorm() <= r * r ? 1 : 0);
  });
  for (const Scene* scene : {&box, &ball}) {
    const auto rs = check_object(classify(*scene), 1, {.max_examples = 10000});
    for (const char* a : {"6", "26"}) {
      const CheckResult& g = find(rs, std::string("separating(") + a + ")");
      const CheckResult& p = find(rs, std::string("separating_components(") + a + ")");
      EXPECT_EQ(p.pass, g.pass) << a;
      EXPECT_EQ(p.failed, g.failed) << a;
      EXPECT_EQ(p.examples, g.examples) << a;
    }
  }
  // The box: both pass for 26; for 6 both fail exactly at the edges and corners.
  const auto rb = check_object(classify(box), 1);
  EXPECT_TRUE(find(rb, "separating_components(26)").pass);
  EXPECT_EQ(find(rb, "separating_components(6)").failed, 12u * 4u + 8u);
  // The ball's 6-border is 6-separating: both pass for 6.
  EXPECT_TRUE(find(check_object(classify(ball), 1), "separating_components(6)").pass);
}

TEST(SeparatingComponents, OpenSheetAndCupDoNotSeparate) {
  // A one-voxel plane: S = O, one component, and Z^3 − S is connected around the rim.
  const Scene plane = box_scene(16, {1, 1, 7}, {14, 14, 7});
  // A one-voxel-thick open cup: the surface of [2,11]^3 without its top face; the inside
  // reaches the outside through the opening.
  const Scene cup = test::make_scene({14, 14, 14}, [](Coord c) {
    bool in = true, wall = false;
    for (int a = 0; a < 3; ++a) {
      in = in && c[a] >= 2 && c[a] <= 11;
      wall = wall || c[a] == 2 || (a < 2 && c[a] == 11);
    }
    return ObjectId(in && wall && c.k <= 11 ? 1 : 0);
  });
  for (const Scene* scene : {&plane, &cup})
    for (Border b : {Border::Six, Border::TwentySix}) {
      const auto rs = check_object(classify(*scene, b), 1);
      for (const char* name : {"separating_components(6)", "separating_components(26)"}) {
        const CheckResult& r = find(rs, name);
        EXPECT_FALSE(r.pass) << name;
        EXPECT_EQ(r.failed, r.tested) << name;  // the one component fails: all its points
        EXPECT_NE(r.detail.find("S has 1 26-components, 1 fail (1 with"), std::string::npos)
            << r.detail;
      }
      expect_oracle(*scene, b, scene == &plane ? "plane" : "cup");
    }
}

TEST(ITunnels, ThickSlabHasNone) {
  // Axis-aligned slab four voxels thick: I = [2,13]×[2,13]×[6,7], a box, crossed by no 26-step.
  const Scene slab = box_scene(16, {1, 1, 5}, {14, 14, 8});
  const auto rs = check_object(classify(slab), 1);
  const CheckResult& t = find(rs, "i_tunnels26");
  EXPECT_TRUE(t.pass);
  EXPECT_EQ(t.failed, 0u);
  EXPECT_GT(t.tested, 0u);
  EXPECT_EQ(t.detail, "0 26-steps cross I");
  expect_oracle(slab, Border::Six, "slab");
}

TEST(ITunnels, DiagonalStepBetweenTwoSurfacePointsCrossesI) {
  // Solid [1,10]^3 with two one-voxel holes h1 = (7,5,5), h2 = (4,6,5). By hand (border6):
  // - p = (5,5,5) and q = (6,6,5) are inside: their 6-neighbours (4..6,5,5), (5,4..6,5),
  //   (5,5,4..6) and (5..7,6,5), (6,5..7,5), (6,6,4..6) avoid both holes and lie in O.
  // - a = (6,5,5) is a surface point (6-adjacent to h1), b = (5,6,5) too (6-adjacent to h2).
  // a and b are 18-adjacent; the two other voxels of their 2×2 square are p and q, both in I,
  // so no 6-path of Z^3 − I inside the square joins them: the step a → b crosses I. The corner
  // pairs of a toward y+1, x−1 are (5,6,4) and (5,6,6), both inside (their 6-neighbours avoid
  // the holes), so they are no pairs; every other 26-step between points of Z^3 − I near the
  // holes passes beside a hole (two 6-neighbours of a hole span a square holding it). Exactly
  // one I-tunnel, reported at a. It does not cross O (h1, h2 are isolated): tunnels26 = 0.
  const Scene scene = test::make_scene({12, 12, 12}, [](Coord c) {
    const bool in = c.i >= 1 && c.j >= 1 && c.k >= 1 && c.i <= 10 && c.j <= 10 && c.k <= 10;
    const bool hole = c == Coord{7, 5, 5} || c == Coord{4, 6, 5};
    return ObjectId(in && !hole ? 1 : 0);
  });
  const ClassifiedScene cs = classify(scene);
  EXPECT_EQ(cs.labels.at({5, 5, 5}), Label::Inside);
  EXPECT_EQ(cs.labels.at({6, 6, 5}), Label::Inside);
  EXPECT_EQ(cs.labels.at({6, 5, 5}), Label::Surface);
  EXPECT_EQ(cs.labels.at({5, 6, 5}), Label::Surface);
  const auto rs = check_object(cs, 1);
  const CheckResult& t = find(rs, "i_tunnels26");
  EXPECT_FALSE(t.pass);
  EXPECT_EQ(t.failed, 1u);
  EXPECT_EQ(t.examples, (std::vector<Coord>{{6, 5, 5}}));
  EXPECT_EQ(t.detail, "1 26-steps cross I");
  EXPECT_TRUE(find(rs, "tunnels26").pass);
  expect_oracle(scene, Border::Six, "diagonal I step");
}

TEST(ITunnels, Fig2aBridgeTunnelsCrossONotI) {
  // The bridge of Fig2aBridgeOverACheckerboardHasTwoTunnels has no inside point at all: its
  // O-tunnels are not I-tunnels.
  const std::set<Coord> o = {{5, 5, 5}, {5, 5, 6}, {6, 5, 6}, {6, 6, 6}, {6, 6, 5}};
  const Scene scene =
      test::make_scene({12, 12, 12}, [&](Coord c) { return ObjectId(o.count(c) ? 1 : 0); });
  const auto rs = check_object(classify(scene), 1);
  EXPECT_EQ(find(rs, "tunnels26").failed, 2u);
  EXPECT_EQ(find(rs, "i_tunnels26").failed, 0u);
}

/// Random shells: a ball about the grid centre (radius 5.5, 6.2 or 6.8) with a random cavity
/// near its centre; for seeds ≡ 1 (mod 3) a second random hole (a cavity or a bite when it
/// reaches the rim); for seeds divisible by 4, noise voxels (tiny S-components).
Scene random_shell(unsigned seed, int n) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  auto jitter = [&](double s) -> Vec3 {  // draws in a fixed order
    const double x = u(rng) - 0.5, y = u(rng) - 0.5, z = u(rng) - 0.5;
    return Vec3(x, y, z) * s;
  };
  const Vec3 c = Vec3::Constant(n / 2);
  const double r = std::array<double, 3>{5.5, 6.2, 6.8}[seed % 3];
  std::vector<std::pair<Vec3, double>> holes;
  holes.push_back({c + jitter(2.0), 0.8 + 1.6 * u(rng)});
  if (seed % 3 == 1) holes.push_back({c + jitter(1.6 * r), 0.8 + 1.6 * u(rng)});
  std::bernoulli_distribution noise(seed % 4 == 0 ? 0.02 : 0.0);
  return test::make_scene({n, n, n}, [&](Coord p) {
    bool in = (p.vec() - c).squaredNorm() <= r * r;
    for (auto& [hc, hr] : holes) in = in && (p.vec() - hc).squaredNorm() > hr * hr;
    if (noise(rng)) in = !in;
    return ObjectId(in ? 1 : 0);
  });
}

TEST(CheckObject, MatchesBruteForceOnRandomShellsWithCavities) {
  int passes[2] = {0, 0}, multi = 0;
  for (unsigned seed = 1; seed <= 12; ++seed)
    for (Border b : {Border::Six, Border::TwentySix}) {
      const Scene scene = random_shell(seed, 16);
      const std::string what = "seed " + std::to_string(seed) + " border " + std::to_string(int(b));
      expect_oracle(scene, b, what);
      const auto rs = check_object(classify(scene, b), 1);
      passes[0] += find(rs, "separating_components(6)").pass;
      passes[1] += find(rs, "i_tunnels26").pass;
      multi += find(rs, "separating_components(6)").detail.rfind("S has 1 ", 0) != 0;
    }
  // The sample is not degenerate: several S-components, and both predicates vary.
  EXPECT_GT(multi, 0);
  EXPECT_GT(passes[0], 0);
  EXPECT_LT(passes[0], 24);
  EXPECT_GT(passes[1], 0);
  EXPECT_LT(passes[1], 24);
  RecordProperty("separating_components6_passes", passes[0]);
  RecordProperty("i_tunnel_free", passes[1]);
  RecordProperty("several_components", multi);
}

}  // namespace
}  // namespace vox
