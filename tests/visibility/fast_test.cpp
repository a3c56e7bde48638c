// SPDX-License-Identifier: GPL-3.0-or-later
// The fast visibility path against the plain reference walk: identical state, blocker and
// steps for every point over random scenes (boxes, balls, polycubes, thin slabs with holes,
// objects on the grid border, grid sizes that are not multiples of the brick size), random
// and degenerate views (axis-aligned and diagonal directions, integer and half-integer
// perspective centres), every ray model, every criterion and 1 or 2 threads.

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <climits>
#include <limits>
#include <random>

#include "ray/ray_walk.hpp"
#include "visibility/accel.hpp"
#include "vox/mesh/primitive.hpp"
#include "vox/normals/normals.hpp"
#include "vox/surface/surface.hpp"
#include "vox/visibility/visibility.hpp"
#include "vox/voxelize/voxelize.hpp"

namespace vox {
namespace {

struct Case {
  ClassifiedScene scene;
  SurfacePoints points;
  std::vector<Vec3> normals;
};

/// Objects painted into a grid in order; a later object keeps only voxels still empty, then
/// the grid is split into 6-components so that every object is 6-connected.
ClassifiedScene random_scene(unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> dim(9, 37);
  const std::array<int, 3> dims{dim(rng), dim(rng), dim(rng)};
  const GridSpec spec{dims, Vec3::Zero(), 1.0};
  Grid3<std::uint8_t> painted(spec, 0);
  auto uni = [&](int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(rng); };
  auto real = [&](double lo, double hi) {
    return std::uniform_real_distribution<double>(lo, hi)(rng);
  };
  const int count = uni(1, 5);
  for (int m = 0; m < count; ++m) {
    const std::uint8_t id = static_cast<std::uint8_t>(m + 1);
    auto put = [&](int i, int j, int k) {
      const Coord c{i, j, k};
      if (spec.contains(c) && painted.at(c) == 0) painted.at(c) = id;
    };
    switch (uni(0, 3)) {
      case 0: {  // box, possibly touching or cut by the grid border
        Coord lo{uni(-2, dims[0] - 2), uni(-2, dims[1] - 2), uni(-2, dims[2] - 2)};
        Coord hi{lo.i + uni(0, 12), lo.j + uni(0, 12), lo.k + uni(0, 12)};
        for (int k = lo.k; k <= hi.k; ++k)
          for (int j = lo.j; j <= hi.j; ++j)
            for (int i = lo.i; i <= hi.i; ++i) put(i, j, k);
        break;
      }
      case 1: {  // ball
        const Vec3 c(real(0, dims[0]), real(0, dims[1]), real(0, dims[2]));
        const double r = real(1.5, 9);
        for (int k = 0; k < dims[2]; ++k)
          for (int j = 0; j < dims[1]; ++j)
            for (int i = 0; i < dims[0]; ++i)
              if ((Vec3(i, j, k) - c).squaredNorm() <= r * r) put(i, j, k);
        break;
      }
      case 2: {  // polycube: a random walk of small cubes
        Coord c{uni(0, dims[0] - 1), uni(0, dims[1] - 1), uni(0, dims[2] - 1)};
        const int cubes = uni(3, 25);
        for (int n = 0; n < cubes; ++n) {
          const int s = uni(1, 3);
          for (int k = 0; k < s; ++k)
            for (int j = 0; j < s; ++j)
              for (int i = 0; i < s; ++i) put(c.i + i, c.j + j, c.k + k);
          c[uni(0, 2)] += uni(0, 1) ? s : -s;
        }
        break;
      }
      default: {  // thin slab (1-2 voxels) with holes, along a random axis or a digital plane
        const int thick = uni(1, 2);
        const int axis = uni(0, 3);
        const int off = uni(0, 40);
        for (int k = 0; k < dims[2]; ++k)
          for (int j = 0; j < dims[1]; ++j)
            for (int i = 0; i < dims[0]; ++i) {
              const int v = axis < 3 ? Coord{i, j, k}[axis] * 3 : i + j + k;
              if (v < off || v >= off + (axis < 3 ? 3 * thick : thick)) continue;
              if ((i * 7 + j * 13 + k * 5) % 11 == 0) continue;  // holes
              put(i, j, k);
            }
        break;
      }
    }
  }
  Scene s;
  s.ids = IdGrid(spec, 0);
  ObjectId next = 1;
  for (int m = 1; m <= count; ++m) {
    Grid3<std::uint8_t> mask(spec, 0);
    for (std::size_t v = 0; v < mask.size(); ++v) mask[v] = painted[v] == m;
    const auto [comp, n] = components6(mask);
    for (std::size_t v = 0; v < mask.size(); ++v)
      if (comp[v]) s.ids[v] = static_cast<ObjectId>(next + comp[v] - 1);
    next = static_cast<ObjectId>(next + n);
  }
  s.recount();
  return classify(std::move(s), Border::Six);
}

/// The plain walk (VisibilityOptions::reference) with the same options.
std::vector<PointVisibility> reference(const Case& c, const Camera& cam, VisibilityOptions opt) {
  opt.reference = true;
  return compute_visibility(c.scene, c.points, c.normals, cam, opt);
}

Case make_case(ClassifiedScene scene, unsigned seed) {
  Case c{std::move(scene), {}, {}};
  c.points = surface_points(c.scene);
  if (seed % 3 == 0) {
    // Random unit normals: front/back facing and the half-space test in every direction.
    std::mt19937 rng(seed);
    std::normal_distribution<double> g;
    for (std::size_t n = 0; n < c.points.size(); ++n)
      c.normals.push_back(Vec3(g(rng), g(rng), g(rng)).normalized());
  } else {
    c.normals = estimate_normals(c.scene, c.points, NormalSpec::parse("tw:r=2"));
  }
  return c;
}

LabelGrid2 pack(const ClassifiedScene& scene) {
  LabelGrid2 l(scene.spec());
  for (std::size_t v = 0; v < scene.labels.size(); ++v) l.set(v, scene.labels[v]);
  return l;
}

std::vector<Camera> views(const GridSpec& spec, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> g;
  std::vector<Camera> cams;
  const Vec3 axes[] = {Vec3(0, 0, -1), Vec3(1, 0, 0), Vec3(0, -1, 0)};
  cams.push_back(Camera::orthographic(axes[seed % 3]));
  const Vec3 diag[] = {Vec3(1, 1, 1), Vec3(-1, 1, -1), Vec3(1, -1, 0),
                       Vec3(0, 1, 1), Vec3(2, 1, 0),   Vec3(-1, -2, 2)};
  cams.push_back(Camera::orthographic(diag[seed % 6]));
  cams.push_back(Camera::orthographic(Vec3(g(rng), g(rng), g(rng))));
  const Vec3 mid(spec.dims[0] / 2.0, spec.dims[1] / 2.0, spec.dims[2] / 2.0);
  // Integer and half-integer centres, inside the grid (often in empty space between objects)
  // and outside it.
  std::uniform_int_distribution<int> half(
      -20, 2 * std::max({spec.dims[0], spec.dims[1], spec.dims[2]}) + 20);
  for (int n = 0; n < 3; ++n) {
    Vec3 c(half(rng) / 2.0, half(rng) / 2.0, half(rng) / 2.0);
    if (n == 0) c = Vec3(std::round(c.x()), std::round(c.y()), std::round(c.z()));
    if ((c - mid).norm() < 1e-9) c.x() += 0.5;
    cams.push_back(Camera::perspective(c, mid + Vec3(0.1, 0, 0)));
  }
  cams.push_back(Camera::perspective(
      mid + 3.0 * spec.dims[2] * Vec3(g(rng), g(rng), g(rng)).normalized(), mid));
  return cams;
}

void expect_same(const std::vector<PointVisibility>& ref, const std::vector<PointVisibility>& fast,
                 const std::string& what, int& failures) {
  ASSERT_EQ(ref.size(), fast.size()) << what;
  for (std::size_t n = 0; n < ref.size() && failures < 20; ++n) {
    if (ref[n].state == fast[n].state && ref[n].blocker == fast[n].blocker &&
        ref[n].steps == fast[n].steps)
      continue;
    ++failures;
    ADD_FAILURE() << what << " point " << n << ": reference " << to_string(ref[n].state) << " ("
                  << ref[n].blocker.i << "," << ref[n].blocker.j << "," << ref[n].blocker.k
                  << ") steps " << ref[n].steps << ", fast " << to_string(fast[n].state) << " ("
                  << fast[n].blocker.i << "," << fast[n].blocker.j << "," << fast[n].blocker.k
                  << ") steps " << fast[n].steps;
  }
}

const char* const kRays[] = {"26", "6", "6s", "mixed", "mixed-6s"};
const char* const kCriteria[] = {"strict", "tangent", "halfspace", "skip:2"};

TEST(FastVisibility, EqualsReferenceOnRandomScenes) {
  int failures = 0;
  std::size_t compared = 0, decided = 0;
  for (unsigned seed = 1; seed <= 24 && failures == 0; ++seed) {
    const Case c = make_case(random_scene(seed), seed);
    if (c.points.size() == 0) continue;
    const LabelGrid2 labels = pack(c.scene);
    const VisibilityAccel accel(labels, c.points, {.mixed_rays = true});
    for (const Camera& cam : views(c.scene.spec(), seed)) {
      for (const char* rays : kRays)
        for (const char* crit : kCriteria) {
          VisibilityOptions opt;
          opt.rays = parse_ray_options(rays);
          opt.criterion = Criterion::parse(crit);
          const std::string what =
              "seed " + std::to_string(seed) + " " + to_string(cam) + " rays " + rays + " " + crit;
          std::vector<PointVisibility> ref;
          try {
            ref = reference(c, cam, opt);
          } catch (const InvalidInput&) {  // centre in an object: every path refuses it
            EXPECT_THROW(compute_visibility(c.scene, c.points, c.normals, cam, opt), InvalidInput);
            EXPECT_THROW(compute_visibility(accel, c.points, c.normals, cam, opt), InvalidInput);
            continue;
          }
          const int threads = 1 + static_cast<int>((seed + compared) % 2);
          tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads);
          expect_same(ref, compute_visibility(c.scene, c.points, c.normals, cam, opt),
                      what + " (scene)", failures);
          expect_same(ref, compute_visibility(accel, c.points, c.normals, cam, opt),
                      what + " (accel)", failures);
          ++compared;
          for (const auto& r : ref) decided += r.state != PointState::BackFacing;
        }
    }
  }
  EXPECT_GT(compared, 2000u);
  EXPECT_GT(decided, 100000u);
}

TEST(FastVisibility, PackedEntryPointEqualsReference) {
  for (unsigned seed = 40; seed < 46; ++seed) {
    const Case c = make_case(random_scene(seed), seed);
    if (c.points.size() == 0) continue;
    const LabelGrid2 labels = pack(c.scene);
    int failures = 0;
    for (const Camera& cam : views(c.scene.spec(), seed))
      for (const char* rays : {"26", "6", "mixed"}) {
        VisibilityOptions opt;
        opt.rays = parse_ray_options(rays);
        std::vector<PointVisibility> ref;
        try {
          ref = reference(c, cam, opt);
        } catch (const InvalidInput&) {
          EXPECT_THROW(compute_visibility(labels, c.points, c.normals, cam, opt), InvalidInput);
          continue;
        }
        for (int threads : {1, 2}) {
          tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads);
          expect_same(ref, compute_visibility(labels, c.points, c.normals, cam, opt),
                      "seed " + std::to_string(seed) + " " + to_string(cam) + " " + rays, failures);
        }
      }
  }
}

TEST(FastVisibility, ReferenceOptionOnlyOnAClassifiedScene) {
  const Case c = make_case(random_scene(47), 47);
  ASSERT_GT(c.points.size(), 0u);
  const Camera cam = Camera::orthographic(Vec3(0.3, -0.2, -1));
  VisibilityOptions opt;
  opt.reference = true;
  const VisibilityAccel accel(c.scene, c.points);
  EXPECT_THROW(compute_visibility(accel, c.points, c.normals, cam, opt), InvalidInput);
  EXPECT_THROW(compute_visibility(pack(c.scene), c.points, c.normals, cam, opt), InvalidInput);
  const auto ref = compute_visibility(c.scene, c.points, c.normals, cam, opt);
  opt.reference = false;
  int failures = 0;
  expect_same(ref, compute_visibility(accel, c.points, c.normals, cam, opt), "accel", failures);
}

TEST(FastVisibility, AccelLabelsAndPointIndexMatchTheScene) {
  for (unsigned seed = 60; seed < 66; ++seed) {
    const Case c = make_case(random_scene(seed), seed);
    const VisibilityAccel a(c.scene, c.points);
    const VisibilityAccel b(pack(c.scene), c.points);
    const GridSpec& spec = c.scene.spec();
    Coord lo{INT_MAX, INT_MAX, INT_MAX}, hi{INT_MIN, INT_MIN, INT_MIN};
    std::size_t n = 0;
    for (int k = 0; k < spec.dims[2]; ++k)
      for (int j = 0; j < spec.dims[1]; ++j)
        for (int i = 0; i < spec.dims[0]; ++i) {
          const Coord q{i, j, k};
          const Label l = c.scene.labels.at(q);
          ASSERT_EQ(a.label(q), l);
          ASSERT_EQ(b.label(q), l);
          if (l == Label::Surface) {
            ASSERT_EQ(a.point_index(q), static_cast<std::int32_t>(n));
            ASSERT_EQ(b.point_index(q), static_cast<std::int32_t>(n));
            ++n;
          } else {
            ASSERT_EQ(a.point_index(q), -1);
          }
          if (l != Label::Empty)
            for (int t = 0; t < 3; ++t)
              lo[t] = std::min(lo[t], q[t]), hi[t] = std::max(hi[t], q[t]);
        }
    EXPECT_EQ(a.box_lo(), lo);
    EXPECT_EQ(a.box_hi(), hi);
    EXPECT_EQ(b.box_lo(), lo);
    EXPECT_EQ(b.box_hi(), hi);
    EXPECT_EQ(a.label({-1, 0, 0}), Label::Empty);
    // empty_reach: brute force, growing the cube of bricks from each corner toward each octant
    // until it holds a non-empty in-grid brick (or reaches the cap).
    using Layout = detail::AccelLayout;
    const Layout &la = detail::layout_of(a), &lb = detail::layout_of(b);
    const auto nb = la.nb;
    auto empty_brick = [&](int x, int y, int z) {
      if (x < 0 || y < 0 || z < 0 || x >= nb[0] || y >= nb[1] || z >= nb[2]) return true;
      return la.bricks[static_cast<std::size_t>(x + nb[0] * (y + nb[1] * z))] ==
             Layout::kEmptyBrick;
    };
    for (int o = 0; o < 8; ++o) {
      const int sx = o & 1 ? -1 : 1, sy = o & 2 ? -1 : 1, sz = o & 4 ? -1 : 1;
      for (int z = 0; z < nb[2]; ++z)
        for (int y = 0; y < nb[1]; ++y)
          for (int x = 0; x < nb[0]; ++x) {
            int r = 0;
            auto cube_empty = [&](int side) {
              for (int dz = 0; dz < side; ++dz)
                for (int dy = 0; dy < side; ++dy)
                  for (int dx = 0; dx < side; ++dx)
                    if (!empty_brick(x + sx * dx, y + sy * dy, z + sz * dz)) return false;
              return true;
            };
            auto out = [&](int v, int n) { return v < 0 || v >= n; };
            while (r < Layout::kMaxReach && cube_empty(r + 1)) {
              ++r;
              // Every larger cube only adds bricks outside the grid: all empty.
              if (out(x + sx * r, nb[0]) && out(y + sy * r, nb[1]) && out(z + sz * r, nb[2]))
                r = Layout::kMaxReach;
            }
            const std::size_t id = static_cast<std::size_t>(x + nb[0] * (y + nb[1] * z));
            ASSERT_EQ(int(la.empty_reach(o)[id]), r) << o << ": " << x << "," << y << "," << z;
            ASSERT_EQ(lb.empty_reach(o)[id], la.empty_reach(o)[id]);
          }
    }
  }
}

TEST(FastVisibility, AccelRefusesPointsThatAreNotTheSurface) {
  const Case c = make_case(random_scene(7), 7);
  ASSERT_GT(c.points.size(), 2u);
  SurfacePoints fewer = c.points;
  fewer.points.pop_back();
  fewer.objects.pop_back();
  EXPECT_THROW(VisibilityAccel(c.scene, fewer), InvalidInput);
  SurfacePoints swapped = c.points;
  std::swap(swapped.points[0], swapped.points[1]);
  EXPECT_THROW(VisibilityAccel(c.scene, swapped), InvalidInput);
  const VisibilityAccel accel(c.scene, c.points);  // without mixed rays
  VisibilityOptions opt;
  opt.rays = parse_ray_options("mixed");
  EXPECT_THROW(
      compute_visibility(accel, c.points, c.normals, Camera::orthographic(Vec3(0, 0, -1)), opt),
      InvalidInput);
}

// DiscreteRay::skip_within consumes exactly the prefix of the ray inside the box.
TEST(FastVisibility, SkipWithinConsumesThePrefixInsideTheBox) {
  std::mt19937 rng(5);
  std::uniform_int_distribution<int> c(0, 29);
  std::normal_distribution<double> g;
  const std::array<int, 3> dims{30, 23, 27};
  int skipped_total = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    const Coord p{c(rng) % dims[0], c(rng) % dims[1], c(rng) % dims[2]};
    RayTarget target = trial % 2
                           ? RayTarget::along(Vec3(g(rng), g(rng), g(rng)))
                           : RayTarget::toward_point(Vec3(c(rng) / 2.0, c(rng) / 2.0, c(rng)));
    if (trial % 7 == 0) target = RayTarget::along(Vec3(1, trial % 3 ? 1 : 0, -1));
    const RayOptions opt = parse_ray_options(trial % 3 ? "6" : "26");
    std::vector<Coord> all;
    for (Coord q : ray_voxels(p, target, dims, opt)) all.push_back(q);
    DiscreteRay ray(p, target, dims, opt);
    std::vector<Coord> got;
    Coord q;
    std::size_t at = 0;
    for (;;) {
      if (at < all.size() && rng() % 3 == 0) {
        int lo[3], hi[3];
        for (int a = 0; a < 3; ++a) {
          lo[a] = all[at][a] - static_cast<int>(rng() % 4);
          hi[a] = all[at][a] + static_cast<int>(rng() % (trial % 4 < 2 ? 6 : 25));
        }
        std::size_t expect = 0;
        while (at + expect < all.size()) {
          const Coord v = all[at + expect];
          bool inside = true;
          for (int a = 0; a < 3; ++a) inside = inside && v[a] >= lo[a] && v[a] <= hi[a];
          if (!inside) break;
          ++expect;
        }
        ASSERT_EQ(ray.skip_within(lo, hi), static_cast<std::int32_t>(expect))
            << "trial " << trial << " rays " << to_string(opt) << " at " << at << " of "
            << all.size() << " box " << lo[0] << "," << lo[1] << "," << lo[2] << " - " << hi[0]
            << "," << hi[1] << "," << hi[2];
        at += expect;
        skipped_total += static_cast<int>(expect);
        continue;
      }
      if (!ray.next(q)) break;
      ASSERT_LT(at, all.size());
      ASSERT_EQ(q, all[at]);
      ++at;
    }
    EXPECT_EQ(at, all.size());
    DiscreteRay rest(p, target, dims, opt);
    EXPECT_EQ(rest.count_rest(), static_cast<std::int32_t>(all.size()));
  }
  EXPECT_GT(skipped_total, 1000);
}

TEST(FastVisibility, JumpWithinEqualsSteppingWithNext) {
  // Oracle: the voxels next() lists one at a time. jump_within (closed form for 6 rays) must
  // consume exactly the prefix inside the box and leave the walk where next() continues with
  // the very next voxel; random interleavings of jumps and next() over random rays (random,
  // integer and half-integer centres, tie-rich directions) and random boxes (around the
  // current voxel, offset from it, unbounded on some sides).
  std::mt19937 rng(11);
  std::normal_distribution<double> g;
  const std::array<int, 3> dims{41, 33, 37};
  long long jumped_total = 0;
  int jumps = 0;
  for (int trial = 0; trial < 20000; ++trial) {
    const Coord p{static_cast<int>(rng() % dims[0]), static_cast<int>(rng() % dims[1]),
                  static_cast<int>(rng() % dims[2])};
    RayTarget target;
    switch (trial % 6) {
      case 0:  // integer centre, possibly outside the grid
        target = RayTarget::toward_point(Vec3(static_cast<int>(rng() % 61) - 10,
                                              static_cast<int>(rng() % 53) - 10,
                                              static_cast<int>(rng() % 57) - 10));
        break;
      case 1:  // half-integer centre
        target = RayTarget::toward_point(Vec3((static_cast<int>(rng() % 101) - 10) / 2.0,
                                              (static_cast<int>(rng() % 85) - 10) / 2.0,
                                              (static_cast<int>(rng() % 93) - 10) / 2.0));
        break;
      case 2:  // random centre
        target =
            RayTarget::toward_point(Vec3(20 + 15 * g(rng), 16 + 15 * g(rng), 18 + 15 * g(rng)));
        break;
      case 3: {  // exact diagonals and small integer directions (edge and corner ties)
        const int d[3] = {static_cast<int>(rng() % 5) - 2, static_cast<int>(rng() % 5) - 2,
                          static_cast<int>(rng() % 5) - 2};
        if (d[0] == 0 && d[1] == 0 && d[2] == 0) continue;
        target = RayTarget::along(Vec3(d[0], d[1], d[2]));
        break;
      }
      case 4:  // centre at p + small integer offset (ties along the whole segment)
        target = RayTarget::toward_point(Vec3(p.i + static_cast<int>(rng() % 13) - 6,
                                              p.j + static_cast<int>(rng() % 13) - 6,
                                              p.k + static_cast<int>(rng() % 13) - 6));
        break;
      default:
        target = RayTarget::along(Vec3(g(rng), g(rng), g(rng)));
        break;
    }
    const RayOptions opt = parse_ray_options(trial % 5 ? "6" : "26");
    std::vector<Coord> all;
    for (Coord q : ray_voxels(p, target, dims, opt)) all.push_back(q);
    DiscreteRay ray(p, target, dims, opt);
    Coord q{p.i, p.j, p.k};
    std::size_t at = 0;
    for (;;) {
      if (rng() % 2 == 0) {
        const Coord cur = at == 0 ? p : all[at - 1];
        int lo[3], hi[3];
        const int reach = trial % 3 == 0 ? 40 : 9;
        for (int a = 0; a < 3; ++a) {
          lo[a] = cur[a] - static_cast<int>(rng() % reach) + (rng() % 8 == 0 ? 2 : 0);
          hi[a] = cur[a] + static_cast<int>(rng() % reach) - (rng() % 8 == 0 ? 2 : 0);
          if (rng() % 10 == 0) lo[a] = INT_MIN;
          if (rng() % 10 == 0) hi[a] = INT_MAX;
        }
        std::size_t expect = 0;
        while (at + expect < all.size()) {
          const Coord v = all[at + expect];
          bool inside = true;
          for (int a = 0; a < 3; ++a) inside = inside && v[a] >= lo[a] && v[a] <= hi[a];
          if (!inside) break;
          ++expect;
        }
        ASSERT_EQ(ray.jump_within(lo, hi), static_cast<std::int32_t>(expect))
            << "trial " << trial << " rays " << to_string(opt) << " at " << at << " of "
            << all.size();
        at += expect;
        jumped_total += static_cast<long long>(expect);
        ++jumps;
        if (at == all.size() && rng() % 2) break;
        continue;
      }
      if (!ray.next(q)) break;
      ASSERT_LT(at, all.size()) << "trial " << trial;
      ASSERT_EQ(q, all[at]) << "trial " << trial << " at " << at;
      ++at;
    }
    if (at == all.size()) {
      EXPECT_FALSE(ray.next(q)) << "trial " << trial;
    }
    EXPECT_EQ(at, all.size()) << "trial " << trial;
    DiscreteRay rest(p, target, dims, opt);
    EXPECT_EQ(rest.count_rest(), static_cast<std::int32_t>(all.size()));
  }
  EXPECT_GT(jumps, 20000);
  EXPECT_GT(jumped_total, 100000);
}

/// Fast path on `accel` against the reference for every camera, ray model and criterion;
/// returns the number of front-facing decisions compared.
std::size_t expect_same_views(const Case& c, const VisibilityAccel& accel,
                              const std::vector<Camera>& cams,
                              std::initializer_list<const char*> criteria, int& failures) {
  std::size_t decided = 0;
  for (const Camera& cam : cams)
    for (const char* rays : kRays)
      for (const char* crit : criteria) {
        VisibilityOptions opt;
        opt.rays = parse_ray_options(rays);
        opt.criterion = Criterion::parse(crit);
        const auto ref = reference(c, cam, opt);
        expect_same(ref, compute_visibility(accel, c.points, c.normals, cam, opt),
                    to_string(cam) + " " + rays + " " + crit, failures);
        for (const auto& r : ref) decided += r.state != PointState::BackFacing;
      }
  return decided;
}

/// Small objects far apart in a large grid: empty bricks whose reach toward an octant is many
/// bricks (long jumps, cubes clipped by the grid), rays that pass close to other objects, and
/// camera centres in the empty space between them (every octant), on and off brick faces.
TEST(FastVisibility, SparseLargeSceneEqualsReference) {
  std::mt19937 rng(2026);
  auto real = [&](double lo, double hi) {
    return std::uniform_real_distribution<double>(lo, hi)(rng);
  };
  const GridSpec spec{{150, 118, 133}, Vec3::Zero(), 1.0};
  Scene s;
  s.ids = IdGrid(spec, 0);
  std::vector<Vec3> centres;
  for (ObjectId id = 1; id <= 7; ++id) {
    const Vec3 c(real(6, 144), real(6, 112), real(6, 127));
    const double r = real(2.0, 6.5);
    centres.push_back(c);
    for (int k = 0; k < spec.dims[2]; ++k)
      for (int j = 0; j < spec.dims[1]; ++j)
        for (int i = 0; i < spec.dims[0]; ++i) {
          const Vec3 v(i, j, k);
          const bool in = id % 2 ? (v - c).squaredNorm() <= r * r
                                 : (v - c).cwiseAbs().maxCoeff() <= r;  // balls and cubes
          if (in && s.ids.at({i, j, k}) == 0) s.ids.at({i, j, k}) = id;
        }
  }
  s.recount();
  Case c = make_case(classify(std::move(s), Border::Six), 4);
  ASSERT_GT(c.points.size(), 500u);
  const VisibilityAccel accel(c.scene, c.points, {.mixed_rays = true});
  std::vector<Camera> cams;
  std::normal_distribution<double> g;
  for (int n = 0; n < 3; ++n) cams.push_back(Camera::orthographic(Vec3(g(rng), g(rng), g(rng))));
  cams.push_back(Camera::orthographic(Vec3(0, 0, 1)));
  const Vec3 mid(75, 59, 66);
  for (int n = 0; n < 5; ++n) {
    // Generic centres (full-precision doubles), centres on brick faces (multiples of 8 minus
    // one half: voxel boundaries between bricks) and far outside the grid.
    Vec3 e(real(-20, 170), real(-20, 138), real(-20, 153));
    if (n == 1) e = Vec3(39.5, 71.5, 95.5);
    if (n == 2) e = mid + 400.0 * Vec3(g(rng), g(rng), g(rng)).normalized();
    bool clear = true;
    for (const Vec3& o : centres) clear = clear && (e - o).norm() > 12;
    if (clear) cams.push_back(Camera::perspective(e, mid));
  }
  ASSERT_GE(cams.size(), 7u);
  int failures = 0;
  const std::size_t decided = expect_same_views(c, accel, cams, {"halfspace", "strict"}, failures);
  EXPECT_GT(decided, 10000u);
}

TEST(FastVisibility, TwoSpheresAt128EqualsReference) {
  std::vector<SceneInput> in;
  for (auto& prim : paper_two_spheres()) in.push_back({prim.name, prim});
  FitOptions fit;
  fit.resolution = 128;
  const auto spec = fit_grid(bounds(in), fit);
  Case c{classify(voxelize_scene(in, spec).scene, Border::Six), {}, {}};
  c.points = surface_points(c.scene);
  c.normals = estimate_normals(c.scene, c.points, NormalSpec::parse("tw:r=2"));
  const VisibilityAccel accel(c.scene, c.points, {.mixed_rays = true});
  const Vec3 mid = spec.world(Vec3(spec.dims[0] / 2.0, spec.dims[1] / 2.0, spec.dims[2] / 2.0));
  int failures = 0;
  expect_same_views(
      c, accel,
      {Camera::orthographic(Vec3(0, 0, -1)), Camera::orthographic(Vec3(0.25, 0.35, -1)),
       Camera::perspective(mid + Vec3(0, 0, 2.5), mid)},
      {"halfspace", "strict", "tangent"}, failures);
}

/// Perspective centres of every kind: near the grid box (within a few voxels), far away,
/// inside the grid in empty space, on the grid's planes (voxel boundaries −1/2 and n − 1/2,
/// the box [-1, n]'s faces, integer planes through voxel centres), and straight along an axis
/// or a diagonal from a surface point (rays along the axes and diagonals, the neighbours'
/// nearly so). Generic doubles as well as integers and halves.
std::vector<Camera> perspective_views(const Case& c, unsigned seed) {
  const GridSpec& spec = c.scene.spec();
  std::mt19937 rng(seed);
  std::normal_distribution<double> g;
  auto real = [&](double lo, double hi) {
    return std::uniform_real_distribution<double>(lo, hi)(rng);
  };
  const Vec3 n(spec.dims[0], spec.dims[1], spec.dims[2]);
  const Vec3 mid = n / 2.0;
  const double size = n.maxCoeff();
  std::vector<Vec3> centres;
  const Vec3 dir = Vec3(g(rng), g(rng), g(rng)).normalized();
  centres.push_back(mid + (0.5 * size + real(0.5, 4)) * dir);  // near the box
  centres.push_back(mid + real(1e3, 1e5) * dir);               // far
  centres.push_back(Vec3(real(0, n.x() - 1), real(0, n.y() - 1), real(0, n.z() - 1)));  // inside
  // On grid planes: a voxel boundary, the closed box's face, an integer plane.
  const int a = static_cast<int>(seed % 3);
  Vec3 on = Vec3(real(-1, n.x()), real(-1, n.y()), real(-1, n.z()));
  on[a] = -0.5;
  centres.push_back(on);
  on[a] = n[a];
  centres.push_back(on);
  on[(a + 1) % 3] = std::round(on[(a + 1) % 3]);
  on[a] = n[a] - 0.5;
  centres.push_back(on);
  // Along an axis and along diagonals from surface points.
  const Coord p = c.points.points[seed * 7919u % c.points.size()];
  const Coord p2 = c.points.points[seed * 104729u % c.points.size()];
  const double d = real(2, 2 * size);
  Vec3 axis = Vec3::Zero();
  axis[(a + 2) % 3] = seed % 2 ? d : -d;
  centres.push_back(p.vec() + axis);
  centres.push_back(p2.vec() + d * Vec3(1, seed % 2 ? 1 : -1, -1));
  centres.push_back(p2.vec() + std::round(d) * Vec3(0, 1, 1));
  std::vector<Camera> cams;
  for (const Vec3& e : centres)
    cams.push_back(Camera::perspective(e, e.isApprox(mid) ? Vec3::Zero() : mid));
  return cams;
}

TEST(FastVisibility, RandomPerspectiveCamerasEqualReference) {
  int failures = 0;
  std::size_t compared = 0, decided = 0;
  for (unsigned seed = 60; seed < 76 && failures == 0; ++seed) {
    const Case c = make_case(random_scene(seed), seed);
    if (c.points.size() == 0) continue;
    const LabelGrid2 labels = pack(c.scene);
    for (const Camera& cam : perspective_views(c, seed))
      for (const char* rays : {"6", "26", "6s"})
        for (const char* crit : kCriteria) {
          VisibilityOptions opt;
          opt.rays = parse_ray_options(rays);
          opt.criterion = Criterion::parse(crit);
          const std::string what =
              "seed " + std::to_string(seed) + " " + to_string(cam) + " rays " + rays + " " + crit;
          std::vector<PointVisibility> ref;
          try {
            ref = reference(c, cam, opt);
          } catch (const InvalidInput&) {  // centre in an object: every path refuses it
            EXPECT_THROW(compute_visibility(c.scene, c.points, c.normals, cam, opt), InvalidInput);
            EXPECT_THROW(compute_visibility(labels, c.points, c.normals, cam, opt), InvalidInput);
            continue;
          }
          expect_same(ref, compute_visibility(c.scene, c.points, c.normals, cam, opt),
                      what + " (dense)", failures);
          expect_same(ref, compute_visibility(labels, c.points, c.normals, cam, opt),
                      what + " (packed)", failures);
          ++compared;
          for (const auto& r : ref) decided += r.state != PointState::BackFacing;
        }
  }
  EXPECT_GT(compared, 1000u);
  EXPECT_GT(decided, 50000u);
}

// The fast path decides front/back facing in perspective views without normalizing r̃_p when
// N·(c − w) is clearly positive or negative (a certified margin), the reference's N·r̃ > 0
// otherwise: normals nearly perpendicular to r̃_p (N = t + ε·r̃ with t ⊥ r̃, ε from 0 through the
// rounding level to clearly non-zero), and zero, huge, tiny, infinite and NaN normals, give the
// reference's answer for every point.
TEST(FastVisibility, NearlyTangentNormalsFaceAsInTheReference) {
  int failures = 0;
  std::size_t compared = 0, front = 0, back = 0;
  const double eps[] = {0.0,    1e-18, -1e-18, 1e-17, -1e-17, 3e-16, -3e-16, 1e-15,
                        -1e-15, 1e-13, -1e-13, 1e-11, -1e-11, 1e-8,  -1e-8,  0.25};
  for (unsigned seed = 90; seed < 96 && failures == 0; ++seed) {
    Case c = make_case(random_scene(seed), seed);
    if (c.points.size() == 0) continue;
    const GridSpec& spec = c.scene.spec();
    for (const Camera& cam : perspective_views(c, seed)) {
      std::mt19937 rng(seed);
      std::normal_distribution<double> g;
      for (std::size_t n = 0; n < c.points.size(); ++n) {
        const Vec3 r = cam.to_viewer(spec.world(c.points.points[n]));
        const Vec3 t = r.cross(Vec3(g(rng), g(rng), g(rng))).normalized();
        const double e = eps[(n + seed) % std::size(eps)];
        Vec3 normal = t + e * r;
        switch (n % 23) {
          case 0:
            normal = Vec3::Zero();
            break;
          case 1:
            normal *= 1e300;
            break;
          case 2:
            normal *= 1e-300;
            break;
          case 3:
            normal.x() = std::numeric_limits<double>::infinity();
            break;
          case 4:
            normal.y() = std::numeric_limits<double>::quiet_NaN();
            break;
          default:
            break;
        }
        c.normals[n] = normal;
      }
      for (const char* crit : {"halfspace", "strict"}) {
        VisibilityOptions opt;
        opt.rays = parse_ray_options(seed % 2 ? "26" : "6");
        opt.criterion = Criterion::parse(crit);
        std::vector<PointVisibility> ref;
        try {
          ref = reference(c, cam, opt);
        } catch (const InvalidInput&) {
          continue;  // centre in an object
        }
        expect_same(ref, compute_visibility(c.scene, c.points, c.normals, cam, opt),
                    "seed " + std::to_string(seed) + " " + to_string(cam) + " " + crit, failures);
        ++compared;
        for (const auto& v : ref) (v.state == PointState::BackFacing ? back : front) += 1;
      }
    }
  }
  EXPECT_GT(compared, 50u);
  EXPECT_GT(front, 5000u);
  EXPECT_GT(back, 5000u);
}

/// A few small objects in a large grid (brick layers of empty space between them): the fast
/// path equals the reference for perspective and orthographic views, and its shortcuts are
/// taken (detail::FastPathCounts): jumps across several bricks at once and rays ended once
/// past every object still ahead of them.
TEST(FastVisibility, ShortcutsAreTakenAndExact) {
  const GridSpec spec{{160, 136, 152}, Vec3::Zero(), 1.0};
  Scene s;
  s.ids = IdGrid(spec, 0);
  const Vec3 centres[] = {Vec3(30, 30, 30), Vec3(120, 100, 40), Vec3(80, 70, 120),
                          Vec3(40, 110, 100)};
  ObjectId id = 1;
  for (const Vec3& c : centres) {
    for (int k = 0; k < spec.dims[2]; ++k)
      for (int j = 0; j < spec.dims[1]; ++j)
        for (int i = 0; i < spec.dims[0]; ++i)
          if ((Vec3(i, j, k) - c).squaredNorm() <= 49.0) s.ids.at({i, j, k}) = id;
    ++id;
  }
  s.recount();
  Case c = make_case(classify(std::move(s), Border::Six), 5);
  ASSERT_GT(c.points.size(), 1000u);
  const VisibilityAccel accel(c.scene, c.points);
  const std::vector<Camera> cams{
      Camera::perspective(Vec3(80, 68, 400), Vec3(80, 68, 76)),
      Camera::perspective(Vec3(-30.5, 200, 75.25), Vec3(80, 68, 76)),
      Camera::perspective(Vec3(80, 5.5, 76), Vec3(80, 68, 76)),  // inside, between objects
      Camera::orthographic(Vec3(0, 0, -1)), Camera::orthographic(Vec3(0.3, -0.7, 0.4))};
  auto& counts = detail::fast_path_counts();
  const std::uint64_t long_start = counts.long_jumps, past_start = counts.past_objects;
  int failures = 0;
  for (const Camera& cam : cams)
    for (const char* rays : {"6", "26"}) {
      const std::uint64_t long0 = counts.long_jumps, past0 = counts.past_objects;
      VisibilityOptions opt;
      opt.rays = parse_ray_options(rays);
      const auto ref = reference(c, cam, opt);
      expect_same(ref, compute_visibility(accel, c.points, c.normals, cam, opt),
                  to_string(cam) + " " + rays, failures);
      // Each view takes one shortcut or the other (rays along z end at once, past the
      // objects; rays toward a centre above the middle jump up to the grid's top).
      EXPECT_GT(counts.long_jumps - long0 + counts.past_objects - past0, 400u)
          << to_string(cam) << " " << rays;
    }
  EXPECT_GT(counts.long_jumps - long_start, 1000u);
  EXPECT_GT(counts.past_objects - past_start, 2000u);
}

// RayWalk::next_while (next6_while / next26_while: the fast path's inner walk) lists exactly the
// voxels of next() on DiscreteRay, with the step count, whichever voxels the predicate lets pass.
TEST(FastVisibility, WalkWhileListsTheDiscreteRaysVoxels) {
  const std::array<int, 3> dims{40, 33, 50};
  std::mt19937 rng(20261218);
  std::uniform_real_distribution<double> in(-0.5, 49.5), far(-300.0, 300.0), dir(-1.0, 1.0);
  std::uniform_int_distribution<int> pi(0, 39), pj(0, 32), pk(0, 49);
  int walked = 0;
  for (int n = 0; n < 600; ++n) {
    RayOptions opt;
    opt.model = n % 2 == 0 ? RayModel::Six : RayModel::TwentySix;
    const Coord p{pi(rng), pj(rng), pk(rng)};
    RayTarget target;
    switch (n / 2 % 4) {
      case 0:
        target = RayTarget::toward_point(Vec3(in(rng), in(rng), in(rng)));
        break;
      case 1:
        target = RayTarget::toward_point(Vec3(far(rng), far(rng), far(rng)));
        break;
      case 2:  // a centre on a grid plane through p, or along an axis from p
        target = RayTarget::toward_point(Vec3(p.i + 0.5 * (n % 3), p.j, far(rng)));
        break;
      default:
        target = RayTarget::along(Vec3(dir(rng), dir(rng), n % 5 == 0 ? 0.0 : dir(rng)));
        break;
    }
    std::vector<Coord> expected;
    DiscreteRay ray(p, target, dims, opt);
    for (Coord q; ray.next(q);) expected.push_back(q);

    detail::RayWalk<std::int64_t> walk;
    ASSERT_TRUE(detail::make_narrow_walk(p, target, dims, opt, nullptr, walk));
    std::vector<Coord> got;
    std::int32_t steps = 0;
    std::uint32_t h = static_cast<std::uint32_t>(n);
    auto pass = [&](Coord v, std::int32_t s) {
      h = h * 1103515245u + 12345u;
      const bool passes = (h >> 16) % 4 != 0;  // stop at about one voxel in four
      if (passes) {
        got.push_back(v);
        EXPECT_EQ(s, static_cast<std::int32_t>(got.size()));
      }
      return passes;
    };
    for (;;) {
      Coord q;
      if (!walk.next_while(q, steps, pass)) break;
      got.push_back(q);
      ASSERT_EQ(steps, static_cast<std::int32_t>(got.size()));
    }
    EXPECT_EQ(steps, static_cast<std::int32_t>(got.size()));
    ASSERT_EQ(got.size(), expected.size()) << "ray " << n;
    for (std::size_t i = 0; i < got.size(); ++i) ASSERT_EQ(got[i], expected[i]) << "ray " << n;
    walked += static_cast<int>(got.size());
  }
  EXPECT_GT(walked, 5000);
}

}  // namespace
}  // namespace vox
