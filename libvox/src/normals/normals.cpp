// SPDX-License-Identifier: GPL-3.0-or-later
// Normal estimators (DESIGN.md, Normals): surface points, estimator specs, the discrete
// estimators tw / zh / pca / cd, and angular error. `true` normals live in true_normals.cpp
// (the only CGAL translation unit of this module).
#include <Eigen/Eigenvalues>

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <numeric>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "pca_runs.hpp"
#include "tw_window.hpp"
#include "vcm.hpp"
#include "vox/core/error.hpp"
#include "vox/core/progress.hpp"
#include "vox/normals/normals.hpp"

namespace vox {

// ---------------------------------------------------------------------------------------------
// NormalSpec text forms

namespace {

const char* window_name(NormalSpec::Window w) {
  return w == NormalSpec::Window::Ball ? "ball" : "cube";
}

const char* weight_name(NormalSpec::Weight w) {
  switch (w) {
    case NormalSpec::Weight::One:
      return "one";
    case NormalSpec::Weight::InverseDistance:
      return "inv";
    case NormalSpec::Weight::Hat:
      return "hat";
    case NormalSpec::Weight::Gauss:
      return "gauss";
  }
  return "?";
}

bool is_zh(const NormalSpec& s) {
  return s.kind == NormalSpec::Kind::ThurmerWuthrich && s.radius == 1 &&
         s.window == NormalSpec::Window::Cube && s.weight == NormalSpec::Weight::One;
}

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t");
  if (b == std::string::npos) return {};
  const auto e = s.find_last_not_of(" \t");
  return s.substr(b, e - b + 1);
}

}  // namespace

namespace {

/// Shortest round-trip decimal form of x.
std::string shortest(double x) {
  char buf[64];
  const auto res = std::to_chars(buf, buf + sizeof buf, x);
  return std::string(buf, res.ptr);
}

/// Parses a whole decimal (from_chars: no sign prefix '+', no spaces).
bool parse_decimal(const std::string& v, double& out) {
  if (v.empty()) return false;
  const auto res = std::from_chars(v.data(), v.data() + v.size(), out);
  return res.ec == std::errc() && res.ptr == v.data() + v.size() && std::isfinite(out);
}

bool parse_int(const std::string& v, int& out) {
  if (v.empty()) return false;
  const auto res = std::from_chars(v.data(), v.data() + v.size(), out);
  return res.ec == std::errc() && res.ptr == v.data() + v.size();
}

/// ",k=K,a=A" of a world rule.
std::string rule_text(const NormalSpec& s) {
  std::string t = "k=" + shortest(s.k);
  t += ",a=";
  if (s.alpha_den > 0) {
    t += std::to_string(s.alpha_num);
    t += '/';
    t += std::to_string(s.alpha_den);
  } else {
    t += shortest(s.alpha);
  }
  return t;
}

std::string radius_text(const NormalSpec& s) {
  return s.world_rule() ? rule_text(s) : "r=" + std::to_string(s.radius);
}

}  // namespace

std::string NormalSpec::name() const {
  switch (kind) {
    case Kind::True:
      return phong ? "true:phong" : "true";
    case Kind::ThurmerWuthrich: {
      if (is_zh(*this)) return "zh";
      std::string t = "tw:" + radius_text(*this);
      t += ",win=";
      t += window_name(window);
      t += ",w=";
      t += weight_name(weight);
      return t;
    }
    case Kind::Pca:
      return "pca:" + radius_text(*this);
    case Kind::CentralDifference:
      return "cd:" + radius_text(*this);
    case Kind::Vcm: {
      if (world_rule()) return "vcm:" + rule_text(*this);
      std::string t = "vcm:R=" + std::to_string(offset_radius);
      t += ",r=";
      t += std::to_string(radius);
      return t;
    }
  }
  return "?";
}

double NormalSpec::radius_voxels(double h) const {
  if (!world_rule()) {
    if (radius < 1 || radius > kMaxFixedRadius)
      throw InvalidInput("estimate_normals '" + name() + "': radius outside 1.." +
                         std::to_string(kMaxFixedRadius));
    return static_cast<double>(radius);
  }
  if (!(h > 0) || !std::isfinite(h)) {
    std::string m = "normal estimator '" + name() + "': voxel size h = ";
    m += shortest(h);
    m += " is not positive and finite";
    throw InvalidInput(m);
  }
  const double a = alpha_den > 0 ? static_cast<double>(alpha_num) / alpha_den : alpha;
  const double r = k * std::pow(h, a - 1.0);
  if (!(r <= kMaxResolvedRadius)) {
    char rs[32];
    std::snprintf(rs, sizeof rs, "%.6g", r);
    std::string m = "normal estimator '" + name() + "': radius resolves to ";
    m += rs;
    m += " voxels at h = ";
    m += shortest(h);
    m += ", above the cap of ";
    m += shortest(kMaxResolvedRadius);
    m += " voxels (use a smaller k or a coarser grid)";
    throw InvalidInput(m);
  }
  return std::max(1.0, r);
}

double NormalSpec::offset_radius_voxels(double h) const {
  if (!world_rule()) return static_cast<double>(offset_radius);
  return 2.0 * radius_voxels(h);
}

NormalSpec NormalSpec::parse(const std::string& text) {
  const std::string t = trim(text);
  auto fail = [&](const std::string& what) -> NormalSpec {
    throw InvalidInput("normal estimator '" + text + "': " + what);
  };
  const auto colon = t.find(':');
  const std::string head = trim(t.substr(0, colon));
  const std::string tail = colon == std::string::npos ? std::string() : t.substr(colon + 1);

  NormalSpec s;
  std::set<std::string> allowed;
  if (head == "true") {
    s.kind = Kind::True;
    if (colon != std::string::npos) {
      if (trim(tail) != "phong")
        return fail("'true' takes no parameters, only ':phong' (true:phong); got '" + tail + "'");
      s.phong = true;
      return s;
    }
  } else if (head == "zh") {
    s.kind = Kind::ThurmerWuthrich;
    s.radius = 1;
    s.window = Window::Cube;
    s.weight = Weight::One;
  } else if (head == "tw") {
    s.kind = Kind::ThurmerWuthrich;
    allowed = {"r", "k", "a", "win", "w"};
  } else if (head == "pca") {
    s.kind = Kind::Pca;
    allowed = {"r", "k", "a"};
  } else if (head == "cd") {
    s.kind = Kind::CentralDifference;
    s.radius = 1;
    allowed = {"r", "k", "a"};
  } else if (head == "vcm") {
    s.kind = Kind::Vcm;
    s.radius = 3;
    s.offset_radius = 5;
    allowed = {"R", "r", "k", "a"};
  } else {
    return fail("unknown estimator '" + head +
                "' (expected true, true:phong, zh, tw, pca, cd or vcm)");
  }
  if (colon != std::string::npos && allowed.empty())
    return fail("'" + head + "' takes no parameters, got '" + tail + "'");

  std::set<std::string> seen;
  std::stringstream ss(tail);
  std::string item;
  while (colon != std::string::npos && std::getline(ss, item, ',')) {
    item = trim(item);
    const auto eq = item.find('=');
    if (eq == std::string::npos)
      return fail("parameter '" + item + "' is not of the form key=value");
    const std::string key = trim(item.substr(0, eq)), value = trim(item.substr(eq + 1));
    if (!allowed.count(key)) {
      std::string list;
      for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
      return fail("unknown parameter '" + key + "' for '" + head + "' (expected " + list + ")");
    }
    if (!seen.insert(key).second) return fail("parameter '" + key + "' given twice");
    if (key == "r" || key == "R") {
      std::size_t used = 0;
      int r = 0;
      try {
        r = std::stoi(value, &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (used == 0 || used != value.size() || r < 1 || r > NormalSpec::kMaxFixedRadius)
        return fail("bad radius '" + key + "=" + value + "' (an integer 1.." +
                    std::to_string(NormalSpec::kMaxFixedRadius) + ")");
      (key == "r" ? s.radius : s.offset_radius) = r;
    } else if (key == "k") {
      double k = 0;
      if (!parse_decimal(value, k) || !(k > 0))
        return fail("bad rule factor 'k=" + value + "' (a decimal > 0)");
      s.k = k;
    } else if (key == "a") {
      const auto slash = value.find('/');
      if (slash != std::string::npos) {
        int p = 0, q = 0;
        if (!parse_int(trim(value.substr(0, slash)), p) ||
            !parse_int(trim(value.substr(slash + 1)), q) || q <= 0 || p <= 0 || p >= q)
          return fail("bad rule exponent 'a=" + value +
                      "' (a fraction p/q with integers 0 < p < q, or a decimal in (0, 1))");
        const int g = std::gcd(p, q);
        s.alpha_num = p / g;
        s.alpha_den = q / g;
        s.alpha = static_cast<double>(s.alpha_num) / s.alpha_den;
      } else {
        double a = 0;
        if (!parse_decimal(value, a) || !(a > 0) || !(a < 1))
          return fail("bad rule exponent 'a=" + value +
                      "' (a decimal in (0, 1), or a fraction p/q with 0 < p < q)");
        s.alpha = a;
        s.alpha_num = 0;
        s.alpha_den = 0;
      }
    } else if (key == "win") {
      if (value == "cube")
        s.window = Window::Cube;
      else if (value == "ball")
        s.window = Window::Ball;
      else
        return fail("bad window 'win=" + value + "' (cube or ball)");
    } else if (key == "w") {
      if (value == "one")
        s.weight = Weight::One;
      else if (value == "inv")
        s.weight = Weight::InverseDistance;
      else if (value == "hat")
        s.weight = Weight::Hat;
      else if (value == "gauss")
        s.weight = Weight::Gauss;
      else
        return fail("bad weight 'w=" + value + "' (one, inv, hat or gauss)");
    }
  }
  if (seen.count("k") && (seen.count("r") || seen.count("R")))
    return fail("'k' (a world-unit radius rule) and '" + std::string(seen.count("r") ? "r" : "R") +
                "' (a fixed radius) are mutually exclusive");
  if (seen.count("a") && !seen.count("k"))
    return fail("'a' (the rule exponent) needs 'k' (r = k·h^a)");
  return s;
}

// ---------------------------------------------------------------------------------------------
// Window kernels

namespace detail {

// Declared in vcm.hpp (shared with the VCM estimator).
Vec3 fallback_direction(const IdGrid& ids, Coord p, ObjectId obj) {
  static constexpr std::array<Coord, 6> kOrder = {
      {{0, 0, 1}, {0, 0, -1}, {0, 1, 0}, {0, -1, 0}, {1, 0, 0}, {-1, 0, 0}}};
  Vec3 s = Vec3::Zero();
  const Coord* first = nullptr;
  for (const Coord& o : kOrder)
    if (ids.get(p + o, ObjectId{0}) != obj) {
      s += o.vec();
      if (!first) first = &o;
    }
  if (s != Vec3::Zero()) return s.normalized();
  if (first) return first->vec();
  return Vec3(0, 0, 1);
}

}  // namespace detail

using detail::fallback_direction;

namespace {

using detail::Fixed3;
using detail::kFixedScale;
using detail::to_fixed;
using detail::tw_weight;

/// One window term: offset, its linear-index delta, and the fixed-point vector added when the
/// offset's voxel is empty for p's object.
struct Term {
  Coord offset;
  std::ptrdiff_t delta = 0;
  Fixed3 value{};
};

/// Σ over the window of (value if q is empty for p's object), exact in int64.
class EmptySumKernel {
 public:
  EmptySumKernel(const GridSpec& grid, int reach, std::vector<Term> terms)
      : m_grid(grid), m_reach(reach), m_terms(std::move(terms)) {
    for (auto& t : m_terms)
      t.delta = static_cast<std::ptrdiff_t>(t.offset.i) +
                static_cast<std::ptrdiff_t>(grid.dims[0]) *
                    (t.offset.j + static_cast<std::ptrdiff_t>(grid.dims[1]) * t.offset.k);
  }

  Fixed3 sum(const IdGrid& ids, Coord p, ObjectId obj) const {
    Fixed3 acc{0, 0, 0};
    const bool interior = p.i >= m_reach && p.j >= m_reach && p.k >= m_reach &&
                          p.i + m_reach < m_grid.dims[0] && p.j + m_reach < m_grid.dims[1] &&
                          p.k + m_reach < m_grid.dims[2];
    if (interior) {
      const ObjectId* base = ids.data().data() + m_grid.linear(p);
      for (const Term& t : m_terms)
        if (base[t.delta] != obj) add(acc, t.value);
    } else {
      for (const Term& t : m_terms)
        if (ids.get(p + t.offset, ObjectId{0}) != obj) add(acc, t.value);
    }
    return acc;
  }

 private:
  static void add(Fixed3& a, const Fixed3& b) {
    a[0] += b[0];
    a[1] += b[1];
    a[2] += b[2];
  }
  GridSpec m_grid;
  int m_reach;
  std::vector<Term> m_terms;
};

/// tw: value(q) = w(|q−p|)·(q−p)/|q−p| over the window (resolved radius r) minus p.
EmptySumKernel tw_kernel(const GridSpec& grid, const NormalSpec& s, double r) {
  std::vector<Term> terms;
  for (const detail::TwTerm& t : detail::tw_window_terms(s, r))
    terms.push_back({t.offset, 0, t.value});
  return EmptySumKernel(grid, detail::window_reach(r), std::move(terms));
}

/// cd (resolved radius r): detail::cd_window_terms.
EmptySumKernel cd_kernel(const GridSpec& grid, double r) {
  std::vector<Term> terms;
  for (const detail::TwTerm& t : detail::cd_window_terms(r))
    terms.push_back({t.offset, 0, t.value});
  return EmptySumKernel(grid, detail::window_reach(r) + 1, std::move(terms));
}

Vec3 to_vec(const Fixed3& f) {
  return Vec3(static_cast<double>(f[0]), static_cast<double>(f[1]), static_cast<double>(f[2]));
}
bool is_zero(const Fixed3& f) {
  return f[0] == 0 && f[1] == 0 && f[2] == 0;
}

/// The runs of every object with a point in `points`, over its points' bounding box padded by
/// ⌈r⌉ (clipped to the grid): every voxel a ball around one of its points can reach.
std::vector<detail::ObjectRuns> dense_object_runs(const IdGrid& ids, const SurfacePoints& points,
                                                  double r) {
  const GridSpec& g = ids.spec();
  const int pad = static_cast<int>(std::ceil(r));
  std::vector<Coord> lo(65536, Coord{INT32_MAX, INT32_MAX, INT32_MAX});
  std::vector<Coord> hi(65536, Coord{INT32_MIN, INT32_MIN, INT32_MIN});
  for (std::size_t n = 0; n < points.size(); ++n) {
    const Coord c = points.points[n];
    Coord& l = lo[points.objects[n]];
    Coord& h = hi[points.objects[n]];
    l = {std::min(l.i, c.i), std::min(l.j, c.j), std::min(l.k, c.k)};
    h = {std::max(h.i, c.i), std::max(h.j, c.j), std::max(h.k, c.k)};
  }
  std::vector<detail::ObjectRuns> runs(65536);
  std::vector<int> present;
  for (int id = 1; id < 65536; ++id)
    if (lo[id].i != INT32_MAX) present.push_back(id);
  tbb::parallel_for(std::size_t{0}, present.size(), [&](std::size_t n) {
    const int id = present[n];
    const Coord l{std::max(0, lo[id].i - pad), std::max(0, lo[id].j - pad),
                  std::max(0, lo[id].k - pad)};
    const Coord h{std::min(g.dims[0] - 1, hi[id].i + pad), std::min(g.dims[1] - 1, hi[id].j + pad),
                  std::min(g.dims[2] - 1, hi[id].k + pad)};
    runs[id] = detail::object_runs(ids, static_cast<ObjectId>(id), l, h);
  });
  return runs;
}

using detail::pca_centroid_oriented;
using detail::pca_tw_oriented;
using detail::PcaChoice;

/// vcm: detail::vcm_normals (libvox/src/normals/vcm.cpp) with R and r resolved for h.
std::vector<Vec3> vcm_dispatch(const ClassifiedScene& scene, const SurfacePoints& points,
                               const NormalSpec& spec, const GridSpec& grid, NormalStats* stats) {
  return detail::vcm_normals(scene, points, spec.offset_radius_voxels(grid.h),
                             spec.radius_voxels(grid.h), stats);
}

void check_points(const ClassifiedScene& scene, const SurfacePoints& points) {
  if (points.objects.size() != points.points.size())
    throw InvalidInput("estimate_normals: " + std::to_string(points.points.size()) +
                       " points but " + std::to_string(points.objects.size()) + " object ids");
  const GridSpec& spec = scene.spec();
  for (std::size_t n = 0; n < points.size(); ++n) {
    const Coord c = points.points[n];
    if (!spec.contains(c))
      throw InvalidInput("estimate_normals: point (" + std::to_string(c.i) + "," +
                         std::to_string(c.j) + "," + std::to_string(c.k) + ") is outside the grid");
    if (points.objects[n] == 0)
      throw InvalidInput("estimate_normals: point (" + std::to_string(c.i) + "," +
                         std::to_string(c.j) + "," + std::to_string(c.k) +
                         ") has object id 0 (empty)");
  }
}

ObjectId object_at(const ClassifiedScene& scene, Coord p, const char* who) {
  if (!scene.spec().contains(p) || scene.scene.ids.at(p) == 0)
    throw InvalidInput(std::string(who) + ": (" + std::to_string(p.i) + "," + std::to_string(p.j) +
                       "," + std::to_string(p.k) + ") is not an object voxel");
  return scene.scene.ids.at(p);
}

void require_tw(const NormalSpec& spec, const char* who) {
  if (spec.kind != NormalSpec::Kind::ThurmerWuthrich)
    throw InvalidInput(std::string(who) + ": needs a tw estimator, got '" + spec.name() + "'");
  // The radius range is checked by spec.radius_voxels, which every caller calls next.
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Estimators

std::vector<Vec3> estimate_normals(const ClassifiedScene& scene, const SurfacePoints& points,
                                   const NormalSpec& spec, const SceneGeometry* geometry) {
  return estimate_normals(scene, points, spec, geometry, nullptr);
}

std::vector<Vec3> estimate_normals(const ClassifiedScene& scene, const SurfacePoints& points,
                                   const NormalSpec& spec, const SceneGeometry* geometry,
                                   NormalStats* stats) {
  check_points(scene, points);
  if (stats) *stats = NormalStats{points.size(), 0};
  if (spec.kind == NormalSpec::Kind::True) {
    if (!geometry) {
      if (points.size() == 0) return {};
      throw InvalidInput("normals '" + spec.name() +
                         "' need the source mesh or primitive of object " +
                         std::to_string(points.objects.front()));
    }
    return TrueNormals(*geometry, spec.phong).normals(scene, points);
  }
  const GridSpec& grid = scene.spec();
  const double r = spec.radius_voxels(grid.h);
  if (spec.kind == NormalSpec::Kind::Vcm) return vcm_dispatch(scene, points, spec, grid, stats);

  const IdGrid& ids = scene.scene.ids;
  std::vector<Vec3> out(points.size());
  std::vector<std::uint8_t> fell_back(points.size(), 0);

  auto run = [&](auto&& per_point) {
    ProgressScope progress("normals", points.size());
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, points.size(), 256),
                      [&](const tbb::blocked_range<std::size_t>& range) {
                        for (std::size_t n = range.begin(); n != range.end(); ++n) per_point(n);
                        progress.advance(range.size());
                      });
  };

  if (spec.kind == NormalSpec::Kind::ThurmerWuthrich ||
      spec.kind == NormalSpec::Kind::CentralDifference) {
    const EmptySumKernel kernel = spec.kind == NormalSpec::Kind::ThurmerWuthrich
                                      ? tw_kernel(grid, spec, r)
                                      : cd_kernel(grid, r);
    run([&](std::size_t n) {
      const Coord p = points.points[n];
      const ObjectId obj = points.objects[n];
      const Fixed3 s = kernel.sum(ids, p, obj);
      if (is_zero(s)) {
        out[n] = fallback_direction(ids, p, obj);
        fell_back[n] = 1;
      } else {
        out[n] = to_vec(s).normalized();
      }
    });
  } else if (spec.kind == NormalSpec::Kind::Pca) {
    const std::vector<detail::ObjectRuns> runs = dense_object_runs(ids, points, r);
    const std::vector<std::array<int, 3>> rows = detail::ball_rows(r);
    // Fixed radius: oriented by the tw vector of the ball (w=one), as always. World rule: by
    // the ball's centroid (O(1) from the moments; see normals.hpp).
    const bool tw_orient = !spec.world_rule();
    const NormalSpec orient{.kind = NormalSpec::Kind::ThurmerWuthrich,
                            .radius = spec.radius,
                            .window = NormalSpec::Window::Ball,
                            .weight = NormalSpec::Weight::One};
    const EmptySumKernel tw = tw_kernel(grid, orient, tw_orient ? r : 1.0);
    run([&](std::size_t n) {
      const Coord p = points.points[n];
      const ObjectId obj = points.objects[n];
      const detail::PcaMoments mo = detail::ball_moments(runs[obj], rows, p);
      const PcaChoice c =
          tw_orient ? pca_tw_oriented(mo, tw.sum(ids, p, obj),
                                      [&] { return fallback_direction(ids, p, obj); })
                    : pca_centroid_oriented(mo, [&] { return fallback_direction(ids, p, obj); });
      out[n] = c.normal;
      fell_back[n] = c.fell_back;
    });
  }
  if (stats)
    stats->fallbacks =
        static_cast<std::size_t>(std::count(fell_back.begin(), fell_back.end(), std::uint8_t{1}));
  return out;
}

Vec3 tw_sum(const ClassifiedScene& scene, Coord p, const NormalSpec& spec) {
  require_tw(spec, "tw_sum");
  const ObjectId obj = object_at(scene, p, "tw_sum");
  const double r = spec.radius_voxels(scene.spec().h);
  return to_vec(tw_kernel(scene.spec(), spec, r).sum(scene.scene.ids, p, obj)) / kFixedScale;
}

Vec3 tw_object_sum(const ClassifiedScene& scene, Coord p, const NormalSpec& spec) {
  require_tw(spec, "tw_object_sum");
  const ObjectId obj = object_at(scene, p, "tw_object_sum");
  const IdGrid& ids = scene.scene.ids;
  const double r = spec.radius_voxels(scene.spec().h);
  const int R = detail::window_reach(r);
  Vec3 s = Vec3::Zero();
  for (int k = -R; k <= R; ++k)
    for (int j = -R; j <= R; ++j)
      for (int i = -R; i <= R; ++i) {
        const int d2 = i * i + j * j + k * k;
        if (d2 == 0) continue;
        if (spec.window == NormalSpec::Window::Ball && static_cast<double>(d2) > r * r) continue;
        const Coord q = p + Coord{i, j, k};
        if (ids.get(q, ObjectId{0}) != obj) continue;
        const double d = std::sqrt(static_cast<double>(d2));
        s -= tw_weight(spec, r, d) * Vec3(i, j, k) / d;
      }
  return s;
}

// ---------------------------------------------------------------------------------------------
// Angular error

AngularError angular_error(const std::vector<Vec3>& estimate, const std::vector<Vec3>& truth) {
  if (estimate.size() != truth.size())
    throw InvalidInput("angular_error: " + std::to_string(estimate.size()) + " estimates but " +
                       std::to_string(truth.size()) + " true normals");
  AngularError e;
  e.count = estimate.size();
  if (e.count == 0) return e;
  std::vector<double> deg(e.count);
  for (std::size_t n = 0; n < e.count; ++n) {
    const Vec3& a = estimate[n];
    const Vec3& b = truth[n];
    if (!a.allFinite() || !b.allFinite() || a.squaredNorm() == 0 || b.squaredNorm() == 0)
      throw InvalidInput("angular_error: zero or non-finite vector at index " + std::to_string(n));
    deg[n] = std::atan2(a.cross(b).norm(), a.dot(b)) * (180.0 / M_PI);
  }
  double sum = 0, sum2 = 0;
  for (double d : deg) {
    sum += d;
    sum2 += d * d;
  }
  e.mean = sum / e.count;
  e.rms = std::sqrt(sum2 / e.count);
  std::vector<double> sorted = deg;
  std::sort(sorted.begin(), sorted.end());
  // Nearest rank: the smallest value with at least 95 % of the values ≤ it.
  const std::size_t rank = (95 * e.count + 99) / 100;  // ⌈0.95·count⌉ in integers
  e.p95 = sorted[std::max<std::size_t>(rank, 1) - 1];
  e.max = sorted.back();
  return e;
}

}  // namespace vox
