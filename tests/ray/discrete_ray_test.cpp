// SPDX-License-Identifier: GPL-3.0-or-later
// Discrete rays against independent exact oracles (boost::multiprecision rationals): a plain
// Amanatides–Woo walk on exact crossing parameters, the naive-line formula, and exact
// segment/cube intersection tests (closed and open cubes) for every listed voxel and every
// 26-neighbour of the ray.
#include <gtest/gtest.h>

#include <boost/multiprecision/cpp_int.hpp>

#include <algorithm>
#include <cmath>
#include <random>
#include <set>
#include <sstream>
#include <vector>

#include "vox/ray/discrete_ray.hpp"

namespace vox {
namespace {

using BigInt = boost::multiprecision::cpp_int;
using Q = boost::multiprecision::cpp_rational;
using Dims = std::array<int, 3>;

const RayOptions k26{RayModel::TwentySix, TiePolicy::FixedAxisOrder};
const RayOptions k6{RayModel::Six, TiePolicy::FixedAxisOrder};
const RayOptions k6s{RayModel::Six, TiePolicy::Supercover};
const RayOptions kMixed{RayModel::Mixed, TiePolicy::FixedAxisOrder};
const RayOptions kMixedS{RayModel::Mixed, TiePolicy::Supercover};

std::vector<Coord> walk(Coord p, const RayTarget& t, const Dims& dims, const RayOptions& o,
                        const Grid3<std::uint8_t>* near = nullptr) {
  std::vector<Coord> out;
  for (Coord q : ray_voxels(p, t, dims, o, near)) {
    out.push_back(q);
    if (out.size() > 100000) break;  // a runaway walk fails the tests below
  }
  return out;
}

bool inside(Coord c, const Dims& d) {
  return GridSpec{d}.contains(c);
}

BigInt floor_div(const BigInt& n, const BigInt& d) {  // d > 0
  BigInt q = n / d;
  if (n % d != 0 && n < 0) q -= 1;
  return q;
}

/// u = c − p (or the direction) as exact rationals.
struct Exact {
  Coord p;
  bool is_point;
  std::array<Q, 3> u;
  std::array<Q, 3> c;  // point targets only
};

Exact exact_of(Coord p, const RayTarget& t) {
  Exact e{p, t.is_point, {}, {}};
  for (int b = 0; b < 3; ++b) {
    if (t.is_point) {
      e.c[b] = Q(t.point_is[b]);
      e.u[b] = e.c[b] - p[b];
    } else {
      e.u[b] = Q(t.direction[b]);
    }
  }
  return e;
}

int sgn(const Q& x) {
  return x > 0 ? 1 : (x < 0 ? -1 : 0);
}
Q qabs(const Q& x) {
  return x < 0 ? Q(-x) : x;
}
BigInt qfloor(const Q& x) {
  return floor_div(boost::multiprecision::numerator(x), boost::multiprecision::denominator(x));
}
int rhu(const Q& x) {
  return static_cast<int>(qfloor(x + Q(1, 2)));
}

Coord rhu_c(const Exact& e) {
  return {rhu(e.c[0]), rhu(e.c[1]), rhu(e.c[2])};
}

/// Reference 6-walk: next crossing parameters (n_b + 1/2)/|u_b| as exact rationals.
std::vector<Coord> ref_six(const Exact& e, const Dims& dims, TiePolicy ties) {
  std::vector<Coord> out;
  Coord v = e.p;
  int n[3] = {0, 0, 0};
  const Q half(1, 2);
  while (true) {
    bool any = false;
    Q best;
    Q tau[3];
    bool cand[3] = {false, false, false};
    for (int b = 0; b < 3; ++b) {
      if (e.u[b] == 0) continue;
      const Q dist = n[b] + half;
      if (e.is_point) {
        const Q a = qabs(e.u[b]);
        const bool ok =
            ties == TiePolicy::Supercover ? dist <= a : (dist < a || (dist == a && e.u[b] > 0));
        if (!ok) continue;
      }
      tau[b] = dist / qabs(e.u[b]);
      cand[b] = true;
      if (!any || tau[b] < best) best = tau[b];
      any = true;
    }
    if (!any) return out;
    int tied = 0;
    for (int b = 0; b < 3; ++b)
      if (cand[b] && tau[b] == best) tied |= 1 << b;
    if (ties == TiePolicy::FixedAxisOrder || std::popcount(unsigned(tied)) == 1) {
      const int b = std::countr_zero(unsigned(tied));
      v[b] += sgn(e.u[b]);
      if (!inside(v, dims)) return out;
      ++n[b];
      out.push_back(v);
      continue;
    }
    for (int sub = 1; sub < 8; ++sub) {
      if (sub & ~tied) continue;
      Coord w = v;
      for (int b = 0; b < 3; ++b)
        if (sub >> b & 1) w[b] += sgn(e.u[b]);
      if (inside(w, dims)) out.push_back(w);
    }
    for (int b = 0; b < 3; ++b)
      if (tied >> b & 1) v[b] += sgn(e.u[b]), ++n[b];
    if (!inside(v, dims)) return out;
  }
}

int driving_axis(const Exact& e) {
  int a = 0;
  for (int b = 1; b < 3; ++b)
    if (qabs(e.u[b]) > qabs(e.u[a])) a = b;
  return a;
}

/// Reference naive line: p_b + rhu(u_b·t/|u_a|), point target ending as documented.
/// `toward_p`: halves rounded toward p instead of up (the 26-steps of Mixed).
std::vector<Coord> ref_26(const Exact& e, const Dims& dims, bool toward_p = false) {
  std::vector<Coord> out;
  const int a = driving_axis(e);
  const Q A = qabs(e.u[a]);
  const long T = e.is_point ? std::labs(rhu(e.c[a]) - e.p[a]) : 1L << 40;
  for (long t = 1; t <= T; ++t) {
    Coord v = e.p;
    for (int b = 0; b < 3; ++b) {
      const Q x = e.u[b] * t / A;
      if (!toward_p) {
        v[b] += rhu(x);
      } else {
        const Q m = qabs(x) + Q(1, 2);
        BigInt k = qfloor(m);
        if (Q(k) == m) k -= 1;
        v[b] += sgn(x) * static_cast<int>(k);
      }
    }
    if (!inside(v, dims)) return out;
    out.push_back(v);
  }
  if (e.is_point) {
    const Coord f = rhu_c(e);
    const Coord last = out.empty() ? e.p : out.back();
    if (f != last && inside(f, dims)) out.push_back(f);
  }
  return out;
}

enum class Meet { None, Boundary, Interior };

/// Exact intersection of the closed segment (or half-line) with the cube of voxel v:
/// Interior = meets the open cube, Boundary = meets only its boundary. Also the entry
/// parameter (smallest τ in the closed cube).
Meet meet(const Exact& e, Coord v, Q* entry = nullptr) {
  bool have_lo = false, have_hi = false;
  Q lo, hi;
  for (int b = 0; b < 3; ++b) {
    const Q d = Q(v[b] - e.p[b]);
    if (e.u[b] == 0) {
      if (d != 0) return Meet::None;
      continue;
    }
    Q t0 = (d - Q(1, 2)) / e.u[b], t1 = (d + Q(1, 2)) / e.u[b];
    if (t0 > t1) std::swap(t0, t1);
    if (!have_lo || t0 > lo) lo = t0;
    if (!have_hi || t1 < hi) hi = t1;
    have_lo = have_hi = true;
  }
  const Q a = std::max(lo, Q(0));
  const bool closed = e.is_point ? a <= std::min(hi, Q(1)) : a <= hi;
  if (!closed) return Meet::None;
  if (entry) *entry = a;
  const bool open = lo < hi && hi > 0 && (!e.is_point || lo < 1);
  return open ? Meet::Interior : Meet::Boundary;
}

/// Geometric checks of a 6 ray (both tie policies) with exact cube tests.
void check_six_geometry(const Exact& e, const Dims& dims, const std::vector<Coord>& R,
                        TiePolicy ties) {
  std::set<Coord> in(R.begin(), R.end());
  ASSERT_EQ(in.size(), R.size()) << "a voxel is listed twice";
  ASSERT_FALSE(in.count(e.p)) << "p is listed";
  Q prev_entry = 0;
  Coord prev = e.p;
  for (Coord v : R) {
    ASSERT_TRUE(inside(v, dims));
    Q entry;
    ASSERT_NE(meet(e, v, &entry), Meet::None) << "closed cube misses the segment";
    ASSERT_GE(entry, prev_entry) << "voxels out of order";
    prev_entry = entry;
    if (ties == TiePolicy::FixedAxisOrder) {
      ASSERT_TRUE(adjacent(prev, v, Connectivity::Six));
    }
    prev = v;
  }
  // Completeness: the voxels whose open (closed) cube meets the segment form a 26-connected
  // set containing p, so checking the 26-neighbours of the ray suffices.
  std::set<Coord> done;
  std::vector<Coord> around(R.begin(), R.end());
  around.push_back(e.p);
  for (Coord v : around)
    for (Coord d : kOffsets26) {
      const Coord w = v + d;
      if (!inside(w, dims) || w == e.p || in.count(w) || !done.insert(w).second) continue;
      const Meet m = meet(e, w);
      if (ties == TiePolicy::Supercover)
        ASSERT_EQ(m, Meet::None) << "closed cube meets the segment but is not listed";
      else
        ASSERT_NE(m, Meet::Interior) << "open cube crossed but not listed";
    }
}

/// Dense sampling: every sample point inside an open cube of the grid lies in a listed voxel.
void check_samples(const Exact& e, const Dims& dims, const std::vector<Coord>& R, int K) {
  std::set<Coord> in(R.begin(), R.end());
  in.insert(e.p);
  Q len = 0;
  for (int b = 0; b < 3; ++b) len = std::max(len, qabs(e.u[b]));
  const Q span = e.is_point ? Q(1) : Q(dims[0] + dims[1] + dims[2]) / len;
  for (int k = 0; k <= K; ++k) {
    const Q tau = span * k / K;
    Coord v;
    bool boundary = false;
    for (int b = 0; b < 3; ++b) {
      const Q x = e.p[b] + tau * e.u[b] + Q(1, 2);
      const BigInt f = qfloor(x);
      boundary |= Q(f) == x;
      v[b] = static_cast<int>(std::clamp<BigInt>(f, -1000, 1000000));
    }
    if (boundary) continue;
    if (!inside(v, dims)) break;  // left the grid: nothing later is listed
    ASSERT_TRUE(in.count(v)) << "sample at τ = " << tau << " in an unlisted voxel";
  }
}

void check_26(const Exact& e, const std::vector<Coord>& R) {
  Coord prev = e.p;
  const int a = driving_axis(e);
  const Q A = qabs(e.u[a]);
  for (std::size_t i = 0; i < R.size(); ++i) {
    ASSERT_TRUE(adjacent(prev, R[i], Connectivity::TwentySix));
    prev = R[i];
    const bool last_extra = e.is_point && i + 1 == R.size() && i > 0 && R[i][a] == R[i - 1][a];
    if (last_extra) continue;
    // One voxel per slice, within 1/2 of the line on the minor axes (x.5 rounded up).
    ASSERT_EQ(std::abs(R[i][a] - e.p[a]), static_cast<int>(i) + 1);
    const Q t = Q(std::abs(R[i][a] - e.p[a]));
    for (int b = 0; b < 3; ++b) {
      const Q diff = Q(R[i][b] - e.p[b]) - e.u[b] * t / A;
      ASSERT_TRUE(diff > Q(-1, 2) && diff <= Q(1, 2)) << "axis " << b << " diff " << diff;
    }
  }
}

std::string describe(Coord p, const RayTarget& t) {
  std::ostringstream s;
  s.precision(17);
  s << "p=(" << p.i << "," << p.j << "," << p.k << ") ";
  if (t.is_point)
    s << "c=(" << t.point_is.x() << "," << t.point_is.y() << "," << t.point_is.z() << ")";
  else
    s << "d=(" << t.direction.x() << "," << t.direction.y() << "," << t.direction.z() << ")";
  return s.str();
}

/// Everything on one ray: every model against its oracle and the geometric checks.
void check_ray(Coord p, const RayTarget& t, const Dims& dims, bool geometry = true) {
  SCOPED_TRACE(describe(p, t));
  const Exact e = exact_of(p, t);
  const auto r26 = walk(p, t, dims, k26);
  ASSERT_EQ(r26, ref_26(e, dims));
  check_26(e, r26);
  for (const RayOptions& o : {k6, k6s}) {
    const auto r = walk(p, t, dims, o);
    ASSERT_EQ(r, ref_six(e, dims, o.ties)) << to_string(o);
    if (geometry) check_six_geometry(e, dims, r, o.ties);
    if (t.is_point && o.ties == TiePolicy::FixedAxisOrder) {
      const Coord f = rhu_c(e);
      if (inside(f, dims) && f != p) {
        ASSERT_FALSE(r.empty());
        ASSERT_EQ(r.back(), f) << "the 6 ray must end in the voxel containing c";
      }
    }
    // Mixed without a mask is the 6 ray.
    ASSERT_EQ(walk(p, t, dims, {RayModel::Mixed, o.ties}), r);
  }
  if (t.is_point) {
    // The 26 ray ends in the voxel containing c unless its line left the grid before (the
    // line at slice T may be outside the box although c is inside).
    const Coord f = rhu_c(e);
    const std::size_t T = std::abs(f[driving_axis(e)] - p[driving_axis(e)]);
    const bool stays = r26.size() >= T;  // r26 == ref_26 is checked above
    if (stays && inside(f, dims) && f != p) {
      ASSERT_EQ(r26.back(), f);
    }
  }
}

std::mt19937_64& rng() {
  static std::mt19937_64 g(20000);
  return g;
}

Coord random_voxel(const Dims& d) {
  std::uniform_int_distribution<int> x(0, d[0] - 1), y(0, d[1] - 1), z(0, d[2] - 1);
  return {x(rng()), y(rng()), z(rng())};
}

/// A coordinate with `bits` fractional bits (0: integer, 1: halves, ...) in [lo, hi].
double dyadic(double lo, double hi, int bits) {
  std::uniform_int_distribution<long> n(static_cast<long>(std::ldexp(lo, bits)),
                                        static_cast<long>(std::ldexp(hi, bits)));
  return std::ldexp(static_cast<double>(n(rng())), -bits);
}

Vec3 random_unit() {
  std::normal_distribution<double> g;
  Vec3 v;
  do v = Vec3(g(rng()), g(rng()), g(rng()));
  while (v.norm() < 1e-3);
  return v.normalized();
}

const Dims kDims{13, 11, 12};

TEST(DiscreteRay, RandomDyadicPointTargetsMatchOracles) {
  for (int n = 0; n < 1500; ++n) {
    const int bits = std::array{0, 1, 2, 3, 20}[n % 5];
    const Coord p = random_voxel(kDims);
    const Vec3 c(dyadic(-4, kDims[0] + 3, bits), dyadic(-4, kDims[1] + 3, bits),
                 dyadic(-4, kDims[2] + 3, bits));
    check_ray(p, RayTarget::toward_point(c), kDims);
    if (HasFatalFailure()) return;
  }
}

TEST(DiscreteRay, RandomDoublePointTargetsMatchOracles) {
  std::uniform_real_distribution<double> x(-6.0, 18.0);
  for (int n = 0; n < 800; ++n) {
    const Coord p = random_voxel(kDims);
    const Vec3 c(x(rng()), x(rng()), x(rng()));
    check_ray(p, RayTarget::toward_point(c), kDims);
    if (HasFatalFailure()) return;
  }
}

TEST(DiscreteRay, RandomDirectionsMatchOracles) {
  for (int n = 0; n < 800; ++n) {
    const Coord p = random_voxel(kDims);
    check_ray(p, RayTarget::along(random_unit()), kDims);
    if (HasFatalFailure()) return;
  }
}

TEST(DiscreteRay, BothStateWidthsMatchOracles) {
  // The walk keeps its terms in 64 bits when every |U_b| < 2^59 and in 128 bits otherwise;
  // both are checked against the exact oracles: centres and directions whose components
  // differ widely in magnitude (fine fractional bits on one axis make U wide), ties included.
  std::uniform_real_distribution<double> x(-6.0, 18.0);
  std::uniform_int_distribution<int> fine(0, 40);
  int wide = 0, narrow = 0;
  for (int n = 0; n < 1200; ++n) {
    const Coord p = random_voxel(kDims);
    RayTarget t;
    if (n % 2) {
      Vec3 c(dyadic(-4, 16, n % 3), dyadic(-4, 14, 1), x(rng()));
      c[n % 3] = std::round(c[n % 3]) + std::ldexp(1.0, -fine(rng()) - 10);  // fine bits
      t = RayTarget::toward_point(c);
    } else {
      Vec3 d = random_unit();
      d[n % 3] = std::ldexp(d[n % 3], -fine(rng()) / 2);  // one small component
      t = RayTarget::along(d);
    }
    for (const RayOptions& o : {k26, k6, k6s})
      (DiscreteRay(p, t, kDims, o).uses_64bit_state() ? narrow : wide)++;
    check_ray(p, t, kDims);
    if (HasFatalFailure()) return;
  }
  EXPECT_GT(wide, 600);
  EXPECT_GT(narrow, 600);
}

TEST(DiscreteRay, SmallIntegerDirectionsWithTiesMatchOracles) {
  // Directions like (1,1,0), (1,1,1), (2,1,0), (2,1,-1), (3,-2,1): many edge/corner ties.
  for (int dx = -3; dx <= 3; ++dx)
    for (int dy = -3; dy <= 3; ++dy)
      for (int dz = -3; dz <= 3; ++dz) {
        if (!dx && !dy && !dz) continue;
        for (int n = 0; n < 3; ++n) {
          const Coord p = random_voxel(kDims);
          check_ray(p, RayTarget::along(Vec3(dx, dy, dz)), kDims);
          if (HasFatalFailure()) return;
        }
      }
}

TEST(DiscreteRay, IntegerAndHalfIntegerCentresMatchOracles) {
  // Centres on voxel centres, faces, edges and corners: every tie and end rule.
  for (int n = 0; n < 1500; ++n) {
    const Coord p = random_voxel(kDims);
    const int bits = n % 2;
    const Vec3 c(dyadic(-2, 14, bits), dyadic(-2, 12, bits), dyadic(-2, 13, bits));
    check_ray(p, RayTarget::toward_point(c), kDims);
    if (HasFatalFailure()) return;
  }
}

TEST(DiscreteRay, DenseSamplesLieInListedVoxels) {
  std::uniform_real_distribution<double> x(-6.0, 18.0);
  for (int n = 0; n < 200; ++n) {
    const Coord p = random_voxel(kDims);
    const RayTarget t = n % 2 ? RayTarget::toward_point(Vec3(x(rng()), x(rng()), x(rng())))
                              : RayTarget::along(random_unit());
    SCOPED_TRACE(describe(p, t));
    const Exact e = exact_of(p, t);
    for (const RayOptions& o : {k6, k6s}) {
      check_samples(e, kDims, walk(p, t, kDims, o), 1500);
      if (HasFatalFailure()) return;
    }
  }
}

TEST(DiscreteRay, TinyAndHugeComponentsAreExact) {
  const Dims d{20, 20, 20};
  const Coord p{10, 10, 10};
  check_ray(p, RayTarget::along(Vec3(1, 1e-17, 0.3)), d);
  check_ray(p, RayTarget::along(Vec3(-1, 6.123233995736766e-17, -1e-300)), d);
  check_ray(p, RayTarget::along(Vec3(1e300, 3e299, -1e299)), d);
  check_ray(p, RayTarget::along(Vec3(1e-300, 3e-301, -1e-301)), d);
  check_ray(p, RayTarget::along(Vec3(4.9e-324, 0, 0)), d);
  check_ray(p, RayTarget::toward_point(Vec3(1e-300, 10, 15.5)), d);
  check_ray(p, RayTarget::toward_point(Vec3(0.1, 10.5, 1e6 + 0.25)), d);
  check_ray(p, RayTarget::toward_point(Vec3(-1e12, 10.5, 3)), d);
  for (const RayOptions& o : {k26, k6, k6s})
    EXPECT_TRUE(DiscreteRay(p, RayTarget::along(Vec3(1, 1e-17, 0.3)), d, o).is_exact());
}

TEST(DiscreteRay, PreparedPointTargetsGiveTheSameRays) {
  // RayTarget::toward_point converts the point once (64-bit integers); a hand-built target
  // (prepared = false) takes the general conversion. Every ray must be the same, including
  // components equal to p's (u_b = 0), negligible ones (|u_b| < 2^-40·max|u|, dropped), exact
  // and inexact conversions, and targets too fine or too large to prepare.
  const Dims d{40, 33, 47};
  std::uniform_real_distribution<double> x(-30.0, 80.0);
  std::uniform_int_distribution<int> kind(0, 7);
  int prepared = 0;
  for (int n = 0; n < 3000; ++n) {
    const Coord p = random_voxel(d);
    Vec3 c(x(rng()), x(rng()), x(rng()));
    for (int b = 0; b < 3; ++b) switch (kind(rng())) {
        case 0:
          c[b] = p[b];
          break;  // u_b = 0
        case 1:
          c[b] = p[b] + std::ldexp(1.0, -45) * (b + 1);
          break;  // negligible
        case 2:
          c[b] = std::round(c[b]) + 0.5;
          break;  // half-integer
        case 3:
          c[b] = p[b] + std::ldexp(1.0, -38);
          break;  // tiny, kept
        case 4:
          c[b] = std::ldexp(c[b], 20);
          break;  // far
        case 5:
          c[b] = 1e-30;
          break;  // too fine to prepare
        default:
          break;
      }
    if (n % 4 == 0) {
      // One component at 0.75, 1 or 1.5 times 2^-40·max|u|: dropped, kept (the boundary), kept.
      const int b = n % 3;
      double amax = 0;
      for (int a = 0; a < 3; ++a)
        if (a != b) amax = std::max(amax, std::abs(c[a] - p[a]));
      if (amax == 0) continue;
      c[b] = p[b] + std::ldexp(amax, -40) * std::array{0.75, 1.0, 1.5}[(n / 4) % 3];
    }
    const RayTarget fast = RayTarget::toward_point(c);
    const RayTarget slow{true, c, Vec3::Zero()};
    ASSERT_FALSE(slow.prepared);
    prepared += fast.prepared;
    for (const RayOptions& o : {k26, k6, k6s}) {
      SCOPED_TRACE(describe(p, slow) + " " + to_string(o));
      ASSERT_EQ(walk(p, fast, d, o), walk(p, slow, d, o));
      ASSERT_EQ(DiscreteRay(p, fast, d, o).is_exact(), DiscreteRay(p, slow, d, o).is_exact());
      DiscreteRay a(p, fast, d, o), b(p, slow, d, o);
      ASSERT_EQ(a.count_rest(), b.count_rest());
    }
  }
  EXPECT_GT(prepared, 1000);
  // A prepared target whose point was changed afterwards is not used stale.
  RayTarget moved = RayTarget::toward_point(Vec3(3.25, 4, 5));
  moved.point_is = Vec3(30.5, 20.25, 10);
  const RayTarget fresh{true, moved.point_is, Vec3::Zero()};
  EXPECT_EQ(walk({1, 2, 3}, moved, d, k6), walk({1, 2, 3}, fresh, d, k6));
}

TEST(DiscreteRay, RoundedConversionIsReported) {
  // u_y = −10 + 1e-20 needs ~130 bits: rounded, and the ray is still sane.
  const Dims d{20, 20, 20};
  const Coord p{3, 10, 3};
  const RayTarget t = RayTarget::toward_point(Vec3(15.25, 1e-20, 7));
  EXPECT_FALSE(DiscreteRay(p, t, d, k6).is_exact());
  const Exact e = exact_of(p, t);
  check_six_geometry(e, d, walk(p, t, d, k6), TiePolicy::FixedAxisOrder);
}

TEST(DiscreteRay, HalfWayTieRoundsUp) {
  // p=(0,0,0), c=(4,2,0): at slice 1 the line is at y = 1/2 exactly -> y = 1.
  const Dims d{10, 10, 10};
  const auto r = walk({0, 0, 0}, RayTarget::toward_point(Vec3(4, 2, 0)), d, k26);
  EXPECT_EQ(r, (std::vector<Coord>{{1, 1, 0}, {2, 1, 0}, {3, 2, 0}, {4, 2, 0}}));
  // Mirrored in y the tie still rounds toward +∞, so the ray is not the mirror image.
  const auto m = walk({0, 9, 0}, RayTarget::toward_point(Vec3(4, 7, 0)), d, k26);
  EXPECT_EQ(m, (std::vector<Coord>{{1, 9, 0}, {2, 8, 0}, {3, 8, 0}, {4, 7, 0}}));
}

TEST(DiscreteRay, TwentySixAppendsTheVoxelContainingTheCentre) {
  // u = (3.45, 2.553, 0): slice 3 of the line is at y = 2.22 -> (3,2,0); c is in (3,3,0).
  const Dims d{10, 10, 10};
  const auto r = walk({0, 0, 0}, RayTarget::toward_point(Vec3(3.45, 2.553, 0)), d, k26);
  EXPECT_EQ(r, (std::vector<Coord>{{1, 1, 0}, {2, 1, 0}, {3, 2, 0}, {3, 3, 0}}));
}

TEST(DiscreteRay, AxisAlignedRays) {
  const Dims d{6, 5, 4};
  for (const RayOptions& o : {k26, k6, k6s, kMixed}) {
    EXPECT_EQ(walk({1, 2, 3}, RayTarget::along(Vec3(1, 0, 0)), d, o),
              (std::vector<Coord>{{2, 2, 3}, {3, 2, 3}, {4, 2, 3}, {5, 2, 3}}));
    EXPECT_EQ(walk({1, 2, 3}, RayTarget::along(Vec3(0, -2.5, 0)), d, o),
              (std::vector<Coord>{{1, 1, 3}, {1, 0, 3}}));
    EXPECT_EQ(walk({1, 2, 3}, RayTarget::along(Vec3(0, 0, 1)), d, o), std::vector<Coord>{});
    EXPECT_EQ(walk({1, 2, 0}, RayTarget::toward_point(Vec3(1, 2, 2.5)), d, o),
              (std::vector<Coord>{{1, 2, 1}, {1, 2, 2}, {1, 2, 3}}));
    EXPECT_EQ(walk({1, 2, 0}, RayTarget::toward_point(Vec3(1, 2, 2.4999)), d, o),
              (std::vector<Coord>{{1, 2, 1}, {1, 2, 2}}));
  }
}

TEST(DiscreteRay, FaceDiagonalTies) {
  const Dims d{4, 4, 4};
  const RayTarget t = RayTarget::along(Vec3(1, 1, 0));
  EXPECT_EQ(walk({0, 0, 1}, t, d, k26), (std::vector<Coord>{{1, 1, 1}, {2, 2, 1}, {3, 3, 1}}));
  EXPECT_EQ(walk({0, 0, 1}, t, d, k6),
            (std::vector<Coord>{{1, 0, 1}, {1, 1, 1}, {2, 1, 1}, {2, 2, 1}, {3, 2, 1}, {3, 3, 1}}));
  EXPECT_EQ(walk({0, 0, 1}, t, d, k6s), (std::vector<Coord>{{1, 0, 1},
                                                            {0, 1, 1},
                                                            {1, 1, 1},
                                                            {2, 1, 1},
                                                            {1, 2, 1},
                                                            {2, 2, 1},
                                                            {3, 2, 1},
                                                            {2, 3, 1},
                                                            {3, 3, 1}}));
  // Toward −x: the fixed order still steps x first.
  EXPECT_EQ(walk({3, 0, 1}, RayTarget::along(Vec3(-1, 1, 0)), d, k6),
            (std::vector<Coord>{{2, 0, 1}, {2, 1, 1}, {1, 1, 1}, {1, 2, 1}, {0, 2, 1}, {0, 3, 1}}));
}

TEST(DiscreteRay, SpaceDiagonalTies) {
  const Dims d{3, 3, 3};
  const RayTarget t = RayTarget::along(Vec3(1, 1, 1));
  EXPECT_EQ(walk({0, 0, 0}, t, d, k26), (std::vector<Coord>{{1, 1, 1}, {2, 2, 2}}));
  EXPECT_EQ(walk({0, 0, 0}, t, d, k6),
            (std::vector<Coord>{{1, 0, 0}, {1, 1, 0}, {1, 1, 1}, {2, 1, 1}, {2, 2, 1}, {2, 2, 2}}));
  const auto s = walk({0, 0, 0}, t, d, k6s);
  ASSERT_EQ(s.size(), 14u);
  EXPECT_EQ(std::vector<Coord>(s.begin(), s.begin() + 7),
            (std::vector<Coord>{
                {1, 0, 0}, {0, 1, 0}, {1, 1, 0}, {0, 0, 1}, {1, 0, 1}, {0, 1, 1}, {1, 1, 1}}));
  EXPECT_EQ(s.back(), (Coord{2, 2, 2}));
}

TEST(DiscreteRay, Fig2aTwentySixRaySlipsThroughADiagonalWall) {
  // The paper's Fig. 2(a): a one-voxel diagonal wall x + y = 5 (26-connected, not
  // 6-connected). The 26 ray along (1,1,0) visits x + y = 2, 4, 6, ... and slips through;
  // the 6 ray meets the wall.
  const Dims d{8, 8, 1};
  const RayTarget t = RayTarget::along(Vec3(1, 1, 0));
  auto hits_wall = [](const std::vector<Coord>& r) {
    return std::any_of(r.begin(), r.end(), [](Coord q) { return q.i + q.j == 5; });
  };
  EXPECT_FALSE(hits_wall(walk({0, 0, 0}, t, d, k26)));
  EXPECT_TRUE(hits_wall(walk({0, 0, 0}, t, d, k6)));
  EXPECT_TRUE(hits_wall(walk({0, 0, 0}, t, d, k6s)));
}

TEST(DiscreteRay, SupercoverAtTheGridCorner) {
  // Leaving the grid through an edge of the box: the block voxels inside are listed.
  const Dims d{3, 3, 1};
  EXPECT_EQ(walk({1, 0, 0}, RayTarget::along(Vec3(1, 1, 0)), d, k6s),
            (std::vector<Coord>{{2, 0, 0}, {1, 1, 0}, {2, 1, 0}, {2, 2, 0}}));
  EXPECT_EQ(walk({1, 0, 0}, RayTarget::along(Vec3(1, 1, 0)), d, k6),
            (std::vector<Coord>{{2, 0, 0}, {2, 1, 0}}));
}

TEST(DiscreteRay, CentreOnBoundaryEndRules) {
  const Dims d{8, 8, 8};
  // c on the face x = 2.5 moving +x: fixed order crosses it (rhu), so does supercover.
  EXPECT_EQ(walk({0, 0, 0}, RayTarget::toward_point(Vec3(2.5, 0, 0)), d, k6).back(),
            (Coord{3, 0, 0}));
  // Moving −x onto x = 2.5 from 5: rhu(2.5) = 3 is the last voxel; supercover adds 2.
  EXPECT_EQ(walk({5, 0, 0}, RayTarget::toward_point(Vec3(2.5, 0, 0)), d, k6).back(),
            (Coord{3, 0, 0}));
  EXPECT_EQ(walk({5, 0, 0}, RayTarget::toward_point(Vec3(2.5, 0, 0)), d, k6s).back(),
            (Coord{2, 0, 0}));
  // Edge tie exactly at c, with −x and +y: the x crossing is not made, the y crossing is.
  EXPECT_EQ(walk({3, 0, 0}, RayTarget::toward_point(Vec3(1.5, 1.5, 0)), d, k6),
            (std::vector<Coord>{{2, 0, 0}, {2, 1, 0}, {2, 2, 0}}));
  EXPECT_EQ(walk({3, 0, 0}, RayTarget::toward_point(Vec3(1.5, 1.5, 0)), d, k26),
            (std::vector<Coord>{{2, 1, 0}, {2, 2, 0}}));
}

TEST(DiscreteRay, NeverListsPAndEmptyCases) {
  const Dims d{5, 5, 5};
  for (const RayOptions& o : {k26, k6, k6s, kMixed}) {
    EXPECT_TRUE(walk({2, 2, 2}, RayTarget::toward_point(Vec3(2, 2, 2)), d, o).empty());
    EXPECT_TRUE(walk({2, 2, 2}, RayTarget::toward_point(Vec3(2.3, 1.6, 2.49)), d, o).empty());
    EXPECT_TRUE(walk({7, 2, 2}, RayTarget::along(Vec3(-1, 0, 0)), d, o).empty());  // p outside
    EXPECT_EQ(walk({2, 2, 2}, RayTarget::toward_point(Vec3(2.5, 2, 2)), d, o),
              (std::vector<Coord>{{3, 2, 2}}));
  }
}

TEST(DiscreteRay, RejectsBadInput) {
  const Dims d{5, 5, 5};
  EXPECT_THROW(DiscreteRay({1, 1, 1}, RayTarget::along(Vec3::Zero()), d, k6), InvalidInput);
  EXPECT_THROW(DiscreteRay({1, 1, 1}, RayTarget::along(Vec3(NAN, 0, 1)), d, k26), InvalidInput);
  EXPECT_THROW(DiscreteRay({1, 1, 1}, RayTarget::toward_point(Vec3(INFINITY, 0, 1)), d, k6),
               InvalidInput);
  const Grid3<std::uint8_t> wrong(GridSpec{{4, 5, 5}});
  EXPECT_THROW(DiscreteRay({1, 1, 1}, RayTarget::along(Vec3(1, 0, 0)), d, kMixed, &wrong),
               InvalidInput);
}

/// The walk in a small grid is the prefix, inside it, of the same walk in a larger grid.
TEST(DiscreteRay, StopsAtTheFirstVoxelOutsideTheGrid) {
  const Dims small{9, 7, 8}, big{9 + 64, 7 + 64, 8 + 64};
  const Coord off{32, 32, 32};
  for (int n = 0; n < 600; ++n) {
    const Coord p = random_voxel(small);
    const bool point = n % 2;
    const int bits = n % 3 == 0 ? 0 : 10;
    const Vec3 c(dyadic(-20, 30, bits), dyadic(-20, 30, bits), dyadic(-20, 30, bits));
    const RayTarget t = point ? RayTarget::toward_point(c) : RayTarget::along(c - p.vec());
    if (!point && (c - p.vec()).isZero(0.0)) continue;
    const RayTarget tb = point ? RayTarget::toward_point(c + off.vec()) : t;
    SCOPED_TRACE(describe(p, t));
    for (const RayOptions& o : {k26, k6, k6s}) {
      const auto r = walk(p, t, small, o);
      auto rb = walk(p + off, tb, big, o);
      std::vector<Coord> prefix;
      for (Coord q : rb) {
        q = q - off;
        if (!inside(q, small)) {
          // Supercover lists the inside voxels of a block even when its diagonal is outside.
          if (o.ties != TiePolicy::Supercover) break;
          continue;
        }
        prefix.push_back(q);
      }
      if (o.ties == TiePolicy::Supercover) {
        // Outside voxels are skipped, but the walk ends once its state leaves the grid.
        ASSERT_LE(r.size(), prefix.size());
        ASSERT_TRUE(std::equal(r.begin(), r.end(), prefix.begin())) << to_string(o);
      } else {
        ASSERT_EQ(r, prefix) << to_string(o);
      }
    }
  }
}

Coord mirror(Coord c, int axis, const Dims& d) {
  c[axis] = d[axis] - 1 - c[axis];
  return c;
}

TEST(DiscreteRay, MirroringMirrorsSixRays) {
  // Supercover: the voxel set mirrors exactly. Fixed order: steps tied axes in the order
  // x, y, z whatever their signs, so half-line rays mirror voxel by voxel too; point targets
  // differ only when c lies on a cube boundary (the end rule rounds half up).
  const Dims d{12, 12, 12};
  for (int n = 0; n < 600; ++n) {
    const Coord p = random_voxel(d);
    const int axis = n % 3, bits = n % 4 == 0 ? 0 : 12;
    Vec3 c(dyadic(-3, 15, bits), dyadic(-3, 15, bits), dyadic(-3, 15, bits));
    Vec3 cm = c;
    cm[axis] = d[axis] - 1 - c[axis];
    const Coord pm = mirror(p, axis, d);
    const Vec3 u = c - p.vec(), um = cm - pm.vec();
    if (u.isZero(0.0)) continue;
    SCOPED_TRACE(describe(p, RayTarget::toward_point(c)));
    for (const RayOptions& o : {k6, k6s}) {
      auto a = walk(p, RayTarget::along(u), d, o);
      const auto b = walk(pm, RayTarget::along(um), d, o);
      for (Coord& q : a) q = mirror(q, axis, d);
      if (o.ties == TiePolicy::FixedAxisOrder) {
        ASSERT_EQ(a, b);
      } else {
        ASSERT_EQ(std::set<Coord>(a.begin(), a.end()), std::set<Coord>(b.begin(), b.end()));
      }
      auto s = walk(p, RayTarget::toward_point(c), d, k6s);
      const auto sm = walk(pm, RayTarget::toward_point(cm), d, k6s);
      for (Coord& q : s) q = mirror(q, axis, d);
      ASSERT_EQ(std::set<Coord>(s.begin(), s.end()), std::set<Coord>(sm.begin(), sm.end()));
    }
  }
}

TEST(DiscreteRay, SupercoverIsInvariantUnderAxisPermutation) {
  const Dims d{10, 10, 10};
  for (int n = 0; n < 300; ++n) {
    const Coord p = random_voxel(d);
    const int bits = n % 2 ? 0 : 1;
    const Vec3 c(dyadic(-2, 12, bits), dyadic(-2, 12, bits), dyadic(-2, 12, bits));
    const auto a = walk(p, RayTarget::toward_point(c), d, k6s);
    const auto b =
        walk({p.j, p.k, p.i}, RayTarget::toward_point(Vec3(c.y(), c.z(), c.x())), d, k6s);
    std::set<Coord> sa, sb(b.begin(), b.end());
    for (Coord q : a) sa.insert({q.j, q.k, q.i});
    ASSERT_EQ(sa, sb);
  }
}

// ---- Mixed ----

Grid3<std::uint8_t> random_mask(const Dims& d, double density, std::uint64_t seed) {
  Grid3<std::uint8_t> g(GridSpec{d});
  std::mt19937_64 r(seed);
  std::bernoulli_distribution on(density);
  for (auto& x : g.data()) x = on(r) ? 1 : 0;
  return g;
}

bool block_empty(const Grid3<std::uint8_t>& g, Coord v) {
  for (Coord dd : kOffsets26)
    if (g.get(v + dd)) return false;
  return g.get(v) == 0;
}

TEST(DiscreteRay, MixedWithFullMaskIsSix) {
  const Dims d{12, 10, 11};
  const Grid3<std::uint8_t> full(GridSpec{d}, 1);
  for (int n = 0; n < 400; ++n) {
    const Coord p = random_voxel(d);
    const Vec3 c(dyadic(-3, 14, n % 3), dyadic(-3, 14, n % 3), dyadic(-3, 14, n % 3));
    const RayTarget t = n % 2 ? RayTarget::toward_point(c) : RayTarget::along(random_unit());
    ASSERT_EQ(walk(p, t, d, kMixed, &full), walk(p, t, d, k6));
    ASSERT_EQ(walk(p, t, d, kMixedS, &full), walk(p, t, d, k6s));
  }
}

TEST(DiscreteRay, MixedWithEmptyMaskIsTheLineRoundedTowardP) {
  const Dims d{12, 10, 11};
  const Grid3<std::uint8_t> empty(GridSpec{d}, 0);
  for (int n = 0; n < 400; ++n) {
    const Coord p = random_voxel(d);
    const RayTarget t =
        n % 2 ? RayTarget::along(random_unit())
              : RayTarget::along(Vec3(dyadic(-3, 3, 0), dyadic(-3, 3, 0), dyadic(-3, 3, 1)));
    if (t.direction.isZero(0.0)) continue;
    SCOPED_TRACE(describe(p, t));
    const Exact e = exact_of(p, t);
    ASSERT_EQ(walk(p, t, d, kMixed, &empty), ref_26(e, d, true));
    ASSERT_EQ(walk(p, t, d, kMixedS, &empty), ref_26(e, d, true));
  }
}

TEST(DiscreteRay, MixedIsSixWithEmptySpaceLeftOut) {
  const Dims d{16, 14, 15};
  int skipped = 0;
  for (int n = 0; n < 1200; ++n) {
    const auto mask = random_mask(d, std::array{0.002, 0.01, 0.05}[n % 3], n);
    const Coord p = random_voxel(d);
    const int bits = std::array{0, 1, 16}[n % 3];
    const Vec3 c(dyadic(-3, 18, bits), dyadic(-3, 17, bits), dyadic(-3, 18, bits));
    const RayTarget t = n % 2 ? RayTarget::toward_point(c) : RayTarget::along(c - p.vec());
    if (c == p.vec()) continue;
    SCOPED_TRACE(describe(p, t));
    for (const RayOptions& o : {kMixed, kMixedS}) {
      const auto six = walk(p, t, d, {RayModel::Six, o.ties});
      const auto mixed = walk(p, t, d, o, &mask);
      // Subsequence of the 6 ray; every left-out voxel is empty and a 26-neighbour of the
      // previous listed voxel (or p), whose block is empty.
      std::size_t i = 0;
      Coord last = p;
      for (Coord q : six) {
        if (i < mixed.size() && mixed[i] == q) {
          last = q;
          ++i;
          continue;
        }
        ++skipped;
        ASSERT_EQ(mask.get(q), 0);
        ASSERT_TRUE(adjacent(last, q, Connectivity::TwentySix));
        ASSERT_TRUE(block_empty(mask, last));
      }
      ASSERT_EQ(i, mixed.size()) << "not a subsequence of the 6 ray";
      // A point target's last voxel (the one containing c) is never left out; at the grid
      // exit the 6 ray's last voxels may be (they are empty).
      if (t.is_point && !six.empty() && six.back() == rhu_c(exact_of(p, t))) {
        ASSERT_FALSE(mixed.empty());
        ASSERT_EQ(mixed.back(), six.back());
      }
      Coord prev = p;
      for (Coord q : mixed) {
        ASSERT_TRUE(adjacent(prev, q, Connectivity::TwentySix));
        prev = q;
      }
    }
  }
  EXPECT_GT(skipped, 1000);  // the 26-steps do happen
}

TEST(DiscreteRay, Dilate26MatchesBlockTest) {
  const Dims d{9, 7, 8};
  const auto mask = random_mask(d, 0.03, 5);
  const auto dil = dilate26(mask);
  for (std::size_t i = 0; i < mask.size(); ++i)
    ASSERT_EQ(dil[i] != 0, !block_empty(mask, mask.spec().coord(i))) << i;
}

TEST(DiscreteRay, MixedWithDilatedMaskIsTheSame) {
  const Dims d{16, 14, 15};
  for (int n = 0; n < 300; ++n) {
    const auto mask = random_mask(d, std::array{0.002, 0.01, 0.05}[n % 3], 1000 + n);
    const auto dil = dilate26(mask);
    const Coord p = random_voxel(d);
    const RayTarget t =
        n % 2
            ? RayTarget::toward_point(Vec3(dyadic(-3, 18, 4), dyadic(-3, 17, 4), dyadic(-3, 18, 4)))
            : RayTarget::along(random_unit());
    for (TiePolicy ties : {TiePolicy::FixedAxisOrder, TiePolicy::Supercover}) {
      RayOptions o{RayModel::Mixed, ties};
      const auto plain = walk(p, t, d, o, &mask);
      o.near_is_dilated = true;
      ASSERT_EQ(walk(p, t, d, o, &dil), plain);
    }
  }
}

TEST(RayOptions, ParseAndToStringRoundTrip) {
  for (const char* s : {"6", "6s", "26", "mixed", "mixed-6s"})
    EXPECT_EQ(to_string(parse_ray_options(s)), s);
  EXPECT_EQ(parse_ray_options("6-supercover").ties, TiePolicy::Supercover);
  EXPECT_EQ(parse_ray_options("6s").model, RayModel::Six);
  EXPECT_EQ(parse_ray_options("mixed").model, RayModel::Mixed);
  EXPECT_EQ(parse_ray_options("mixed-supercover").ties, TiePolicy::Supercover);
  EXPECT_EQ(to_string({RayModel::TwentySix, TiePolicy::Supercover}), "26");
  EXPECT_THROW(parse_ray_options("18"), InvalidInput);
  try {
    parse_ray_options("7");
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("'7'"), std::string::npos);
  }
}

}  // namespace
}  // namespace vox
