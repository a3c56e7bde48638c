// SPDX-License-Identifier: GPL-3.0-or-later
// rasterize / rasterize_bits by rows (the default) against the centre rule itself:
// Primitive::contains(spec.world(c)) evaluated at every voxel of the grid (the oracle), for
// every primitive kind, random and adversarial (boundaries through voxel centres, grazing
// rows, primitives smaller than a voxel, partly outside the grid), dense and bit forms; and
// the per-voxel reference (RasterOptions::reference) against the same oracle.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "vox/voxelize/voxelize.hpp"

namespace vox {
namespace {

using Mask = Grid3<std::uint8_t>;

Mask oracle(const Primitive& p, const GridSpec& s) {
  Mask m(s, 0);
  for (std::size_t v = 0; v < m.size(); ++v) m[v] = p.contains(s.world(s.coord(v))) ? 1 : 0;
  return m;
}

/// "" when equal, else the number of differing voxels and the first one.
std::string mismatch(const Mask& expected, const Mask& got) {
  std::size_t n = 0, first = 0;
  for (std::size_t v = 0; v < expected.size(); ++v)
    if ((expected[v] != 0) != (got[v] != 0) && n++ == 0) first = v;
  if (n == 0) return "";
  const Coord c = expected.spec().coord(first);
  std::string out = std::to_string(n);
  out.append(" voxels differ, first (")
      .append(std::to_string(c.i))
      .append(",")
      .append(std::to_string(c.j))
      .append(",")
      .append(std::to_string(c.k))
      .append(") expected ")
      .append(std::to_string(expected[first]));
  return out;
}

std::string mismatch(const Mask& expected, const BitGrid& got) {
  Mask m(got.spec(), 0);
  for (std::size_t v = 0; v < m.size(); ++v) m[v] = got.test(v) ? 1 : 0;
  return mismatch(expected, m);
}

std::size_t count(const Mask& m) {
  std::size_t n = 0;
  for (auto v : m.data()) n += v != 0;
  return n;
}

/// Checks the span path (dense and bits) and the reference against the oracle.
void expect_exact(const Primitive& p, const GridSpec& s, const std::string& what) {
  SCOPED_TRACE(what + ": " + p.describe());
  const Mask truth = oracle(p, s);
  EXPECT_EQ(mismatch(truth, rasterize(p, s)), "");
  EXPECT_EQ(mismatch(truth, rasterize_bits(p, s)), "");
  EXPECT_EQ(mismatch(truth, rasterize(p, s, {.reference = true})), "");
  EXPECT_EQ(mismatch(truth, rasterize_bits(p, s, {.reference = true})), "");
}

double uniform(std::mt19937& g, double lo, double hi) {
  return lo + (hi - lo) * (static_cast<double>(g() >> 5) / 134217728.0);
}

Vec3 uniform3(std::mt19937& g, double lo, double hi) {
  return Vec3(uniform(g, lo, hi), uniform(g, lo, hi), uniform(g, lo, hi));
}

/// A primitive of `kind` with a random centre around `s`'s box (possibly partly outside it),
/// random size (from a fraction of a voxel to a good part of the grid) and rotation.
Primitive random_primitive(Primitive::Kind kind, const GridSpec& s, std::mt19937& g,
                           unsigned seed) {
  const Vec3 extent = s.h * Vec3(s.dims[0], s.dims[1], s.dims[2]);
  const Vec3 c = s.origin + extent.cwiseProduct(uniform3(g, -0.1, 1.1));
  const double scale = s.h * std::exp(uniform(g, std::log(0.3), std::log(14.0)));
  const Eigen::Matrix3d R = random_rotation(seed);
  switch (kind) {
    case Primitive::Kind::Ball:
      return make_ball(c, scale);
    case Primitive::Kind::Box:
      return make_box(c, scale * uniform3(g, 0.2, 1.0), R);
    case Primitive::Kind::Ellipsoid:
      return make_ellipsoid(c, scale * uniform3(g, 0.2, 1.0), R);
    case Primitive::Kind::Torus:
      return make_torus(c, scale, scale * uniform(g, 0.1, 0.9), R);
    case Primitive::Kind::Cylinder:
      return make_cylinder(c, scale * uniform(g, 0.2, 1.0), scale * uniform(g, 0.2, 1.0), R);
    case Primitive::Kind::HalfSpace:
      return make_halfspace(c, R.col(0));
  }
  return make_ball(c, scale);
}

constexpr Primitive::Kind kKinds[] = {Primitive::Kind::Ball,      Primitive::Kind::Box,
                                      Primitive::Kind::Ellipsoid, Primitive::Kind::Torus,
                                      Primitive::Kind::Cylinder,  Primitive::Kind::HalfSpace};

TEST(RasterSpans, RandomPrimitivesOfEveryKindMatchTheCentreRule) {
  const GridSpec grids[] = {{{37, 29, 33}, Vec3(-1.3, 0.7, 2.1), 0.07},
                            {{31, 41, 23}, Vec3(12.25, -7.5, 0.125), 0.25},
                            {{1, 17, 19}, Vec3(0.1, 0.2, 0.3), 0.1}};
  unsigned seed = 1;
  for (const GridSpec& s : grids)
    for (Primitive::Kind kind : kKinds) {
      std::mt19937 g(seed);
      for (int n = 0; n < 12; ++n, ++seed)
        expect_exact(random_primitive(kind, s, g, seed), s, "seed " + std::to_string(seed));
    }
}

TEST(RasterSpans, PrimitivesSmallerThanAVoxel) {
  const GridSpec s{{9, 11, 7}, Vec3(-0.45, 0.3, 1.0), 0.1};
  std::mt19937 g(7);
  for (int n = 0; n < 40; ++n) {
    const Vec3 c = s.origin + s.h * uniform3(g, 0.0, 8.0);
    const double r = s.h * uniform(g, 0.01, 0.6);
    const Eigen::Matrix3d R = random_rotation(100 + n);
    expect_exact(make_ball(c, r), s, "ball");
    expect_exact(make_box(c, r * uniform3(g, 0.2, 1.0), R), s, "box");
    expect_exact(make_ellipsoid(c, r * uniform3(g, 0.2, 1.0), R), s, "ellipsoid");
    expect_exact(make_cylinder(c, r, 0.5 * r, R), s, "cylinder");
    expect_exact(make_torus(c, r, 0.4 * r, R), s, "torus");
  }
  // Centred on a voxel centre: exactly that voxel.
  const Primitive dot = make_ball(s.world(Coord{4, 5, 3}), 1e-3 * s.h);
  expect_exact(dot, s, "dot");
  EXPECT_EQ(count(rasterize(dot, s)), 1u);
}

TEST(RasterSpans, BoundariesThroughVoxelCentres) {
  // h = 0.1 (not a power of two: 3h, centres and faces are all rounded) and h = 0.25 (exact).
  for (double h : {0.1, 0.25}) {
    const GridSpec s{{23, 21, 25}, Vec3(-1.1, 0.9, -2.3), h};
    const Vec3 c = s.world(Coord{11, 10, 12});
    const Vec3 half_voxel = s.world(Coord{11, 10, 12}) + Vec3(0.5, 0.5, 0.5) * h;
    // A ball of radius exactly 3h on a voxel centre: the six axis voxels at distance 3 are on
    // the sphere, and so are e.g. (2, 2, 1) offsets.
    expect_exact(make_ball(c, 3 * h), s, "ball 3h");
    expect_exact(make_ball(c, 5 * h), s, "ball 5h");  // (3, 4, 0) offsets on the sphere
    expect_exact(make_ball(half_voxel, std::sqrt(0.75) * h), s, "ball through 8 centres");
    // Boxes with faces on centre planes, axis-aligned and turned by quarter turns (rotation
    // matrices with ~1e-17 off-diagonal entries: faces within rounding of the centres).
    const Vec3 half = h * Vec3(4, 3, 5);
    expect_exact(make_box(c, half), s, "box");
    expect_exact(make_box(c + Vec3(0.5 * h, 0, 0), h * Vec3(3.5, 2, 1)), s, "box x+1/2");
    expect_exact(make_box(c, half, rotation(Vec3(0, 0, 1), std::numbers::pi / 2)), s, "box z90");
    expect_exact(make_box(c, half, rotation(Vec3(1, 0, 0), std::numbers::pi / 2)), s, "box x90");
    expect_exact(make_box(c, half, rotation(Vec3(0, 1, 0), std::numbers::pi)), s, "box y180");
    // A box turned 45° about z: its vertical edges and (for half = 2√2 h) faces pass through
    // centres along diagonals.
    expect_exact(make_box(c, h * Vec3(std::sqrt(8.0), std::sqrt(8.0), 3),
                          rotation(Vec3(0, 0, 1), std::numbers::pi / 4)),
                 s, "box z45");
    expect_exact(make_ellipsoid(c, h * Vec3(2, 3, 4)), s, "ellipsoid 2,3,4");
    expect_exact(
        make_ellipsoid(c, h * Vec3(2, 3, 4), rotation(Vec3(0, 1, 0), std::numbers::pi / 2)), s,
        "ellipsoid y90");
    expect_exact(make_cylinder(c, 3 * h, 4 * h), s, "cylinder");
    expect_exact(make_cylinder(c, 5 * h, 2 * h, rotation(Vec3(0, 1, 0), std::numbers::pi / 2)), s,
                 "cylinder along x");
    expect_exact(make_cylinder(c, 5 * h, 2 * h, rotation(Vec3(1, 0, 0), std::numbers::pi / 2)), s,
                 "cylinder along y");
    expect_exact(make_torus(c, 6 * h, 2 * h), s, "torus");
    expect_exact(make_torus(c, 6 * h, 3 * h, rotation(Vec3(1, 0, 0), std::numbers::pi / 2)), s,
                 "torus x90");
    expect_exact(make_torus(c, 6 * h, 3 * h, rotation(Vec3(0, 1, 0), std::numbers::pi / 2)), s,
                 "torus y90 (axis along the rows)");
    Primitive spindle = make_torus(c, 3 * h, 2 * h);  // make_torus wants major > minor
    spindle.size = h * Vec3(2, 3, 0);
    expect_exact(spindle, s, "spindle torus");
    expect_exact(make_halfspace(c, Vec3(0, 0, 1)), s, "half-space z");
    expect_exact(make_halfspace(c, Vec3(1, 0, 0)), s, "half-space x");
    expect_exact(make_halfspace(c, Vec3(-1, 0, 0)), s, "half-space -x");
    expect_exact(make_halfspace(c, Vec3(1, 1, 0)), s, "half-space diagonal");
    expect_exact(make_halfspace(c, Vec3(1, -2, 3)), s, "half-space (1,-2,3)");
  }
}

TEST(RasterSpans, GrazingRowsAndPartlyOutsideTheGrid) {
  const GridSpec s{{19, 17, 15}, Vec3(0.5, -0.25, 3.0), 0.125};
  // Spheres tangent to rows: the top row of a ball of radius 4h centred on a centre plane
  // touches a single centre; radii just above and below an exact tangency.
  const Vec3 c = s.world(Coord{9, 8, 7});
  for (double eps : {0.0, 1e-15, -1e-15, 1e-12, -1e-12, 1e-9})
    for (double r : {4.0, std::sqrt(17.0), std::sqrt(18.0)})
      expect_exact(make_ball(c, (r + eps) * s.h), s, "ball r/h=" + std::to_string(r + eps));
  // Centres outside the grid, primitives larger than the grid.
  expect_exact(make_ball(s.world(Coord{-3, 8, 7}), 6 * s.h), s, "ball off -x");
  expect_exact(make_ball(s.world(Coord{9, 20, 7}), 5 * s.h), s, "ball off +y");
  expect_exact(make_ball(c, 40 * s.h), s, "ball around the grid");
  expect_exact(make_box(c, Vec3(1, 1, 1) * 30 * s.h, random_rotation(3)), s, "box around");
  expect_exact(make_torus(s.world(Coord{0, 0, 0}), 10 * s.h, 4 * s.h, random_rotation(4)), s,
               "torus at a corner");
  expect_exact(make_cylinder(s.world(Coord{18, 8, 7}), 3 * s.h, 50 * s.h,
                             rotation(Vec3(0, 1, 0), std::numbers::pi / 2)),
               s, "cylinder through the grid along x");
  // Nothing in the grid.
  const Primitive away = make_ball(s.world(Coord{60, 8, 7}), 3 * s.h);
  expect_exact(away, s, "away");
  EXPECT_EQ(count(rasterize(away, s)), 0u);
}

TEST(RasterSpans, TwoSpheresSceneAtSixtyFour) {
  for (const Primitive& p : paper_two_spheres()) {
    const GridSpec s = fit_grid(p.bounds(), {.resolution = 64});
    expect_exact(p, s, p.name);
  }
  for (const Primitive& p : paper_two_cuboids()) {
    const GridSpec s = fit_grid(p.bounds(), {.resolution = 48});
    expect_exact(p, s, p.name);
  }
}

TEST(RasterSpans, EmptyGrids) {
  const Primitive b = make_ball(Vec3::Zero(), 1.0);
  for (const GridSpec& s :
       {GridSpec{{0, 4, 4}, Vec3::Zero(), 0.5}, GridSpec{{4, 0, 4}, Vec3::Zero(), 0.5}}) {
    EXPECT_EQ(rasterize(b, s).size(), 0u);
    EXPECT_EQ(rasterize_bits(b, s).size(), 0u);
  }
}

}  // namespace
}  // namespace vox
