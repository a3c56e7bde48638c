// SPDX-License-Identifier: GPL-3.0-or-later
// rasterize / rasterize_bits: analytic primitives by rows. For each row (j, k) of the
// primitive's index box the voxel centres are x(t) = origin + h·(t, j, k), t = i, and the
// primitive's local coordinates q(t) = R^T (x(t) − centre) = q0 + t·u are affine in t. From them
// each row gets, in double, two parameter sets: `inner`, where the exact value of the quantity
// contains() compares lies below its threshold by a margin M, and `outer`, outside of which it
// lies above it by M. M bounds (generously, see Margins) the rounding error of contains() itself
// and of the interval arithmetic here, so contains() is certainly true on `inner` and certainly
// false beyond `outer`: the voxels of `inner` are filled as whole runs and contains() is
// evaluated only on the voxels between the two (widened by one voxel on each side), which
// makes the result equal to the per-voxel rule everywhere, rounding included.
//
// Ball, ellipsoid, box, cylinder and half-space are intersections of convex constraints
// (quadratic |q|² ≤ thr, slabs |q_a| ≤ s, half-lines): inner and outer are intervals, the
// intersections of the constraints' own. The torus is not convex (a row may hold two runs):
// its rows are bisected, bounding (ρ − R)² + q_z² over each piece (ρ = |q_xy|, exact extremes
// of a norm and of an affine function over a segment), until a piece is certainly inside,
// certainly outside, or at most four voxels, which contains() decides.
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>

#include "vox/core/progress.hpp"
#include "vox/voxelize/voxelize.hpp"
#include "voxelize/bit_sink.hpp"
#include "voxelize/methods.hpp"

namespace vox {
namespace {

constexpr double kRoundoff = 0x1p-53;  ///< unit roundoff of double
constexpr double kInf = std::numeric_limits<double>::infinity();

/// Closed interval of the row parameter t; empty when !(lo <= hi) (NaN ends included).
struct Span {
  double lo = -kInf, hi = kInf;
  static Span none() { return {kInf, -kInf}; }
  bool empty() const { return !(lo <= hi); }
  void intersect(const Span& o) {
    if (empty() || o.empty()) {
      *this = none();
      return;
    }
    lo = std::max(lo, o.lo);
    hi = std::min(hi, o.hi);
  }
};

/// A row's classification: contains() is true on `inner`, false outside `outer`.
struct RowSpans {
  Span inner, outer;
  /// Nothing known: every voxel of the row is evaluated.
  static RowSpans unknown() { return {Span::none(), Span{}}; }
  void intersect(const RowSpans& o) {
    inner.intersect(o.inner);
    outer.intersect(o.outer);
  }
};

/// {t : |q0 + t·v|² ≤ thr ∓ margin} for the inner and outer set (v ≠ 0: an interval around the
/// minimizer; v = 0: all or nothing).
template <int N>
RowSpans quadratic(const Eigen::Matrix<double, N, 1>& q0, const Eigen::Matrix<double, N, 1>& v,
                   double thr, double margin) {
  const double a = v.squaredNorm();
  if (a == 0.0) {
    const double f = q0.squaredNorm();
    if (!std::isfinite(f)) return RowSpans::unknown();
    return {f <= thr - margin ? Span{} : Span::none(), f <= thr + margin ? Span{} : Span::none()};
  }
  const double t = -q0.dot(v) / a;
  const double m = (q0 + t * v).squaredNorm();
  if (!std::isfinite(t) || !std::isfinite(m)) return RowSpans::unknown();
  const auto span = [&](double level) {
    if (!(level >= m)) return Span::none();
    const double w = std::sqrt((level - m) / a);
    return Span{t - w, t + w};
  };
  return {span(thr - margin), span(thr + margin)};
}

/// {t : |s0 + t·g| ≤ bound ∓ margin} (two-sided slab).
RowSpans slab(double s0, double g, double bound, double margin) {
  const auto span = [&](double b) {
    if (!(b >= 0.0)) return Span::none();
    if (g == 0.0) return std::abs(s0) <= b ? Span{} : Span::none();
    const double t1 = (-b - s0) / g, t2 = (b - s0) / g;
    return Span{std::min(t1, t2), std::max(t1, t2)};
  };
  if (!std::isfinite(s0)) return RowSpans::unknown();
  return {span(bound - margin), span(bound + margin)};
}

/// {t : s0 + t·g ≤ ∓ margin} (half-line).
RowSpans half_line(double s0, double g, double margin) {
  const auto span = [&](double b) {
    if (g == 0.0) return s0 <= b ? Span{} : Span::none();
    const double t = (b - s0) / g;
    return g > 0 ? Span{-kInf, t} : Span{t, kInf};
  };
  if (!std::isfinite(s0)) return RowSpans::unknown();
  return {span(-margin), span(margin)};
}

/// t clamped to a range where int conversion is safe, floored / ceiled.
long long floor_index(double t) {
  return static_cast<long long>(std::floor(std::clamp(t, -0x1p40, 0x1p40)));
}
long long ceil_index(double t) {
  return static_cast<long long>(std::ceil(std::clamp(t, -0x1p40, 0x1p40)));
}

/// Writes into a dense byte mask (rows of distinct k are written by one task each).
struct ByteSink {
  std::uint8_t* data;
  void set(std::size_t v) { data[v] = 1; }
  void fill(std::size_t a, std::size_t b) { std::memset(data + a, 1, b - a); }
};

/// The per-row rasterizer of one primitive over its index box [lo, hi].
class RowRaster {
 public:
  RowRaster(const Primitive& p, const GridSpec& spec, const std::array<int, 3>& lo,
            const std::array<int, 3>& hi, bool reference)
      : m_p(p), m_spec(spec), m_i0(lo[0]), m_i1(hi[0]), m_per_voxel(reference) {
    m_rt = p.rotation.transpose();
    m_step = m_rt.col(0) * spec.h;
    m_normal = p.rotation.col(2);
    if (!m_per_voxel) set_margins();
  }

  /// Decides the voxels of row (j, k) into `sink` (linear indices; `row` = index of (0, j, k)).
  template <class Sink>
  void row(int j, int k, std::size_t row, Sink& sink) const {
    if (m_per_voxel) return evaluate(j, k, row, m_i0, m_i1, sink);
    const Vec3 x0(m_spec.origin.x(), m_spec.origin.y() + m_spec.h * j,
                  m_spec.origin.z() + m_spec.h * k);
    const Vec3 d = x0 - m_p.centre;
    if (m_p.kind == Primitive::Kind::Torus) return torus_row(m_rt * d, j, k, row, sink);
    RowSpans s = RowSpans::unknown();
    if (m_p.kind == Primitive::Kind::HalfSpace) {
      s = half_line(d.dot(m_normal), m_spec.h * m_normal.x(), m_margin);
    } else {
      s = convex_spans(m_rt * d);
    }
    emit(s, j, k, row, sink);
  }

 private:
  /// Margins (see the file comment): δq bounds the error of each computed local coordinate
  /// q_a (world positions up to B, centre up to C, |R| entries up to Rmax; the difference
  /// x − centre is where precision goes, so δq scales with B + C, not with |q|); each
  /// constraint's margin bounds its value's error in the near region (at most twice the
  /// threshold's scale away from the surface; farther out the value exceeds its threshold by
  /// far more than its error), times 4. A primitive whose margin is not small against its own
  /// size (absurd scale ratios, non-finite fields) is evaluated per voxel.
  void set_margins() {
    const double u = kRoundoff;
    double B = 0.0;
    for (int a = 0; a < 3; ++a)
      B = std::max(B, std::abs(m_spec.origin[a]) + m_spec.h * std::max(m_spec.dims[a], 1));
    const double C = m_p.centre.cwiseAbs().maxCoeff();
    const double rmax = m_p.rotation.cwiseAbs().maxCoeff();
    const double dq = 32.0 * u * std::max(rmax, 1.0) * (B + C);
    const Vec3& s = m_p.size;
    // Margin of |q|² ≤ thr, |q| ≈ sqrt(thr) near the surface, error dn per coordinate.
    const auto quad_margin = [&](double thr, double dn) {
      const double qn = 2.0 * std::sqrt(thr);
      return 4.0 * (4.0 * qn * dn + 4.0 * dn * dn + 16.0 * u * qn * qn);
    };
    const auto lin_margin = [&](double bound) { return 6.0 * dq + 8.0 * u * bound; };
    bool sane = std::isfinite(dq) && m_step.allFinite() && m_normal.allFinite();
    const auto small = [&](double margin, double scale) {
      sane = sane && std::isfinite(margin) && std::isfinite(scale) && margin <= 1e-3 * scale;
    };
    switch (m_p.kind) {
      case Primitive::Kind::Ball:
        m_thr = s.x() * s.x();
        m_margin = quad_margin(m_thr, 2.0 * dq);
        small(m_margin, m_thr);
        break;
      case Primitive::Kind::Ellipsoid: {
        m_inv = s.cwiseInverse();
        m_margin = quad_margin(1.0, 2.0 * dq / s.minCoeff() + 8.0 * u);
        small(m_margin, 1.0);
        sane = sane && m_inv.allFinite() && (s.array() > 0).all();
        break;
      }
      case Primitive::Kind::Box:
        for (int a = 0; a < 3; ++a) {
          m_box_margin[a] = lin_margin(std::abs(s[a]));
          small(m_box_margin[a], std::abs(s[a]));
        }
        break;
      case Primitive::Kind::Cylinder:
        m_thr = s.x() * s.x();
        m_margin = quad_margin(m_thr, 2.0 * dq);
        m_box_margin[2] = lin_margin(std::abs(s.y()));
        small(m_margin, m_thr);
        small(m_box_margin[2], std::abs(s.y()));
        break;
      case Primitive::Kind::HalfSpace: {
        const double dn = 32.0 * u * std::max(m_normal.cwiseAbs().maxCoeff(), 1.0) * (B + C);
        m_margin = 6.0 * dn;
        sane = sane && std::isfinite(m_margin);
        break;
      }
      case Primitive::Kind::Torus: {
        const double R = std::abs(s.x()), r = std::abs(s.y());
        const double d1 = 4.0 * dq + 4.0 * u * (R + 2.0 * r);
        m_thr = s.y() * s.y();
        m_margin = 4.0 * (8.0 * r * (d1 + dq) + 2.0 * d1 * d1 + 8.0 * dq * dq + 32.0 * u * r * r);
        small(m_margin, m_thr);
        // The candidates: inside the ball |q| ≤ R + r and the slab |q_z| ≤ r.
        m_torus_ball = (R + r) * (R + r);
        m_torus_ball_margin = quad_margin(m_torus_ball, 2.0 * dq + 4.0 * u * (R + r));
        m_box_margin[2] = lin_margin(r);
        small(m_torus_ball_margin, m_torus_ball);
        break;
      }
    }
    m_per_voxel = !sane;
  }

  RowSpans convex_spans(const Vec3& q0) const {
    const Vec3& s = m_p.size;
    switch (m_p.kind) {
      case Primitive::Kind::Ball:
        return quadratic<3>(q0, m_step, m_thr, m_margin);
      case Primitive::Kind::Ellipsoid:
        return quadratic<3>(q0.cwiseProduct(m_inv), m_step.cwiseProduct(m_inv), 1.0, m_margin);
      case Primitive::Kind::Box: {
        RowSpans out = slab(q0.x(), m_step.x(), s.x(), m_box_margin[0]);
        out.intersect(slab(q0.y(), m_step.y(), s.y(), m_box_margin[1]));
        out.intersect(slab(q0.z(), m_step.z(), s.z(), m_box_margin[2]));
        return out;
      }
      case Primitive::Kind::Cylinder: {
        RowSpans out = quadratic<2>(q0.head<2>(), m_step.head<2>(), m_thr, m_margin);
        out.intersect(slab(q0.z(), m_step.z(), s.y(), m_box_margin[2]));
        return out;
      }
      case Primitive::Kind::Torus:
      case Primitive::Kind::HalfSpace:
        break;
    }
    return RowSpans::unknown();
  }

  /// The voxels [a, b] ∩ [i0, i1] that `outer` leaves (one voxel of slack each side); false
  /// when none.
  bool candidates(const Span& outer, int& a, int& b) const {
    if (outer.empty()) return false;
    const long long lo = std::max<long long>(m_i0, ceil_index(outer.lo) - 1);
    const long long hi = std::min<long long>(m_i1, floor_index(outer.hi) + 1);
    if (lo > hi) return false;
    a = static_cast<int>(lo);
    b = static_cast<int>(hi);
    return true;
  }

  template <class Sink>
  void emit(const RowSpans& s, int j, int k, std::size_t row, Sink& sink) const {
    int a, b;
    if (!candidates(s.outer, a, b)) return;
    long long fa = b + 1, fb = b;  // filled run, inside `inner` by one voxel each side
    if (!s.inner.empty()) {
      fa = std::max<long long>(a, ceil_index(s.inner.lo) + 1);
      fb = std::min<long long>(b, floor_index(s.inner.hi) - 1);
    }
    if (fa > fb) return evaluate(j, k, row, a, b, sink);
    evaluate(j, k, row, a, static_cast<int>(fa) - 1, sink);
    sink.fill(row + static_cast<std::size_t>(fa), row + static_cast<std::size_t>(fb) + 1);
    evaluate(j, k, row, static_cast<int>(fb) + 1, b, sink);
  }

  /// contains() on voxels [a, b] of the row (the per-voxel rule itself).
  template <class Sink>
  void evaluate(int j, int k, std::size_t row, int a, int b, Sink& sink) const {
    for (int i = a; i <= b; ++i)
      if (m_p.contains(m_spec.world(Coord{i, j, k}))) sink.set(row + static_cast<std::size_t>(i));
  }

  template <class Sink>
  void torus_row(const Vec3& q0, int j, int k, std::size_t row, Sink& sink) const {
    RowSpans s = quadratic<3>(q0, m_step, m_torus_ball, m_torus_ball_margin);
    s.intersect(slab(q0.z(), m_step.z(), m_p.size.y(), m_box_margin[2]));
    int a, b;
    if (!candidates(s.outer, a, b)) return;
    if (!q0.allFinite()) return evaluate(j, k, row, a, b, sink);
    torus_piece(q0, j, k, row, a, b, sink);
  }

  /// Bisection of voxels [a, b] of a torus row by bounds of F = (ρ − R)² + q_z² over the
  /// segment q(a)..q(b).
  template <class Sink>
  void torus_piece(const Vec3& q0, int j, int k, std::size_t row, int a, int b, Sink& sink) const {
    if (b - a < 4) return evaluate(j, k, row, a, b, sink);
    const double R = m_p.size.x();
    const Vec3 qa = q0 + a * m_step, qb = q0 + b * m_step;
    const Eigen::Vector2d pa = qa.head<2>(), pb = qb.head<2>(), dp = pb - pa;
    const double ra = pa.norm(), rb = pb.norm();
    const double dd = dp.squaredNorm();
    const double w = dd > 0.0 ? std::clamp(-pa.dot(dp) / dd, 0.0, 1.0) : 0.0;
    const double rho_min = std::min({(pa + w * dp).norm(), ra, rb});
    const double rho_max = std::max(ra, rb);
    const double e_lo = (rho_min - R) * (rho_min - R), e_hi = (rho_max - R) * (rho_max - R);
    const double radial_lo = rho_min <= R && R <= rho_max ? 0.0 : std::min(e_lo, e_hi);
    const double radial_hi = std::max(e_lo, e_hi);
    const double za = qa.z() * qa.z(), zb = qb.z() * qb.z();
    const double axial_lo = qa.z() * qb.z() <= 0.0 ? 0.0 : std::min(za, zb);
    const double axial_hi = std::max(za, zb);
    const double lower = radial_lo + axial_lo, upper = radial_hi + axial_hi;
    if (lower >= m_thr + m_margin) return;  // certainly outside (NaN: not taken)
    if (upper <= m_thr - m_margin) {
      sink.fill(row + static_cast<std::size_t>(a), row + static_cast<std::size_t>(b) + 1);
      return;
    }
    const int mid = a + (b - a) / 2;
    torus_piece(q0, j, k, row, a, mid, sink);
    torus_piece(q0, j, k, row, mid + 1, b, sink);
  }

  const Primitive& m_p;
  GridSpec m_spec;
  int m_i0, m_i1;
  bool m_per_voxel;
  Eigen::Matrix3d m_rt;
  Vec3 m_step, m_normal, m_inv = Vec3::Ones();
  double m_thr = 0.0, m_margin = 0.0;
  std::array<double, 3> m_box_margin{0.0, 0.0, 0.0};
  double m_torus_ball = 0.0, m_torus_ball_margin = 0.0;
};

/// Runs `raster` over the rows of the index box, parallel over k; make_sink(k0, k1) gives the
/// writer of slices [k0, k1).
template <class MakeSink>
void rasterize_rows(const Primitive& primitive, const GridSpec& spec, const RasterOptions& options,
                    MakeSink&& make_sink) {
  if (spec.size() == 0) return;
  std::array<int, 3> lo, hi;
  detail::primitive_index_box(primitive, spec, lo, hi);
  if (lo[0] > hi[0] || lo[1] > hi[1] || lo[2] > hi[2]) return;
  const RowRaster raster(primitive, spec, lo, hi, options.reference);
  const std::size_t sx = static_cast<std::size_t>(spec.dims[0]);
  const std::size_t sxy = sx * static_cast<std::size_t>(spec.dims[1]);
  ProgressScope progress("voxelize", static_cast<std::uint64_t>(hi[2] - lo[2] + 1));
  tbb::parallel_for(tbb::blocked_range<int>(lo[2], hi[2] + 1),
                    [&](const tbb::blocked_range<int>& r) {
                      auto sink = make_sink(r.begin(), r.end());
                      for (int k = r.begin(); k != r.end(); ++k)
                        for (int j = lo[1]; j <= hi[1]; ++j)
                          raster.row(j, k, sx * static_cast<std::size_t>(j) + sxy * k, sink);
                      progress.advance(r.size());
                    });
}

}  // namespace

Grid3<std::uint8_t> rasterize(const Primitive& primitive, const GridSpec& spec,
                              const RasterOptions& options) {
  Grid3<std::uint8_t> mask(spec, 0);
  rasterize_rows(primitive, spec, options, [&](int, int) { return ByteSink{mask.data().data()}; });
  return mask;
}

BitGrid rasterize_bits(const Primitive& primitive, const GridSpec& spec,
                       const RasterOptions& options) {
  BitGrid bits(spec);
  const std::size_t sxy = static_cast<std::size_t>(spec.dims[0]) * spec.dims[1];
  rasterize_rows(primitive, spec, options, [&](int k0, int k1) {
    return detail::SlabBitWriter(bits.words().data(), sxy * k0, sxy * k1);
  });
  return bits;
}

}  // namespace vox
