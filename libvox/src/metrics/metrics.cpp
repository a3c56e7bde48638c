// SPDX-License-Identifier: GPL-3.0-or-later
// Metrics of a discrete visible set against an exact reference (DESIGN.md, Exact references
// and metrics).
#include "vox/metrics/metrics.hpp"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <nlohmann/json.hpp>

#include "vox/core/error.hpp"
#include "vox/core/progress.hpp"

namespace vox {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

using P2 = std::array<double, 2>;

/// 2D points in uniform square buckets (CSR layout) for nearest-neighbour queries.
class Buckets {
 public:
  explicit Buckets(std::vector<P2> pts) : m_pts(std::move(pts)) {
    if (m_pts.empty()) return;
    m_lo = m_pts[0];
    P2 hi = m_pts[0];
    for (const P2& p : m_pts)
      for (int a = 0; a < 2; ++a) m_lo[a] = std::min(m_lo[a], p[a]), hi[a] = std::max(hi[a], p[a]);
    // Cells of one pixel, coarser when the points are sparse over their box.
    const double n = static_cast<double>(m_pts.size());
    const double area = (hi[0] - m_lo[0] + 1) * (hi[1] - m_lo[1] + 1);
    m_cell = std::max(1.0, std::sqrt(area / (4 * n + 1024)));
    for (int a = 0; a < 2; ++a)
      m_n[a] = static_cast<int>(std::floor((hi[a] - m_lo[a]) / m_cell)) + 1;
    m_start.assign(static_cast<std::size_t>(m_n[0]) * m_n[1] + 1, 0);
    std::vector<std::size_t> cell_of(m_pts.size());
    for (std::size_t i = 0; i < m_pts.size(); ++i) {
      cell_of[i] = cell_index(cell(m_pts[i][0], 0), cell(m_pts[i][1], 1));
      ++m_start[cell_of[i] + 1];
    }
    for (std::size_t c = 1; c < m_start.size(); ++c) m_start[c] += m_start[c - 1];
    m_items.resize(m_pts.size());
    std::vector<std::size_t> fill(m_start.begin(), m_start.end() - 1);
    for (std::size_t i = 0; i < m_pts.size(); ++i) m_items[fill[cell_of[i]]++] = i;
  }

  /// Distance from q to the nearest point (+∞ when there is none). Rings of cells around q's
  /// (clamped) cell; cells of ring r + 1 are at least r·cell away (projection onto the box is
  /// non-expansive), so the search stops once the best distance is ≤ r·cell.
  double nearest(const P2& q) const {
    if (m_pts.empty()) return kInf;
    const int cx = std::clamp(cell(q[0], 0), 0, m_n[0] - 1);
    const int cy = std::clamp(cell(q[1], 1), 0, m_n[1] - 1);
    double best2 = kInf;
    const int rmax = std::max(m_n[0], m_n[1]);
    for (int r = 0; r <= rmax; ++r) {
      for (int y = cy - r; y <= cy + r; ++y) {
        if (y < 0 || y >= m_n[1]) continue;
        const bool edge_row = (y == cy - r || y == cy + r);
        for (int x = cx - r; x <= cx + r; x += (edge_row ? 1 : 2 * r)) {
          if (x >= 0 && x < m_n[0]) {
            const std::size_t c = cell_index(x, y);
            for (std::size_t k = m_start[c]; k < m_start[c + 1]; ++k) {
              const P2& p = m_pts[m_items[k]];
              const double dx = p[0] - q[0], dy = p[1] - q[1];
              best2 = std::min(best2, dx * dx + dy * dy);
            }
          }
          if (r == 0) break;
        }
      }
      const double bound = r * m_cell;
      if (best2 <= bound * bound) break;
    }
    return std::sqrt(best2);
  }

 private:
  int cell(double v, int a) const { return static_cast<int>(std::floor((v - m_lo[a]) / m_cell)); }
  std::size_t cell_index(int x, int y) const {
    return static_cast<std::size_t>(y) * static_cast<std::size_t>(m_n[0]) +
           static_cast<std::size_t>(x);
  }
  std::vector<P2> m_pts;
  P2 m_lo{0, 0};
  double m_cell = 1;
  int m_n[2] = {1, 1};
  std::vector<std::size_t> m_start, m_items;
};

DistanceStats stats(std::vector<double> d) {
  DistanceStats s;
  s.samples = d.size();
  if (d.empty()) return s;
  std::sort(d.begin(), d.end());
  const auto rank = [&](double p) {
    const auto r = static_cast<std::size_t>(std::ceil(p * static_cast<double>(d.size())));
    return d[std::clamp<std::size_t>(r, 1, d.size()) - 1];
  };
  s.median = rank(0.5);
  s.p99 = rank(0.99);
  s.max = d.back();
  const auto frac = [&](double x) {
    const auto it = std::upper_bound(d.begin(), d.end(), x);
    return static_cast<double>(d.end() - it) / static_cast<double>(d.size());
  };
  s.beyond_0_5 = frac(0.5);
  s.beyond_0_75 = frac(0.75);
  s.beyond_1 = frac(1.0);
  return s;
}

std::string num(double v) {
  if (!std::isfinite(v)) return "null";
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}
std::string num(std::size_t v) {
  return std::to_string(v);
}

/// One output value: a count (integer) or another number.
struct Entry {
  std::string name;  ///< dotted: JSON nesting follows the dots
  double value = 0;
  bool integer = false;
  /// As to_lines writes it (MetricField::format): a count in decimal, other numbers as the
  /// shortest round-trip form, non-finite as null.
  std::string text() const {
    return integer && value >= 0 ? num(static_cast<std::size_t>(value)) : num(value);
  }
  /// The same value for to_json.
  nlohmann::ordered_json json() const {
    if (!std::isfinite(value)) return nullptr;
    if (integer && value >= 0) return static_cast<std::uint64_t>(value);
    return value;
  }
};

/// Flat list in output order: metric_fields(), then per-object confusion.
std::vector<Entry> entries(const Metrics& m) {
  std::vector<Entry> e;
  for (const MetricField& f : metric_fields()) e.push_back({f.name, f.value(m), f.integer});
  for (std::size_t i = 0; i < m.confusion.objects.size(); ++i) {
    const std::string pre = "objects." + std::to_string(m.confusion.objects[i]) + ".";
    const Confusion& c = m.confusion.per_object[i];
    const std::pair<const char*, std::size_t> counts[] = {
        {"tp", c.tp}, {"fp", c.fp}, {"fn", c.fn}, {"tn", c.tn}};
    for (const auto& [k, v] : counts) e.push_back({pre + k, static_cast<double>(v), true});
    e.push_back({pre + "precision", c.precision(), false});
    e.push_back({pre + "recall", c.recall(), false});
  }
  return e;
}

/// Does the segment [a, b] leave the r-dilation of `solid`? Branch and bound on the
/// 1-Lipschitz f = distance_to_solid (classify_intrusions). `fa`: f(a) when known (< 0: not).
bool leaves_band(const ExactSolids& solids, int solid, const Vec3& a, const Vec3& b, double r,
                 double step, double fa) {
  const double len = (b - a).norm();
  const double cap = 2 * r + step + 1;  // any value > r: capped f is still 1-Lipschitz
  const auto f = [&](double s) {
    return solids.distance_to_solid(solid, a + (s / len) * (b - a), cap);
  };
  if (fa < 0) fa = solids.distance_to_solid(solid, a, cap);
  if (fa > r) return true;
  if (!(len > 0) || fa + len <= r) return false;  // f ≤ f(a) + |x − a| on the segment
  const double fb = f(len);
  if (fb > r) return true;
  // Shortcut, exact: when at most r of the segment lies outside the solid, every outside
  // piece is shorter than r and has an end on the solid's boundary, so f ≤ r on it.
  if (solids.inside_length(solid, a, b) >= len - r) return false;
  struct Piece {
    double s0, f0, s1, f1;
  };
  std::vector<Piece> todo{{0, fa, len, fb}};
  int samples = 0;
  while (!todo.empty()) {
    const Piece p = todo.back();
    todo.pop_back();
    if ((p.f0 + p.f1 + (p.s1 - p.s0)) / 2 <= r) continue;  // max f on the piece ≤ r
    if (p.s1 - p.s0 <= step) continue;                     // resolution reached: staying
    if (++samples > (1 << 14)) return false;               // sample budget: staying
    const double sm = 0.5 * (p.s0 + p.s1), fm = f(sm);
    if (fm > r) return true;
    todo.push_back({p.s0, p.f0, sm, fm});
    todo.push_back({sm, fm, p.s1, p.f1});
  }
  return false;
}

void require_options(const MetricsOptions& o) {
  const std::pair<const char*, double> all[] = {
      {"tau_image_px", o.tau_image_px},           {"tau_depth_voxels", o.tau_depth_voxels},
      {"tau_cross_voxels", o.tau_cross_voxels},   {"min_inside_voxels", o.min_inside_voxels},
      {"sheet_band_voxels", o.sheet_band_voxels}, {"sheet_step_voxels", o.sheet_step_voxels}};
  for (const auto& [name, v] : all)
    if (!(v >= 0) || !std::isfinite(v))
      throw InvalidInput(std::string("metrics: tolerances must be finite and >= 0 (") + name + " " +
                         std::to_string(v) + ")");
  if (!(o.sheet_step_voxels > 0)) throw InvalidInput("metrics: sheet_step_voxels must be > 0");
}

}  // namespace

Confusion& Confusion::operator+=(const Confusion& o) {
  tp += o.tp;
  fp += o.fp;
  fn += o.fn;
  tn += o.tn;
  return *this;
}

ConfusionTable confusion(const SurfacePoints& points, const std::vector<PointVisibility>& discrete,
                         const std::vector<std::uint8_t>& exact) {
  if (discrete.size() != points.size() || exact.size() != points.size() ||
      points.objects.size() != points.size())
    throw InvalidInput("metrics: " + std::to_string(points.size()) + " points, " +
                       std::to_string(points.objects.size()) + " object ids, " +
                       std::to_string(discrete.size()) + " discrete results and " +
                       std::to_string(exact.size()) + " exact flags");
  std::map<ObjectId, Confusion> by;
  for (std::size_t n = 0; n < points.size(); ++n) {
    const bool d = discrete[n].state == PointState::Visible, x = exact[n] != 0;
    Confusion& c = by[points.objects[n]];
    (d ? (x ? c.tp : c.fp) : (x ? c.fn : c.tn)) += 1;
  }
  ConfusionTable t;
  for (const auto& [id, c] : by) {
    t.objects.push_back(id);
    t.per_object.push_back(c);
    t.total += c;
  }
  return t;
}

std::vector<IntrusionKind> classify_intrusions(const GridSpec& spec, const SurfacePoints& points,
                                               const std::vector<PointVisibility>& discrete,
                                               const ExactSolids& solids, const Camera& camera,
                                               const MetricsOptions& options) {
  require_options(options);
  const std::size_t n = points.size();
  if (discrete.size() != n || points.objects.size() != n)
    throw InvalidInput("metrics: " + std::to_string(n) + " points, " +
                       std::to_string(points.objects.size()) + " object ids and " +
                       std::to_string(discrete.size()) + " discrete results");
  const double h = spec.h;
  for (std::size_t i = 0; i < n; ++i)
    if (discrete[i].state == PointState::Visible && solids.solid_of(points.objects[i]) < 0)
      throw InvalidInput("metrics: the exact reference has no solid for object " +
                         std::to_string(points.objects[i]));
  // Orthographic rays start in front of every solid (and of the grid), with a margin.
  Eigen::AlignedBox3d box = solids.solids_bounds();
  box.extend(spec.world(Vec3(-0.5, -0.5, -0.5)));
  box.extend(spec.world(Vec3(spec.dims[0] - 0.5, spec.dims[1] - 0.5, spec.dims[2] - 0.5)));
  double front = kInf;
  for (int c = 0; c < 8; ++c)
    front = std::min(
        front, camera.forward().dot(box.corner(static_cast<Eigen::AlignedBox3d::CornerType>(c))));
  front -= 1e-3 * box.diagonal().norm() + h;

  const double tau_x = options.tau_cross_voxels * h, min_in = options.min_inside_voxels * h;
  const double band = options.sheet_band_voxels * h, step = options.sheet_step_voxels * h;
  const double tau_d = options.tau_depth_voxels * h;
  std::vector<IntrusionKind> out(n, IntrusionKind::None);
  tbb::parallel_for(
      tbb::blocked_range<std::size_t>(0, n, 64), [&](const tbb::blocked_range<std::size_t>& r) {
        for (std::size_t i = r.begin(); i != r.end(); ++i) {
          if (discrete[i].state != PointState::Visible) continue;
          const Vec3 P = spec.world(points.points[i]);
          const Vec3 A = camera.is_perspective()
                             ? camera.centre()
                             : Vec3(P - (camera.forward().dot(P) - front) * camera.forward());
          if (!((P - A).squaredNorm() > 0)) continue;
          const int own = solids.solid_of(points.objects[i]);
          const auto hit = solids.first_hit(A, P);
          if (!hit) continue;
          const double L = (P - A).norm();
          const double delta = (1 - hit->t) * L;
          std::optional<SolidHit> own_hit;
          if (hit->solid != own) {
            if (delta > tau_x && solids.inside_length(hit->solid, A, P) >= min_in) {
              out[i] = IntrusionKind::CrossObject;
              continue;
            }
            own_hit = solids.first_hit(A, P, own);
          } else {
            own_hit = hit;
          }
          if (own_hit) {
            const Vec3 H = A + own_hit->t * (P - A);
            // H lies on S's boundary: f(H) = 0.
            if (leaves_band(solids, own, H, P, band, step, 0.0)) {
              out[i] = IntrusionKind::HiddenSheet;
              continue;
            }
          }
          if (delta > tau_d) out[i] = IntrusionKind::DepthBand;
        }
      });
  return out;
}

std::string MetricField::format(const Metrics& m) const {
  return Entry{name, value(m), integer}.text();
}

std::string MetricField::column() const {
  std::string c = name;
  std::replace(c.begin(), c.end(), '.', '_');
  return c;
}

const std::vector<MetricField>& metric_fields() {
  using M = const Metrics&;
  static const std::vector<MetricField> fields = [] {
    std::vector<MetricField> f = {
        {"tau_image_px", "tolerance: image radius (pixels) for uncovered_fn and gaps_within_tau",
         false, [](M m) { return double(m.options.tau_image_px); }},
        {"tau_depth_voxels",
         "tolerance: depth match for gaps and threshold of depth_band_exceedances (voxels)", false,
         [](M m) { return double(m.options.tau_depth_voxels); }},
        {"tau_cross_voxels",
         "tolerance: a cross-object intrusion's first exact hit is nearer than p by more "
         "(voxels)",
         false, [](M m) { return double(m.options.tau_cross_voxels); }},
        {"min_inside_voxels",
         "tolerance: least length of a cross-object intrusion's ray inside the other solid "
         "(voxels)",
         false, [](M m) { return double(m.options.min_inside_voxels); }},
        {"sheet_band_voxels",
         "tolerance: radius of the own solid's dilation a hidden-sheet ray leaves (voxels)", false,
         [](M m) { return double(m.options.sheet_band_voxels); }},
        {"sheet_step_voxels", "tolerance: resolution of the hidden-sheet test (voxels)", false,
         [](M m) { return double(m.options.sheet_step_voxels); }},
        {"pixel", "pixel side of the depth image in (u, v) units", false,
         [](M m) { return double(m.pixel); }},
        {"visible", "discrete-visible points", true, [](M m) { return double(m.visible); }},
        {"exact_visible", "exactly visible points (reference flag)", true,
         [](M m) { return double(m.exact_visible); }},
        {"tp", "visible and exactly visible", true,
         [](M m) { return double(m.confusion.total.tp); }},
        {"fp", "visible, exactly hidden", true, [](M m) { return double(m.confusion.total.fp); }},
        {"fn", "hidden, exactly visible", true, [](M m) { return double(m.confusion.total.fn); }},
        {"tn", "hidden and exactly hidden", true, [](M m) { return double(m.confusion.total.tn); }},
        {"precision", "tp / (tp + fp)", false,
         [](M m) { return double(m.confusion.total.precision()); }},
        {"recall", "tp / (tp + fn)", false, [](M m) { return double(m.confusion.total.recall()); }},
        {"uncovered_fn", "FN points farther than tau_image_px from every visible projection", true,
         [](M m) { return double(m.uncovered_fn); }},
        {"intrusions", "occlusion errors: intrusions_cross_object + intrusions_hidden_sheet", true,
         [](M m) { return double(m.intrusions); }},
        {"intrusions_cross_object",
         "visible points whose exact ray first meets another solid, more than tau_cross "
         "nearer, and runs at least min_inside inside it",
         true, [](M m) { return double(m.intrusions_cross_object); }},
        {"intrusions_hidden_sheet",
         "visible points whose exact ray meets their own solid first and, on the way back to "
         "p, leaves its sheet_band dilation",
         true, [](M m) { return double(m.intrusions_hidden_sheet); }},
        {"depth_band_exceedances",
         "visible points, no intrusion, whose exact ray meets a surface more than tau_depth "
         "nearer (discretization band, grazing incidence)",
         true, [](M m) { return double(m.depth_band_exceedances); }},
        {"foreground_pixels", "foreground pixels of the exact depth image", true,
         [](M m) { return double(m.foreground_pixels); }},
        {"gaps", "foreground pixels without a visible point of matching depth", true,
         [](M m) { return double(m.gaps); }},
        {"gaps_within_tau",
         "foreground pixels farther than tau_image_px from every visible point of matching "
         "depth",
         true, [](M m) { return double(m.gaps_within_tau); }},
        {"outline", "visible points projected on background or outside the frame", true,
         [](M m) { return double(m.outline); }},
    };
    // Coverage statistics (captureless lambdas per member: the getter is a plain function).
#define VOX_COVERAGE_FIELDS(member, label)                                       \
  f.push_back({#member ".samples", label ": samples", true,                      \
               [](M m) { return double(m.member.samples); }});                   \
  f.push_back({#member ".median", label ": median distance (px)", false,         \
               [](M m) { return double(m.member.median); }});                    \
  f.push_back({#member ".p99", label ": 99th percentile (px)", false,            \
               [](M m) { return double(m.member.p99); }});                       \
  f.push_back({#member ".max", label ": largest distance (px)", false,           \
               [](M m) { return double(m.member.max); }});                       \
  f.push_back({#member ".beyond_0_5", label ": fraction beyond 0.5 px", false,   \
               [](M m) { return double(m.member.beyond_0_5); }});                \
  f.push_back({#member ".beyond_0_75", label ": fraction beyond 0.75 px", false, \
               [](M m) { return double(m.member.beyond_0_75); }});               \
  f.push_back({#member ".beyond_1", label ": fraction beyond 1 px", false,       \
               [](M m) { return double(m.member.beyond_1); }});
    VOX_COVERAGE_FIELDS(coverage, "coverage of the exact image by visible points")
    VOX_COVERAGE_FIELDS(coverage_same_object, "coverage by visible points of the same object")
#undef VOX_COVERAGE_FIELDS
    return f;
  }();
  return fields;
}

Metrics compute_metrics(const GridSpec& spec, const SurfacePoints& points,
                        const std::vector<PointVisibility>& discrete,
                        const std::vector<std::uint8_t>& exact, const DepthImage& image,
                        const ExactSolids& solids, const Camera& camera,
                        const MetricsOptions& options, const DepthImage* coverage_image) {
  require_options(options);
  const auto check_image = [](const DepthImage& img, const char* what) {
    if (img.depth.size() != img.frame.size() || img.object.size() != img.frame.size() ||
        !(img.frame.pixel > 0))
      throw InvalidInput(std::string("metrics: ") + what + " is inconsistent with its frame");
  };
  check_image(image, "depth image");
  const DepthImage& cover = coverage_image ? *coverage_image : image;
  check_image(cover, "coverage image");
  // Phases: projections and gaps, intrusions (one exact ray per visible point), the rest.
  ProgressScope progress("metrics", 3);

  Metrics m;
  m.options = options;
  m.confusion = confusion(points, discrete, exact);
  const ImageFrame& frame = image.frame;
  m.pixel = frame.pixel;
  m.tau_depth = options.tau_depth_voxels * spec.h;

  // Projections of all points, in pixel coordinates of the main frame.
  const std::size_t n = points.size();
  std::vector<Vec3> proj(n);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 256),
                    [&](const tbb::blocked_range<std::size_t>& r) {
                      for (std::size_t i = r.begin(); i != r.end(); ++i)
                        proj[i] = camera.project(spec.world(points.points[i]));
                    });
  const auto px = [&](double u, double v) {
    const auto [x, y] = frame.to_pixel(u, v);
    return P2{x, y};
  };

  std::vector<P2> vis_px;
  std::map<ObjectId, std::vector<P2>> vis_px_by;
  std::vector<std::uint8_t> covered(frame.size(), 0);
  for (std::size_t i = 0; i < n; ++i) {
    m.exact_visible += exact[i] != 0;
    if (discrete[i].state != PointState::Visible) continue;
    ++m.visible;
    const Vec3& p = proj[i];
    vis_px.push_back(px(p.x(), p.y()));
    vis_px_by[points.objects[i]].push_back(vis_px.back());
    const auto pix = frame.pixel_of(p.x(), p.y());
    if (!pix) {
      ++m.outline;
      continue;
    }
    const std::size_t k = frame.index(pix->first, pix->second);
    if (image.is_background(k)) {
      ++m.outline;
      continue;
    }
    if (std::abs(image.depth[k] - p.z()) <= m.tau_depth) covered[k] = 1;
  }
  // gaps_within_tau: stamp a disc of radius τ around each visible point's projection.
  std::vector<std::uint8_t> near(frame.size(), 0);
  const double tau = options.tau_image_px;
  for (std::size_t i = 0; i < n; ++i) {
    if (discrete[i].state != PointState::Visible) continue;
    const P2 q = px(proj[i].x(), proj[i].y());
    const int x0 = std::max(0, static_cast<int>(std::floor(q[0] - tau - 0.5)));
    const int x1 = std::min(frame.width - 1, static_cast<int>(std::ceil(q[0] + tau)));
    const int y0 = std::max(0, static_cast<int>(std::floor(q[1] - tau - 0.5)));
    const int y1 = std::min(frame.height - 1, static_cast<int>(std::ceil(q[1] + tau)));
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) {
        const double dx = x + 0.5 - q[0], dy = y + 0.5 - q[1];
        const std::size_t k = frame.index(x, y);
        if (dx * dx + dy * dy <= tau * tau && !image.is_background(k) &&
            std::abs(image.depth[k] - proj[i].z()) <= m.tau_depth)
          near[k] = 1;
      }
  }
  for (std::size_t k = 0; k < frame.size(); ++k)
    if (!image.is_background(k)) {
      ++m.foreground_pixels;
      m.gaps += !covered[k];
      m.gaps_within_tau += !near[k];
    }

  const Buckets all(vis_px);
  std::map<ObjectId, Buckets> by;
  for (auto& [id, pts] : vis_px_by) by.emplace(id, Buckets(std::move(pts)));

  progress.advance();
  // Intrusions: one exact ray per visible point.
  for (const IntrusionKind k : classify_intrusions(spec, points, discrete, solids, camera, options))
    switch (k) {
      case IntrusionKind::CrossObject:
        ++m.intrusions_cross_object;
        break;
      case IntrusionKind::HiddenSheet:
        ++m.intrusions_hidden_sheet;
        break;
      case IntrusionKind::DepthBand:
        ++m.depth_band_exceedances;
        break;
      case IntrusionKind::None:
        break;
    }
  m.intrusions = m.intrusions_cross_object + m.intrusions_hidden_sheet;
  progress.advance();

  // uncovered_fn
  for (std::size_t i = 0; i < n; ++i)
    if (exact[i] != 0 && discrete[i].state != PointState::Visible &&
        !(all.nearest(px(proj[i].x(), proj[i].y())) <= options.tau_image_px))
      ++m.uncovered_fn;

  // coverage: foreground pixel centres of the coverage image.
  std::vector<std::size_t> samples;
  for (std::size_t k = 0; k < cover.frame.size(); ++k)
    if (!cover.is_background(k)) samples.push_back(k);
  std::vector<double> d_any(samples.size()), d_obj(samples.size());
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, samples.size(), 256),
                    [&](const tbb::blocked_range<std::size_t>& r) {
                      for (std::size_t s = r.begin(); s != r.end(); ++s) {
                        const std::size_t k = samples[s];
                        const int x = static_cast<int>(k % cover.frame.width);
                        const int y = static_cast<int>(k / cover.frame.width);
                        const auto [u, v] = cover.frame.centre(x, y);
                        const P2 q = px(u, v);
                        d_any[s] = all.nearest(q);
                        const auto it = by.find(cover.object[k]);
                        d_obj[s] = it == by.end() ? kInf : it->second.nearest(q);
                      }
                    });
  m.coverage = stats(std::move(d_any));
  m.coverage_same_object = stats(std::move(d_obj));
  progress.advance();
  return m;
}

std::string Metrics::to_lines() const {
  std::string s;
  for (const Entry& e : entries(*this)) s += e.name + " " + e.text() + "\n";
  return s;
}

std::string Metrics::to_json() const {
  nlohmann::ordered_json j = nlohmann::ordered_json::object();
  for (const Entry& e : entries(*this)) {
    nlohmann::ordered_json* at = &j;  // nested at the dots
    std::size_t b = 0;
    for (std::size_t d; (d = e.name.find('.', b)) != std::string::npos; b = d + 1)
      at = &(*at)[e.name.substr(b, d - b)];
    (*at)[e.name.substr(b)] = e.json();
  }
  return j.dump();
}

}  // namespace vox
