// SPDX-License-Identifier: GPL-3.0-or-later
// Normal estimators (DESIGN.md, Normals): surface points, estimator specs, the discrete
// estimators tw / zh / pca / cd, and angular error. `true` normals live in true_normals.cpp
// (the only CGAL translation unit of this module).
#include <Eigen/Eigenvalues>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "tw_window.hpp"
#include "vox/core/error.hpp"
#include "vox/core/progress.hpp"
#include "vox/normals/normals.hpp"

namespace vox {

// ---------------------------------------------------------------------------------------------
// NormalSpec text forms

namespace {

constexpr int kMaxRadius = 16;  // keeps the fixed-point window sums far from int64 overflow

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

std::string NormalSpec::name() const {
  switch (kind) {
    case Kind::True:
      return phong ? "true:phong" : "true";
    case Kind::ThurmerWuthrich:
      if (is_zh(*this)) return "zh";
      return "tw:r=" + std::to_string(radius) + ",win=" + window_name(window) +
             ",w=" + weight_name(weight);
    case Kind::Pca:
      return "pca:r=" + std::to_string(radius);
    case Kind::CentralDifference:
      return "cd:r=" + std::to_string(radius);
  }
  return "?";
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
    allowed = {"r", "win", "w"};
  } else if (head == "pca") {
    s.kind = Kind::Pca;
    allowed = {"r"};
  } else if (head == "cd") {
    s.kind = Kind::CentralDifference;
    s.radius = 1;
    allowed = {"r"};
  } else {
    return fail("unknown estimator '" + head + "' (expected true, true:phong, zh, tw, pca or cd)");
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
    if (key == "r") {
      std::size_t used = 0;
      int r = 0;
      try {
        r = std::stoi(value, &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (used == 0 || used != value.size() || r < 1 || r > kMaxRadius)
        return fail("bad radius 'r=" + value + "' (an integer 1.." + std::to_string(kMaxRadius) +
                    ")");
      s.radius = r;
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
  return s;
}

// ---------------------------------------------------------------------------------------------
// Window kernels

namespace {

using detail::Fixed3;
using detail::in_window;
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

/// tw: value(q) = w(|q−p|)·(q−p)/|q−p| over the window minus p.
EmptySumKernel tw_kernel(const GridSpec& grid, const NormalSpec& s) {
  std::vector<Term> terms;
  for (const detail::TwTerm& t : detail::tw_window_terms(s))
    terms.push_back({t.offset, 0, t.value});
  return EmptySumKernel(grid, s.radius, std::move(terms));
}

/// cd: grad_a χ_σ(p) = Σ_u χ(p+u)·(g(u+e_a) − g(u−e_a)) over object points (g: normalized
/// Gaussian on the cube of radius r), i.e. Σ over empty points of (g(u−e_a) − g(u+e_a)).
EmptySumKernel cd_kernel(const GridSpec& grid, const NormalSpec& s) {
  const int r = s.radius;
  const double sigma = r / 2.0;
  double total = 0;
  for (int k = -r; k <= r; ++k)
    for (int j = -r; j <= r; ++j)
      for (int i = -r; i <= r; ++i)
        total += std::exp(-(i * i + j * j + k * k) / (2 * sigma * sigma));
  auto g = [&](int i, int j, int k) {
    if (std::abs(i) > r || std::abs(j) > r || std::abs(k) > r) return 0.0;
    return std::exp(-(i * i + j * j + k * k) / (2 * sigma * sigma)) / total;
  };
  std::vector<Term> terms;
  const int R = r + 1;
  for (int k = -R; k <= R; ++k)
    for (int j = -R; j <= R; ++j)
      for (int i = -R; i <= R; ++i) {
        const Fixed3 v{to_fixed(g(i - 1, j, k) - g(i + 1, j, k)),
                       to_fixed(g(i, j - 1, k) - g(i, j + 1, k)),
                       to_fixed(g(i, j, k - 1) - g(i, j, k + 1))};
        if (v != Fixed3{0, 0, 0}) terms.push_back({Coord{i, j, k}, 0, v});
      }
  return EmptySumKernel(grid, R, std::move(terms));
}

Vec3 to_vec(const Fixed3& f) {
  return Vec3(static_cast<double>(f[0]), static_cast<double>(f[1]), static_cast<double>(f[2]));
}
bool is_zero(const Fixed3& f) {
  return f[0] == 0 && f[1] == 0 && f[2] == 0;
}

/// Documented fallback for a zero estimator sum (see normals.hpp).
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

/// PCA moments of the object points of p's object in the ball of radius r (p included).
class PcaKernel {
 public:
  PcaKernel(const GridSpec& grid, int r) : m_grid(grid), m_r(r) {
    for (int k = -r; k <= r; ++k)
      for (int j = -r; j <= r; ++j)
        for (int i = -r; i <= r; ++i)
          if (i * i + j * j + k * k <= r * r) {
            m_offsets.push_back({i, j, k});
            m_deltas.push_back(static_cast<std::ptrdiff_t>(i) +
                               static_cast<std::ptrdiff_t>(grid.dims[0]) *
                                   (j + static_cast<std::ptrdiff_t>(grid.dims[1]) * k));
          }
  }

  /// n·Σ(q−p)(q−p)ᵀ − Σ(q−p)·Σ(q−p)ᵀ = n²·covariance, exact (integers).
  Eigen::Matrix3d scatter(const IdGrid& ids, Coord p, ObjectId obj) const {
    std::int64_t n = 0;
    std::array<std::int64_t, 3> s1{0, 0, 0};
    std::array<std::int64_t, 6> s2{0, 0, 0, 0, 0, 0};  // xx yy zz xy xz yz
    auto add = [&](const Coord& o) {
      ++n;
      s1[0] += o.i;
      s1[1] += o.j;
      s1[2] += o.k;
      s2[0] += o.i * o.i;
      s2[1] += o.j * o.j;
      s2[2] += o.k * o.k;
      s2[3] += o.i * o.j;
      s2[4] += o.i * o.k;
      s2[5] += o.j * o.k;
    };
    const bool interior = p.i >= m_r && p.j >= m_r && p.k >= m_r && p.i + m_r < m_grid.dims[0] &&
                          p.j + m_r < m_grid.dims[1] && p.k + m_r < m_grid.dims[2];
    if (interior) {
      const ObjectId* base = ids.data().data() + m_grid.linear(p);
      for (std::size_t t = 0; t < m_offsets.size(); ++t)
        if (base[m_deltas[t]] == obj) add(m_offsets[t]);
    } else {
      for (const Coord& o : m_offsets)
        if (ids.get(p + o, ObjectId{0}) == obj) add(o);
    }
    auto m = [&](int a, int b, int ab) { return static_cast<double>(n * s2[ab] - s1[a] * s1[b]); };
    Eigen::Matrix3d M;
    M << m(0, 0, 0), m(0, 1, 3), m(0, 2, 4),  //
        m(1, 0, 3), m(1, 1, 1), m(1, 2, 5),   //
        m(2, 0, 4), m(2, 1, 5), m(2, 2, 2);
    return M;
  }

 private:
  GridSpec m_grid;
  int m_r;
  std::vector<Coord> m_offsets;
  std::vector<std::ptrdiff_t> m_deltas;
};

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
  if (spec.radius < 1 || spec.radius > kMaxRadius)
    throw InvalidInput(std::string(who) + ": radius " + std::to_string(spec.radius) +
                       " is outside 1.." + std::to_string(kMaxRadius));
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
  if (spec.radius < 1 || spec.radius > kMaxRadius)
    throw InvalidInput("estimate_normals '" + spec.name() + "': radius outside 1.." +
                       std::to_string(kMaxRadius));

  const GridSpec& grid = scene.spec();
  const IdGrid& ids = scene.scene.ids;
  std::vector<Vec3> out(points.size());
  std::vector<std::uint8_t> fell_back(points.size(), 0);

  auto run = [&](auto&& per_point) {
    ProgressScope progress("normals", points.size());
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, points.size(), 256),
                      [&](const tbb::blocked_range<std::size_t>& r) {
                        for (std::size_t n = r.begin(); n != r.end(); ++n) per_point(n);
                        progress.advance(r.size());
                      });
  };

  if (spec.kind == NormalSpec::Kind::ThurmerWuthrich ||
      spec.kind == NormalSpec::Kind::CentralDifference) {
    const EmptySumKernel kernel = spec.kind == NormalSpec::Kind::ThurmerWuthrich
                                      ? tw_kernel(grid, spec)
                                      : cd_kernel(grid, spec);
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
    const PcaKernel pca(grid, spec.radius);
    const NormalSpec orient{.kind = NormalSpec::Kind::ThurmerWuthrich,
                            .radius = spec.radius,
                            .window = NormalSpec::Window::Ball,
                            .weight = NormalSpec::Weight::One};
    const EmptySumKernel tw = tw_kernel(grid, orient);
    run([&](std::size_t n) {
      const Coord p = points.points[n];
      const ObjectId obj = points.objects[n];
      const Fixed3 t = tw.sum(ids, p, obj);
      const Vec3 tw_dir = is_zero(t) ? fallback_direction(ids, p, obj) : to_vec(t).normalized();
      const Eigen::Matrix3d M = pca.scatter(ids, p, obj);
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(M);
      const Eigen::Vector3d lambda = eig.eigenvalues();  // ascending
      const double tol = 1e-12 * std::max(1.0, lambda.cwiseAbs().sum());
      if (eig.info() != Eigen::Success || lambda[1] - lambda[0] <= tol) {
        // The smallest eigenvalue is not simple: the plane is undetermined; use tw.
        out[n] = tw_dir;
        fell_back[n] = 1;
        return;
      }
      Vec3 e = eig.eigenvectors().col(0).normalized();
      const double dot = e.dot(tw_dir);
      if (dot < 0) e = -e;
      if (dot == 0 || is_zero(t)) fell_back[n] = 1;
      out[n] = e;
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
  return to_vec(tw_kernel(scene.spec(), spec).sum(scene.scene.ids, p, obj)) / kFixedScale;
}

Vec3 tw_object_sum(const ClassifiedScene& scene, Coord p, const NormalSpec& spec) {
  require_tw(spec, "tw_object_sum");
  const ObjectId obj = object_at(scene, p, "tw_object_sum");
  const IdGrid& ids = scene.scene.ids;
  const int r = spec.radius;
  Vec3 s = Vec3::Zero();
  for (int k = -r; k <= r; ++k)
    for (int j = -r; j <= r; ++j)
      for (int i = -r; i <= r; ++i) {
        const int d2 = i * i + j * j + k * k;
        if (d2 == 0) continue;
        if (spec.window == NormalSpec::Window::Ball && d2 > r * r) continue;
        const Coord q = p + Coord{i, j, k};
        if (ids.get(q, ObjectId{0}) != obj) continue;
        const double d = std::sqrt(static_cast<double>(d2));
        s -= tw_weight(spec, d) * Vec3(i, j, k) / d;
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
