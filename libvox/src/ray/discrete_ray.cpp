// SPDX-License-Identifier: GPL-3.0-or-later
#include "vox/ray/discrete_ray.hpp"

#include <algorithm>
#include <bit>
#include <climits>
#include <cmath>
#include <cstdlib>
#include <new>
#include <sstream>
#include <type_traits>

#include "ray/ray_walk.hpp"

namespace vox {
namespace {

using Wide = detail::RayWide;
using NarrowWalk = detail::RayWalk<std::int64_t>;
using WideWalk = detail::RayWalk<Wide>;

// DiscreteRay keeps either walk in place (sizes checked in its constructor).
static_assert(std::is_trivially_copyable_v<NarrowWalk> && std::is_trivially_copyable_v<WideWalk>,
              "DiscreteRay copies its walk as bytes");

template <class Walk>
Walk* walk_at(unsigned char* state) {
  return std::launder(reinterpret_cast<Walk*>(state));
}
template <class Walk>
const Walk* walk_at(const unsigned char* state) {
  return std::launder(reinterpret_cast<const Walk*>(state));
}

// Bits allowed for |U| = |u|·2^S: the error terms stay below 4·2^116 and the end counts use
// 2|U| + 2^S, all far from the 127-bit limit.
constexpr int kMaxBits = 116;

/// x = m·2^e exactly, m odd (or x = m = 0).
struct Dyadic {
  std::int64_t m = 0;
  int e = 0;
};

Dyadic decompose(double x) {
  // From the IEEE-754 fields (as frexp/ldexp would give, without the library calls): |x| =
  // f·2^(E−1075) with f the 53-bit significand (implicit bit set for normal numbers).
  if (x == 0.0) return {};
  const auto bits = std::bit_cast<std::uint64_t>(x);
  const int biased = static_cast<int>((bits >> 52) & 0x7ff);
  std::uint64_t f = bits & ((std::uint64_t{1} << 52) - 1);
  int e = -1074;  // subnormal: |x| = f·2^-1074
  if (biased != 0) {
    f |= std::uint64_t{1} << 52;
    e = biased - 1075;
  }
  const int tz = std::countr_zero(f);
  const auto m = static_cast<std::int64_t>(f >> tz);
  return {(bits >> 63) ? -m : m, e + tz};
}

/// x·2^k, rounded toward −∞ when k < 0. The caller guarantees no overflow.
Wide shift(Wide x, int k) {
  if (k >= 0) return x * (Wide(1) << k);
  if (k <= -127) return x < 0 ? -1 : 0;
  return x >> (-k);
}

/// Exponent E with |x| < 2^E (x != 0).
int bits_of(long double x) {
  int e = 0;
  (void)std::frexp(std::fabs(x), &e);
  return e;
}

using Converted = detail::RayConversion;

/// u_b = x_b − q_b exactly as integers U_b = u_b·2^S (see the header: negligible components
/// are dropped, and a point target needing more than kMaxBits bits is rounded).
Converted convert(const double x[3], const int q[3], bool is_point) {
  Converted out;
  out.is_point = is_point;
  long double ua[3], amax = 0;
  for (int b = 0; b < 3; ++b) {
    ua[b] = static_cast<long double>(x[b]) - static_cast<long double>(q[b]);
    amax = std::max(amax, std::fabs(ua[b]));
  }
  if (amax == 0) return out;  // x == q exactly: long double subtraction is exact-or-nonzero
  out.zero = false;
  const long double negligible = amax * 0x1p-40L;  // exact (a power of two)
  bool keep[3];
  Dyadic d[3];
  int S = is_point ? 0 : INT_MIN;
  long double magnitude = amax;
  for (int b = 0; b < 3; ++b) {
    // |u_b| < 2^-40·max|u|: over fewer than 2^31 slices it never moves the ray (header).
    keep[b] = ua[b] != 0 && std::fabs(ua[b]) >= negligible;
    if (!keep[b]) continue;
    d[b] = decompose(x[b]);
    if (x[b] != 0.0) S = std::max(S, -d[b].e);
    magnitude = std::max({magnitude, std::fabs(static_cast<long double>(x[b])),
                          std::fabs(static_cast<long double>(q[b]))});
  }
  const int E = bits_of(magnitude);
  if (E + S > kMaxBits) {
    out.exact = false;
    if (is_point && bits_of(amax) <= 60) {
      S = kMaxBits - E;
    } else {
      // Astronomically far point: the segment is a half-line for any grid; keep ratios only.
      out.is_point = false;
      const int Ea = bits_of(amax);
      for (int b = 0; b < 3; ++b)
        out.U[b] = keep[b] ? static_cast<Wide>(std::llround(std::ldexp(ua[b], 62 - Ea))) : 0;
      out.S = 0;
      return out;
    }
  }
  for (int b = 0; b < 3; ++b) out.U[b] = keep[b] ? shift(d[b].m, d[b].e + S) - shift(q[b], S) : 0;
  out.S = S;
  return out;
}

/// convert() for a prepared point target (RayTarget::toward_point), in 64-bit integers; false
/// when the ray needs the general conversion. Same result as convert() whenever it returns true:
/// every |U_b| at scale S0 is below 2^63, so the long double differences of convert() are
/// exact and its tests (zero, negligible components, the scale of the kept ones, E + S <= 116)
/// are these integer tests.
bool convert_prepared(const RayTarget& t, const int q[3], Converted& out) {
  const int S0 = t.scale;
  std::int64_t U[3];
  std::uint64_t amax = 0;
  for (int b = 0; b < 3; ++b) {
    const std::int64_t qb = q[b];
    if (std::bit_width(static_cast<std::uint64_t>(qb < 0 ? -qb : qb)) + S0 > 61) return false;
    U[b] = t.scaled[b] - qb * (std::int64_t{1} << S0);  // both terms below 2^62
    amax = std::max(amax, static_cast<std::uint64_t>(U[b] < 0 ? -U[b] : U[b]));
  }
  out.is_point = true;
  if (amax == 0) return true;  // zero
  out.zero = false;
  bool keep[3];
  int S = 0;
  for (int b = 0; b < 3; ++b) {
    const Wide a = U[b] < 0 ? -Wide(U[b]) : Wide(U[b]);
    keep[b] = a != 0 && (a << 40) >= Wide(amax);  // |u_b| >= 2^-40·max|u|
    if (keep[b]) S = std::max(S, t.neg_exp[b]);
  }
  for (int b = 0; b < 3; ++b) out.U[b] = keep[b] ? Wide(U[b] >> (S0 - S)) : 0;  // exact
  out.S = S;
  return true;
}

Wide wabs(Wide x) {
  return x < 0 ? -x : x;
}

/// ⌊n/d⌋ for n >= 0, d > 0 and a quotient below 2^40 (the jumps' counts of slices and
/// crossings): a 64-bit division when both fit, else a double estimate (relative error below
/// 2^-50, so off by at most one) corrected by exact 128-bit products. Same value as n / d,
/// without the library's 128-bit division.
Wide floor_div(Wide n, Wide d) {
  const Wide lim = Wide(1) << 63;
  if (n < lim && d < lim) return static_cast<std::int64_t>(n) / static_cast<std::int64_t>(d);
  auto to_double = [](Wide x) {  // x >= 0
    return static_cast<double>(static_cast<std::uint64_t>(x >> 64)) * 0x1p64 +
           static_cast<double>(static_cast<std::uint64_t>(x));
  };
  const double est = to_double(n) / to_double(d);
  if (!(est < 0x1p50)) return n / d;  // not the small quotient promised: divide exactly
  Wide q = static_cast<std::int64_t>(est);
  while (q > 0 && q * d > n) --q;
  while ((q + 1) * d <= n) ++q;
  return q;
}

int clamp_int(Wide x) {
  return x > INT_MAX ? INT_MAX : static_cast<int>(x);
}

/// Number of crossings of an axis within the segment τ ∈ [0, 1] for |u_b| = A / 2^S:
/// crossings n with n + 1/2 <= |u_b| (closed) or n + 1/2 < |u_b| (open).
Wide crossings(Wide A, int S, bool closed) {
  const Wide num = 2 * A + (Wide(1) << S);  // 2|u_b|·2^S + 2^S
  const Wide count = num >> (S + 1);        // ⌊|u_b| + 1/2⌋
  if (closed) return count;
  const Wide mask = (Wide(2) << S) - 1;
  return (num & mask) == 0 ? count - 1 : count;
}

bool finite3(const Vec3& v) {
  return std::isfinite(v.x()) && std::isfinite(v.y()) && std::isfinite(v.z());
}

std::string vec_text(const Vec3& v) {
  std::ostringstream s;
  s.precision(17);
  s << "(" << v.x() << "," << v.y() << "," << v.z() << ")";
  return s.str();
}

}  // namespace

RayTarget RayTarget::toward_point(const Vec3& c_is) {
  RayTarget t{true, c_is, Vec3::Zero()};
  if (!finite3(c_is)) return t;  // the ray's constructor reports it
  Dyadic d[3];
  int S0 = 0;
  for (int b = 0; b < 3; ++b) {
    d[b] = decompose(c_is[b]);
    t.neg_exp[b] = c_is[b] != 0.0 ? -d[b].e : INT_MIN;
    S0 = std::max(S0, t.neg_exp[b]);
  }
  if (S0 > 61) return t;
  for (int b = 0; b < 3; ++b) {
    const std::uint64_t am = static_cast<std::uint64_t>(d[b].m < 0 ? -d[b].m : d[b].m);
    if (std::bit_width(am) + d[b].e + S0 > 61) return t;
    t.scaled[b] = d[b].m * (std::int64_t{1} << (d[b].e + S0));
  }
  t.prepared = true;
  t.scale = S0;
  t.prepared_point = c_is;
  return t;
}

namespace {

/// What DiscreteRay's constructor does before it builds the walk: the checks, then u converted
/// to integers; Empty for an empty ray (p outside the grid, or a point target at p).
enum class Prepared { Empty, Narrow, Wide };

Prepared prepare_ray(Coord p, const RayTarget& target, const std::array<int, 3>& dims,
                     const RayOptions& options, const Grid3<std::uint8_t>* near, Converted& c) {
  double x[3];
  int q[3] = {0, 0, 0};
  if (target.is_point) {
    if (!finite3(target.point_is))
      throw InvalidInput("discrete ray: non-finite target point " + vec_text(target.point_is));
    for (int b = 0; b < 3; ++b) x[b] = target.point_is[b], q[b] = p[b];
  } else {
    if (!finite3(target.direction))
      throw InvalidInput("discrete ray: non-finite direction " + vec_text(target.direction));
    if (target.direction.isZero(0.0)) throw InvalidInput("discrete ray: zero direction");
    for (int b = 0; b < 3; ++b) x[b] = target.direction[b];
  }
  const bool mixed = options.model == RayModel::Mixed && near != nullptr;
  if (mixed && (near->spec().dims != dims))
    throw InvalidInput("discrete ray: the near mask's dims differ from the grid's");

  const GridSpec box{dims};
  if (!box.contains(p)) return Prepared::Empty;
  const bool prepared = target.is_point && target.prepared &&
                        target.prepared_point == target.point_is && convert_prepared(target, q, c);
  if (!prepared) c = convert(x, q, target.is_point);
  if (c.zero) return Prepared::Empty;
  // 64-bit state when every |U_b| < 2^59 (see detail::RayWalk), 128-bit otherwise.
  const Wide narrow = Wide(1) << 59;
  return wabs(c.U[0]) < narrow && wabs(c.U[1]) < narrow && wabs(c.U[2]) < narrow ? Prepared::Narrow
                                                                                 : Prepared::Wide;
}

}  // namespace

DiscreteRay::DiscreteRay(Coord p, const RayTarget& target, const std::array<int, 3>& dims,
                         const RayOptions& options, const Grid3<std::uint8_t>* near) {
  static_assert(sizeof(NarrowWalk) <= kStateBytes && sizeof(WideWalk) <= kStateBytes,
                "DiscreteRay::kStateBytes is too small for the walk");
  static_assert(alignof(NarrowWalk) <= alignof(DiscreteRay) &&
                alignof(WideWalk) <= alignof(DiscreteRay));
  Converted c;
  switch (prepare_ray(p, target, dims, options, near, c)) {
    case Prepared::Empty:
      (new (m_state) NarrowWalk())->init(p, dims, options, near, nullptr);
      return;
    case Prepared::Narrow:
      m_narrow = true;
      (new (m_state) NarrowWalk())->init(p, dims, options, near, &c);
      return;
    case Prepared::Wide:
      m_narrow = false;
      (new (m_state) WideWalk())->init(p, dims, options, near, &c);
      return;
  }
}

bool detail::make_narrow_walk(Coord p, const RayTarget& target, const std::array<int, 3>& dims,
                              const RayOptions& options, const Grid3<std::uint8_t>* near,
                              RayWalk<std::int64_t>& walk) {
  Converted c;
  switch (prepare_ray(p, target, dims, options, near, c)) {
    case Prepared::Empty:
      walk.reset();
      walk.init(p, dims, options, near, nullptr);
      return true;
    case Prepared::Narrow:
      walk.reset();
      walk.init(p, dims, options, near, &c);
      return true;
    case Prepared::Wide:
      break;
  }
  return false;
}

template <class Int>
void detail::RayWalk<Int>::init(Coord p, const std::array<int, 3>& dims, const RayOptions& options,
                                const Grid3<std::uint8_t>* near, const RayConversion* cp) {
  for (int b = 0; b < 3; ++b) m_dims[b] = dims[b], m_v[b] = p[b];
  if (!cp) return;  // Done
  const RayConversion& c = *cp;
  const bool mixed = options.model == RayModel::Mixed && near != nullptr;
  m_exact = c.exact;

  // |U_b| in the walk's own type (they fit: see the class comment). Int rather than Wide: the
  // 64-bit walk then keeps them in registers (a 128-bit array here was spilled in halves and
  // reloaded whole, a store-forwarding stall on every ray).
  Int A[3];
  for (int b = 0; b < 3; ++b) {
    A[b] = static_cast<Int>(wabs(c.U[b]));
    m_s[b] = c.U[b] > 0 ? 1 : (c.U[b] < 0 ? -1 : 0);
  }
  // Driving axis (26 and Mixed): argmax |u_b|, ties to the lowest axis.
  m_a = 0;
  for (int b = 1; b < 3; ++b)
    if (A[b] > A[m_a]) m_a = b;
  m_b[0] = m_a == 0 ? 1 : 0;
  m_b[1] = m_a == 2 ? 1 : 2;
  m_two_a = 2 * A[m_a];
  for (int i = 0; i < 2; ++i) m_w[i] = 2 * A[m_b[i]];

  if (options.model == RayModel::TwentySix) {
    m_mode = Mode::Line26;
    // Minor offset ⌊(2U_b·t + A)/(2A)⌋ (round half up): Bresenham on its magnitude
    // ⌊(2|U_b|t + A − δ)/(2A)⌋, δ = 1 for U_b < 0; the step fires when the term reaches 0.
    for (int i = 0; i < 2; ++i) m_r[i] = -A[m_a] - (c.U[m_b[i]] < 0 ? 1 : 0);
    m_t = 0;
    m_t_last = INT_MAX;
    if (c.is_point) {
      // rhu(c_b) − p_b = sign·(open or closed crossing count), see the header.
      for (int b = 0; b < 3; ++b) {
        const Wide n = crossings(A[b], c.S, c.U[b] > 0);
        const Wide f = p[b] + m_s[b] * std::min<Wide>(n, Wide(1) << 40);
        m_final[b] = f > INT_MAX ? INT_MAX : (f < INT_MIN ? INT_MIN : static_cast<int>(f));
      }
      m_t_last = clamp_int(crossings(A[m_a], c.S, c.U[m_a] > 0));
      m_has_final = true;
    }
    return;
  }

  m_supercover = options.ties == TiePolicy::Supercover;
  m_near_dilated = options.near_is_dilated;
  m_mode = mixed ? Mode::Mixed : (m_supercover ? Mode::Walk6s : Mode::Walk6);
  // Sect. "6": crossing parameters τ_b(n) = (2n+1)/(2|U_b|) compared pairwise without
  // division: e_ij = (2n_i+1)|U_j| − (2n_j+1)|U_i| has the sign of τ_i − τ_j and stays within
  // a few max|U| (Bresenham-like), so 128 bits are plenty.
  const Int W[3] = {2 * A[0], 2 * A[1], 2 * A[2]};
  m_e[0] = A[1] - A[0];
  m_e[1] = A[2] - A[0];
  m_e[2] = A[2] - A[1];
  // m_de = {{W1, W2, 0}, {-W0, 0, W2}, {0, -W0, -W1}}, stored one by one (a local table copied
  // in was reloaded in 16-byte halves of freshly stored values: a store-forwarding stall).
  m_de[0][0] = W[1];
  m_de[0][1] = W[2];
  m_de[0][2] = 0;
  m_de[1][0] = -W[0];
  m_de[1][1] = 0;
  m_de[1][2] = W[2];
  m_de[2][0] = 0;
  m_de[2][1] = -W[0];
  m_de[2][2] = -W[1];
  int rem[3] = {0, 0, 0};  // (locals: no reload of the members just stored)
  for (int b = 0; b < 3; ++b) {
    if (m_s[b] == 0) continue;  // never chosen: its e terms say "later" (τ = ∞)
    const int grid = m_s[b] > 0 ? dims[b] - 1 - p[b] : p[b];
    const int seg =
        c.is_point ? clamp_int(crossings(A[b], c.S, m_supercover || m_s[b] > 0)) : INT_MAX;
    rem[b] = std::min(grid, seg);
    m_seg_limited[b] = seg <= grid;
  }
  for (int b = 0; b < 3; ++b) m_rem[b] = m_rem0[b] = rem[b], m_A[b] = A[b];
  for (int b = 0; b < 3; ++b)
    if (m_s[b] != 0 && m_rem[b] == 0 && m_seg_limited[b]) make_infinite(b);

  if (mixed) {
    // L(t): the 6-walk voxel just before slice t, i.e. minor offsets rounded half toward p:
    // magnitude ⌊(2|U_b|t + A − 1)/(2A)⌋ for both signs.
    for (int i = 0; i < 2; ++i) {
      m_r[i] = -A[m_a] - 1;
      m_line[i] = p[m_b[i]];
    }
    m_t = 0;
    m_t_last = c.is_point ? clamp_int(Wide(A[m_a]) >> c.S) : INT_MAX;  // slices t <= |u_a|
    m_near = near->data().data();
    m_stride[0] = 1;
    m_stride[1] = dims[0];
    m_stride[2] = static_cast<std::ptrdiff_t>(dims[0]) * dims[1];
  }
}

template <class Int>
void detail::RayWalk<Int>::make_infinite(int m) {
  // Axis m has no crossing left inside the segment: make every comparison prefer the other
  // axis (as if τ_m = ∞) and freeze the terms that involve it.
  switch (m) {
    case 0:
      m_de[1][0] = m_de[2][1] = 0;
      m_e[0] = m_e[1] = 1;
      break;
    case 1:
      m_de[0][0] = m_de[2][2] = 0;
      m_e[0] = -1;
      m_e[2] = 1;
      break;
    default:
      m_de[0][1] = m_de[1][2] = 0;
      m_e[1] = m_e[2] = -1;
      break;
  }
}

template <class Int>
int detail::RayWalk<Int>::tie_block(int m) {
  int mask = 1 << m;
  if (m == 0) {
    if (m_e[0] == 0) mask |= 2;
    if (m_e[1] == 0) mask |= 4;
  } else if (m == 1 && m_e[2] == 0) {
    mask |= 4;
  }
  if (mask == (1 << m)) return 0;
  // Tied axes never include one made infinite (its terms are ±1), so m_rem == 0 here means
  // that step leaves the grid.
  int ok = 0;
  for (int b = 0; b < 3; ++b)
    if ((mask >> b & 1) && m_rem[b] > 0) ok |= 1 << b;
  m_npending = m_ipending = 0;
  for (int sub = 1; sub < 8; ++sub) {
    if ((sub & ~mask) != 0 || (sub & ~ok) != 0) continue;
    Coord q{m_v[0], m_v[1], m_v[2]};
    for (int b = 0; b < 3; ++b)
      if (sub >> b & 1) q[b] += m_s[b];
    m_pending[m_npending++] = q;
  }
  if (ok == mask) {
    for (int b = 0; b < 3; ++b)
      if (mask >> b & 1) step6(b);
  } else {
    m_stop_after_pending = true;
  }
  return mask;
}

template <class Int>
bool detail::RayWalk<Int>::pop_pending(Coord& out) {
  out = m_pending[m_ipending++];
  if (m_ipending == m_npending) {
    m_ipending = m_npending = 0;
    if (m_stop_after_pending) m_mode = Mode::Done;
  }
  return true;
}

template <class Int>
bool detail::RayWalk<Int>::next6s(Coord& out) {
  if (m_npending) return pop_pending(out);
  const int m = choose();
  // A tie may list block voxels inside the grid even when axis m leaves it.
  if (tie_block(m) == 0) {
    if (m_rem[m] == 0) {
      m_mode = Mode::Done;
      return false;
    }
    step6(m);
    out = Coord{m_v[0], m_v[1], m_v[2]};
    return true;
  }
  if (m_npending == 0) {
    m_mode = Mode::Done;
    return false;
  }
  return pop_pending(out);
}

template <class Int>
void detail::RayWalk<Int>::advance_line() {
  ++m_t;
  for (int i = 0; i < 2; ++i) {
    const Int r = m_r[i] + m_w[i];
    const bool fire = r >= 0;
    m_line[i] += fire ? m_s[m_b[i]] : 0;
    m_r[i] = r - (fire ? m_two_a : Int(0));
  }
}

template <class Int>
bool detail::RayWalk<Int>::box_empty(const int lo_in[3], const int hi_in[3]) const {
  int lo[3], hi[3];
  for (int b = 0; b < 3; ++b) {
    lo[b] = std::max(lo_in[b], 0);
    hi[b] = std::min(hi_in[b], m_dims[b] - 1);
    if (lo[b] > hi[b]) return true;
  }
  unsigned acc = 0;
  for (int k = lo[2]; k <= hi[2]; ++k)
    for (int j = lo[1]; j <= hi[1]; ++j) {
      const std::uint8_t* row = m_near + k * m_stride[2] + j * m_stride[1];
      for (int i = lo[0]; i <= hi[0]; ++i) acc |= row[i];
    }
  return acc == 0;
}

template <class Int>
bool detail::RayWalk<Int>::block_free() {
  if (m_near_dilated) return m_near[m_v[0] + m_v[1] * m_stride[1] + m_v[2] * m_stride[2]] == 0;
  int lo[3], hi[3];
  if (m_free_valid) {
    int d[3], dmax = 0;
    for (int b = 0; b < 3; ++b) {
      d[b] = m_v[b] - m_free_at[b];
      dmax = std::max(dmax, std::abs(d[b]));
    }
    if (dmax == 0) return true;
    if (dmax == 1) {
      // The block moved by d: only its new faces (plane v_b + d_b for d_b != 0) are unknown.
      for (int b = 0; b < 3; ++b) {
        if (d[b] == 0) continue;
        for (int c = 0; c < 3; ++c) lo[c] = m_v[c] - 1, hi[c] = m_v[c] + 1;
        lo[b] = hi[b] = m_v[b] + d[b];
        if (!box_empty(lo, hi)) {
          m_free_valid = false;
          return false;
        }
      }
      for (int b = 0; b < 3; ++b) m_free_at[b] = m_v[b];
      return true;
    }
  }
  for (int c = 0; c < 3; ++c) lo[c] = m_v[c] - 1, hi[c] = m_v[c] + 1;
  m_free_valid = box_empty(lo, hi);
  if (m_free_valid)
    for (int b = 0; b < 3; ++b) m_free_at[b] = m_v[b];
  return m_free_valid;
}

template <class Int>
bool detail::RayWalk<Int>::next_mixed(Coord& out) {
  if (m_npending) return pop_pending(out);
  if (m_t < m_t_last && m_v[m_b[0]] == m_line[0] && m_v[m_b[1]] == m_line[1] && block_free()) {
    // 26-step from L(t) to L(t+1): its crossings lie in [τ_t, τ_t+1), at most one per axis.
    advance_line();
    const bool d0 = m_line[0] != m_v[m_b[0]], d1 = m_line[1] != m_v[m_b[1]];
    if (m_rem[m_a] == 0 || (d0 && m_rem[m_b[0]] == 0) || (d1 && m_rem[m_b[1]] == 0)) {
      m_mode = Mode::Done;  // L(t+1) is outside the grid
      return false;
    }
    step6(m_a);
    if (d0) step6(m_b[0]);
    if (d1) step6(m_b[1]);
    out = Coord{m_v[0], m_v[1], m_v[2]};
    return true;
  }
  const int m = choose();
  if (m_supercover) {
    if (const int mask = tie_block(m)) {
      if (!m_stop_after_pending && (mask >> m_a & 1)) advance_line();
      if (m_npending == 0) {
        m_mode = Mode::Done;
        return false;
      }
      return pop_pending(out);
    }
  }
  if (m_rem[m] == 0) {
    m_mode = Mode::Done;
    return false;
  }
  step6(m);
  if (m == m_a) advance_line();
  out = Coord{m_v[0], m_v[1], m_v[2]};
  return true;
}

template <class Int>
std::int32_t detail::RayWalk<Int>::jump_within(const int lo[3], const int hi[3]) {
  if (m_mode != Mode::Walk6) return skip_within(lo, hi);
  const Wide big = Wide(1) << 90;  // (2N+1)·|U| below stays < 2^123
  if (m_A[0] >= big || m_A[1] >= big || m_A[2] >= big) return skip_within(lo, hi);
  std::int32_t total = 0;
  auto inside = [&](int b, int x) { return x >= lo[b] && x <= hi[b]; };
  if (!inside(0, m_v[0]) || !inside(1, m_v[1]) || !inside(2, m_v[2])) {
    // The current voxel is outside the box: only the next one decides (one next() step).
    const int m = choose();
    if (m_rem[m] == 0) return 0;
    for (int b = 0; b < 3; ++b)
      if (!inside(b, m_v[b] + (b == m ? m_s[b] : 0))) return 0;
    step6(m);
    total = 1;
  }
  // Now the current voxel lies in the box: skip_within steps the axis m = choose() while
  // m_rem[m] > 0 and the new coordinate lies in [lo, hi]. Per axis b (crossings made so far n_b =
  // m_rem0 − m_rem): `room` further steps stay in the box; the walk stops at crossing N_b = n_b +
  // room when room < rem (leaves the box), or N_b = n_b + rem when the grid ends the ray there; an
  // axis whose segment end comes first is only exhausted (made infinite), it stops nothing.
  // Counts (crossings, room) are below 2^32: 64-bit locals; only the products are 128-bit.
  std::int64_t N[3] = {0, 0, 0}, n[3];
  bool stops[3] = {false, false, false};
  for (int b = 0; b < 3; ++b) {
    n[b] = m_rem0[b] - m_rem[b];
    if (m_s[b] == 0) continue;
    std::int64_t room;
    if (m_s[b] > 0)
      room = (std::int64_t{m_v[b]} + 1 < lo[b])
                 ? 0
                 : std::max<std::int64_t>(0, std::int64_t{hi[b]} - m_v[b]);
    else
      room = (std::int64_t{m_v[b]} - 1 > hi[b])
                 ? 0
                 : std::max<std::int64_t>(0, std::int64_t{m_v[b]} - lo[b]);
    if (room < m_rem[b]) {
      stops[b] = true;
      N[b] = n[b] + room;
    } else if (!m_seg_limited[b]) {
      stops[b] = true;
      N[b] = n[b] + m_rem[b];
    }
  }
  // The first stopping crossing in the walk's order: smallest τ, ties to the lowest axis.
  int first = -1;
  for (int b = 0; b < 3; ++b) {
    if (!stops[b]) continue;
    if (first < 0) {
      first = b;
      continue;
    }
    // τ_b < τ_first  <=>  (2N_b+1)·A_first < (2N_first+1)·A_b (b > first: ties keep first)
    if (Wide(2 * N[b] + 1) * m_A[first] < Wide(2 * N[first] + 1) * m_A[b]) first = b;
  }
  for (int a = 0; a < 3; ++a) {
    if (m_s[a] == 0) continue;
    std::int64_t k;
    if (first < 0) {
      k = m_rem[a];
    } else if (a == first) {
      k = N[a] - n[a];
    } else {
      // Crossings c of axis a before the stop: (2c+1)·A_first < P = (2N+1)·A_a, or <= when
      // a < first (ties go to the lower axis); count of c >= 0.
      const Wide P = Wide(2 * N[first] + 1) * m_A[a], Q = m_A[first];
      const Wide count = a < first ? (P >= Q ? floor_div(P - Q, 2 * Q) + 1 : 0)
                                   : (P > Q ? floor_div(P - Q - 1, 2 * Q) + 1 : 0);
      k = static_cast<std::int64_t>(std::clamp<Wide>(count - n[a], 0, m_rem[a]));
    }
    const int ki = static_cast<int>(k);
    m_v[a] += m_s[a] * ki;
    m_rem[a] -= ki;
    n[a] += k;
    total += ki;
  }
  // The error terms e_ij = (2n_i+1)|U_j| − (2n_j+1)|U_i| of the new state, then the axes with
  // no crossing left inside the segment made infinite again (as step6 and the constructor).
  m_e[0] = Wide(2 * n[0] + 1) * m_A[1] - Wide(2 * n[1] + 1) * m_A[0];
  m_e[1] = Wide(2 * n[0] + 1) * m_A[2] - Wide(2 * n[2] + 1) * m_A[0];
  m_e[2] = Wide(2 * n[1] + 1) * m_A[2] - Wide(2 * n[2] + 1) * m_A[1];
  for (int b = 0; b < 3; ++b)
    if (m_s[b] != 0 && m_rem[b] == 0 && m_seg_limited[b]) make_infinite(b);
  return total;
}

template <class Int>
std::int32_t detail::RayWalk<Int>::skip_within(const int lo[3], const int hi[3]) {
  std::int32_t n = 0;
  if (m_mode == Mode::Walk6) {
    for (;;) {
      const int m = choose();
      if (m_rem[m] == 0) return n;  // next() ends the ray
      const int c = m_v[m] + m_s[m];
      if (c < lo[m] || c > hi[m]) return n;
      step6(m);
      ++n;
    }
  }
  if (m_mode == Mode::Line26) {
    // The voxel of the next slice, computed as next26 does, committed only if it is inside.
    const int a = m_a, b0 = m_b[0], b1 = m_b[1];
    bool jumped = false;
    for (;;) {
      if (m_t == m_t_last) {
        // next26 would now append the voxel containing the target, if it differs.
        const Coord f = m_final;
        const bool listed = m_has_final && f != Coord{m_v[0], m_v[1], m_v[2]} &&
                            GridSpec{{m_dims[0], m_dims[1], m_dims[2]}}.contains(f);
        if (listed && f.i >= lo[0] && f.i <= hi[0] && f.j >= lo[1] && f.j <= hi[1] &&
            f.k >= lo[2] && f.k <= hi[2]) {
          m_mode = Mode::Done;
          return n + 1;
        }
        return n;  // next() appends the final voxel (outside the box) or ends
      }
      const Int r0 = m_r[0] + m_w[0], r1 = m_r[1] + m_w[1];
      const bool f0 = r0 >= 0, f1 = r1 >= 0;
      const int va = m_v[a] + m_s[a];
      const int v0 = m_v[b0] + (f0 ? m_s[b0] : 0);
      const int v1 = m_v[b1] + (f1 ? m_s[b1] : 0);
      if (va < lo[a] || va > hi[a] || v0 < lo[b0] || v0 > hi[b0] || v1 < lo[b1] || v1 > hi[b1])
        return n;
      if (static_cast<unsigned>(va) >= static_cast<unsigned>(m_dims[a]) ||
          static_cast<unsigned>(v0) >= static_cast<unsigned>(m_dims[b0]) ||
          static_cast<unsigned>(v1) >= static_cast<unsigned>(m_dims[b1]))
        return n;  // next() ends the ray
      ++m_t;
      m_v[a] = va;
      m_v[b0] = v0;
      m_v[b1] = v1;
      m_r[0] = r0 - (f0 ? m_two_a : Int(0));
      m_r[1] = r1 - (f1 ? m_two_a : Int(0));
      ++n;
      if (jumped || m_two_a >= (Wide(1) << 91)) continue;  // (products below stay < 2^123)
      // The slice just committed lies in the box; the following ones stay in it (and in the
      // grid) while no axis runs out of room. The next26 recurrence in closed form: with
      // r ∈ [−2A, 0), k more slices step a minor axis ⌊(r + k·w + 2A)/(2A)⌋ times, so at most
      // room_b steps allow k ≤ ⌊(2A·room_b − r − 1)/w⌋.
      jumped = true;
      auto room = [&](int b) -> Wide {
        const int top = std::min(hi[b], m_dims[b] - 1), bottom = std::max(lo[b], 0);
        return m_s[b] > 0 ? Wide(top - m_v[b]) : Wide(m_v[b] - bottom);
      };
      // Four 128-bit divisions: worth it only for long runs (not for one 8^3 brick).
      if (room(a) < 8) continue;
      Wide k = std::min<Wide>(room(a), m_t_last == INT_MAX ? Wide(INT_MAX) : Wide(m_t_last - m_t));
      for (int i = 0; i < 2; ++i)
        if (m_w[i] != 0)
          k = std::min(k, floor_div(m_two_a * room(m_b[i]) - m_r[i] - 1, Wide(m_w[i])));
      if (k <= 0) continue;
      m_t += static_cast<int>(k);
      m_v[a] += m_s[a] * static_cast<int>(k);
      for (int i = 0; i < 2; ++i) {
        const Wide acc = m_r[i] + k * m_w[i];
        const Wide fires = floor_div(acc + m_two_a, Wide(m_two_a));
        m_v[m_b[i]] += m_s[m_b[i]] * static_cast<int>(fires);
        m_r[i] = acc - fires * m_two_a;
      }
      n += static_cast<std::int32_t>(k);
    }
  }
  return n;
}

template <class Int>
std::int32_t detail::RayWalk<Int>::count_rest() {
  std::int32_t n = 0;
  Coord q;
  if (m_mode == Mode::Walk6 || m_mode == Mode::Line26) {
    // Unbounded box: only the ray's own end stops the skip; then next() lists at most the
    // final voxel of a 26 point target.
    const int lo[3] = {INT_MIN, INT_MIN, INT_MIN}, hi[3] = {INT_MAX, INT_MAX, INT_MAX};
    n = jump_within(lo, hi);
  }
  while (next(q)) ++n;
  return n;
}

template <class Int>
bool detail::RayWalk<Int>::rest_box(int lo[3], int hi[3], std::int32_t& count) const {
  if (m_mode != Mode::Walk6 && m_mode != Mode::Line26) {
    if (m_mode != Mode::Done) return false;
    count = 0;  // ended: nothing left
    for (int b = 0; b < 3; ++b) lo[b] = 0, hi[b] = -1;
    return true;
  }
  RayWalk copy = *this;
  count = copy.count_rest();
  // Every coordinate moves monotonically (sign m_s), so the voxels still to come lie between
  // the current voxel and the walk's last state; a 26 point target may append m_final (only
  // when it lies in the grid).
  const bool final_listed = m_mode == Mode::Line26 && m_has_final &&
                            GridSpec{{m_dims[0], m_dims[1], m_dims[2]}}.contains(m_final);
  for (int b = 0; b < 3; ++b) {
    lo[b] = std::min(m_v[b], copy.m_v[b]);
    hi[b] = std::max(m_v[b], copy.m_v[b]);
    if (final_listed) lo[b] = std::min(lo[b], m_final[b]), hi[b] = std::max(hi[b], m_final[b]);
  }
  if (count == 0)
    for (int b = 0; b < 3; ++b) lo[b] = 0, hi[b] = -1;
  return true;
}

template class detail::RayWalk<std::int64_t>;
template class detail::RayWalk<detail::RayWide>;

bool DiscreteRay::next(Coord& out) {
  return m_narrow ? walk_at<NarrowWalk>(m_state)->next(out) : walk_at<WideWalk>(m_state)->next(out);
}
bool DiscreteRay::is_exact() const {
  return m_narrow ? walk_at<NarrowWalk>(m_state)->is_exact()
                  : walk_at<WideWalk>(m_state)->is_exact();
}
std::int32_t DiscreteRay::skip_within(const int lo[3], const int hi[3]) {
  return m_narrow ? walk_at<NarrowWalk>(m_state)->skip_within(lo, hi)
                  : walk_at<WideWalk>(m_state)->skip_within(lo, hi);
}
std::int32_t DiscreteRay::jump_within(const int lo[3], const int hi[3]) {
  return m_narrow ? walk_at<NarrowWalk>(m_state)->jump_within(lo, hi)
                  : walk_at<WideWalk>(m_state)->jump_within(lo, hi);
}
std::int32_t DiscreteRay::count_rest() {
  return m_narrow ? walk_at<NarrowWalk>(m_state)->count_rest()
                  : walk_at<WideWalk>(m_state)->count_rest();
}
bool DiscreteRay::at_walk_voxel() const {
  return m_narrow ? walk_at<NarrowWalk>(m_state)->at_walk_voxel()
                  : walk_at<WideWalk>(m_state)->at_walk_voxel();
}
int DiscreteRay::sign(int axis) const {
  return m_narrow ? walk_at<NarrowWalk>(m_state)->sign(axis)
                  : walk_at<WideWalk>(m_state)->sign(axis);
}

RayOptions parse_ray_options(const std::string& text) {
  if (text == "26") return {RayModel::TwentySix, TiePolicy::FixedAxisOrder};
  if (text == "6") return {RayModel::Six, TiePolicy::FixedAxisOrder};
  if (text == "6s" || text == "6-supercover") return {RayModel::Six, TiePolicy::Supercover};
  if (text == "mixed") return {RayModel::Mixed, TiePolicy::FixedAxisOrder};
  if (text == "mixed-6s" || text == "mixed-supercover")
    return {RayModel::Mixed, TiePolicy::Supercover};
  throw InvalidInput("rays: expected 6, 6s, 26, mixed or mixed-6s, got '" + text + "'");
}

Grid3<std::uint8_t> dilate26(const Grid3<std::uint8_t>& objects) {
  // Separable: a 3-wide max along x, then y, then z.
  const GridSpec& spec = objects.spec();
  const int n[3] = {spec.dims[0], spec.dims[1], spec.dims[2]};
  const std::ptrdiff_t stride[3] = {1, n[0], static_cast<std::ptrdiff_t>(n[0]) * n[1]};
  Grid3<std::uint8_t> a(spec), b(spec);
  for (std::size_t i = 0; i < objects.size(); ++i) a[i] = objects[i] != 0;
  for (int axis = 0; axis < 3; ++axis) {
    for (int k = 0; k < n[2]; ++k)
      for (int j = 0; j < n[1]; ++j)
        for (int i = 0; i < n[0]; ++i) {
          const int c[3] = {i, j, k};
          const std::ptrdiff_t idx = i + j * stride[1] + k * stride[2];
          std::uint8_t v = a[idx];
          if (c[axis] > 0) v |= a[idx - stride[axis]];
          if (c[axis] + 1 < n[axis]) v |= a[idx + stride[axis]];
          b[idx] = v;
        }
    std::swap(a, b);
  }
  return a;
}

std::string to_string(const RayOptions& o) {
  const bool s = o.ties == TiePolicy::Supercover;
  switch (o.model) {
    case RayModel::TwentySix:
      return "26";
    case RayModel::Six:
      return s ? "6s" : "6";
    case RayModel::Mixed:
      return s ? "mixed-6s" : "mixed";
  }
  return "26";
}

}  // namespace vox
