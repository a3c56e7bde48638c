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
#include <string>
#include <vector>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "vox/core/error.hpp"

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

/// Flat (name, value) list in output order; JSON nesting follows the dots in the names.
std::vector<std::pair<std::string, std::string>> entries(const Metrics& m) {
  std::vector<std::pair<std::string, std::string>> e;
  const auto conf = [&](const std::string& pre, const Confusion& c) {
    e.emplace_back(pre + "tp", num(c.tp));
    e.emplace_back(pre + "fp", num(c.fp));
    e.emplace_back(pre + "fn", num(c.fn));
    e.emplace_back(pre + "tn", num(c.tn));
    e.emplace_back(pre + "precision", num(c.precision()));
    e.emplace_back(pre + "recall", num(c.recall()));
  };
  const auto dist = [&](const std::string& pre, const DistanceStats& s) {
    e.emplace_back(pre + "samples", num(s.samples));
    e.emplace_back(pre + "median", num(s.median));
    e.emplace_back(pre + "p99", num(s.p99));
    e.emplace_back(pre + "max", num(s.max));
    e.emplace_back(pre + "beyond_0_5", num(s.beyond_0_5));
    e.emplace_back(pre + "beyond_0_75", num(s.beyond_0_75));
    e.emplace_back(pre + "beyond_1", num(s.beyond_1));
  };
  e.emplace_back("tau_image_px", num(m.options.tau_image_px));
  e.emplace_back("tau_depth_voxels", num(m.options.tau_depth_voxels));
  e.emplace_back("pixel", num(m.pixel));
  e.emplace_back("visible", num(m.visible));
  e.emplace_back("exact_visible", num(m.exact_visible));
  conf("", m.confusion.total);
  for (std::size_t i = 0; i < m.confusion.objects.size(); ++i)
    conf("objects." + std::to_string(m.confusion.objects[i]) + ".", m.confusion.per_object[i]);
  e.emplace_back("uncovered_fn", num(m.uncovered_fn));
  e.emplace_back("intrusions", num(m.intrusions));
  e.emplace_back("intrusions_other_object", num(m.intrusions_other_object));
  e.emplace_back("foreground_pixels", num(m.foreground_pixels));
  e.emplace_back("gaps", num(m.gaps));
  e.emplace_back("gaps_within_tau", num(m.gaps_within_tau));
  e.emplace_back("outline", num(m.outline));
  dist("coverage.", m.coverage);
  dist("coverage_same_object.", m.coverage_same_object);
  return e;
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

Metrics compute_metrics(const ClassifiedScene& scene, const SurfacePoints& points,
                        const std::vector<PointVisibility>& discrete,
                        const std::vector<std::uint8_t>& exact, const DepthImage& image,
                        const Camera& camera, const MetricsOptions& options,
                        const DepthImage* coverage_image) {
  if (!(options.tau_image_px >= 0) || !(options.tau_depth_voxels >= 0) ||
      !std::isfinite(options.tau_image_px) || !std::isfinite(options.tau_depth_voxels))
    throw InvalidInput("metrics: tolerances must be finite and >= 0 (tau_image_px " +
                       std::to_string(options.tau_image_px) + ", tau_depth_voxels " +
                       std::to_string(options.tau_depth_voxels) + ")");
  const auto check_image = [](const DepthImage& img, const char* what) {
    if (img.depth.size() != img.frame.size() || img.object.size() != img.frame.size() ||
        !(img.frame.pixel > 0))
      throw InvalidInput(std::string("metrics: ") + what + " is inconsistent with its frame");
  };
  check_image(image, "depth image");
  const DepthImage& cover = coverage_image ? *coverage_image : image;
  check_image(cover, "coverage image");

  Metrics m;
  m.options = options;
  m.confusion = confusion(points, discrete, exact);
  const ImageFrame& frame = image.frame;
  m.pixel = frame.pixel;
  m.tau_depth = options.tau_depth_voxels * scene.spec().h;

  // Projections of all points, in pixel coordinates of the main frame.
  const std::size_t n = points.size();
  std::vector<Vec3> proj(n);
  const GridSpec& spec = scene.spec();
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
    const double D = image.depth[k];
    if (D < p.z() - m.tau_depth) {
      ++m.intrusions;
      m.intrusions_other_object += image.object[k] != points.objects[i];
    }
    if (std::abs(D - p.z()) <= m.tau_depth) covered[k] = 1;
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
  return m;
}

std::string Metrics::to_lines() const {
  std::string s;
  for (const auto& [name, value] : entries(*this)) s += name + " " + value + "\n";
  return s;
}

std::string Metrics::to_json() const {
  // Nest by the dots of the names; entries sharing a prefix are consecutive.
  std::string s = "{";
  std::vector<std::string> open;  // current object path
  bool first = true;
  for (const auto& [name, value] : entries(*this)) {
    std::vector<std::string> parts;
    std::size_t b = 0;
    for (std::size_t e; (e = name.find('.', b)) != std::string::npos; b = e + 1)
      parts.push_back(name.substr(b, e - b));
    const std::string leaf = name.substr(b);
    std::size_t common = 0;
    while (common < open.size() && common < parts.size() && open[common] == parts[common]) ++common;
    while (open.size() > common) {
      s += "}";
      open.pop_back();
      first = false;
    }
    for (std::size_t i = common; i < parts.size(); ++i) {
      s += (first ? "\"" : ",\"") + parts[i] + "\":{";
      open.push_back(parts[i]);
      first = true;
    }
    s += (first ? "\"" : ",\"") + leaf + "\":" + value;
    first = false;
  }
  while (!open.empty()) s += "}", open.pop_back();
  return s + "}";
}

}  // namespace vox
