// SPDX-License-Identifier: GPL-3.0-or-later
// Certified backend (own BVH, float predicates under a static error bound, CGAL fallback)
// against the Cgal backend (CGAL's AABB tree, the oracle): identical any-hit, closest-hit,
// first-hit, inside length, distance, exact visibility, depth images and TrueNormals queries on
// random and on deliberately degenerate configurations (rays along faces, through edges and
// vertices, segments ending on faces, points on triangles) of exactly representable meshes.

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>
#include <random>
#include <string>

#include "exact/bvh.hpp"
#include "exact/cell_grid.hpp"
#include "exact/certified.hpp"
#include "vox/exact/exact.hpp"
#include "vox/mesh/mesh.hpp"
#include "vox/mesh/primitive.hpp"
#include "vox/normals/normals.hpp"
#include "vox/surface/surface.hpp"
#include "vox/voxelize/voxelize.hpp"

namespace vox {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
using detail::Bvh;

bool same(double a, double b) {
  return std::memcmp(&a, &b, sizeof a) == 0;
}
bool same(const Vec3& a, const Vec3& b) {
  return same(a.x(), b.x()) && same(a.y(), b.y()) && same(a.z(), b.z());
}

struct Pair {
  MeshReference cert, cgal;
  explicit Pair(const SceneGeometry& g)
      : cert(g, MeshReferenceOptions{}),
        cgal(g, MeshReferenceOptions{.backend = ExactBackend::Cgal}) {}
};

int g_cgal_defects = 0;  ///< closest hits where CGAL's first_intersection is provably wrong

/// Compares every ray query of the two backends; returns the number of closest hits whose
/// triangle differs (allowed only on exact ties: same t, point, solid). One known CGAL defect
/// is tolerated and counted in g_cgal_defects: CGAL 5.5's intersection(Ray_3, Triangle_3) returns
/// a segment for a ray collinear with an edge that starts beyond that edge (the coplanar case,
/// "collinear_ordered(p,b,c) ? segment(b,c) : segment(p,c)"), and first_intersection calls it
/// on leaf triangles without any do_intersect test, so the Cgal backend may report a hit the
/// exact predicate denies; the Certified backend lists only triangles that do_intersect
/// accepts. Such a CGAL hit is recognised: the segment from the origin to it meets nothing.
int expect_same_ray(const Pair& p, const Vec3& o, const Vec3& d, double tmax,
                    const std::string& what) {
  EXPECT_EQ(p.cert.any_hit(o, d, tmax), p.cgal.any_hit(o, d, tmax)) << what;
  const auto a = p.cert.closest_hit(o, d, tmax), b = p.cgal.closest_hit(o, d, tmax);
  const bool cgal_defect = b && (!a || a->t > b->t) && !p.cgal.any_hit(o, d, b->t);
  if (cgal_defect) {
    ++g_cgal_defects;
    return 0;
  }
  EXPECT_EQ(a.has_value(), b.has_value())
      << what << " o " << o.transpose() << " d " << d.transpose() << " tmax " << tmax;
  int tie = 0;
  if (a && b) {
    EXPECT_EQ(a->solid, b->solid) << what;
    EXPECT_EQ(a->object, b->object) << what;
    if (a->triangle != b->triangle) {
      tie = 1;  // an exact tie: equal t (possibly 0 and −0) and point
      EXPECT_EQ(a->t, b->t) << what;
      EXPECT_EQ(a->point, b->point) << what;
    } else {
      EXPECT_TRUE(same(a->t, b->t)) << what << " t " << a->t << " vs " << b->t;
      EXPECT_TRUE(same(a->point, b->point)) << what;
      EXPECT_TRUE(same(a->normal, b->normal)) << what;
    }
  }
  if (std::isfinite(tmax) && tmax > 0) {
    const Vec3 e = o + tmax * d;
    const int solids = static_cast<int>(p.cgal.triangle_solid().back()) + 1;
    for (int only = -1; only < solids; ++only) {
      const auto x = p.cert.first_hit(o, e, only), y = p.cgal.first_hit(o, e, only);
      if (only < 0 && y && (!x || x->t > y->t) && !p.cgal.any_hit(o, e - o, y->t)) continue;
      EXPECT_EQ(x.has_value(), y.has_value()) << what << " only " << only;
      if (x && y) {
        EXPECT_EQ(x->t, y->t) << what << " only " << only;
        EXPECT_EQ(x->solid, y->solid) << what;
      }
    }
  }
  return tie;
}

void expect_same_solid_queries(const Pair& p, const Vec3& a, const Vec3& b,
                               const std::string& what) {
  const int solids = static_cast<int>(p.cgal.triangle_solid().back()) + 1;
  for (int s = 0; s < solids; ++s) {
    EXPECT_TRUE(same(p.cert.inside_length(s, a, b), p.cgal.inside_length(s, a, b))) << what;
    EXPECT_TRUE(same(p.cert.distance_to_solid(s, a, 0.5), p.cgal.distance_to_solid(s, a, 0.5)))
        << what;
  }
}

void expect_same_normals(const TrueNormals& x, const TrueNormals& y, int solid, const Vec3& p,
                         const std::string& what) {
  const auto a = x.query(solid, p), b = y.query(solid, p);
  EXPECT_TRUE(same(a.normal, b.normal)) << what;
  EXPECT_TRUE(same(a.closest, b.closest)) << what;
  EXPECT_TRUE(same(a.distance, b.distance)) << what;
  EXPECT_EQ(a.feature, b.feature) << what;
  EXPECT_EQ(a.ties, b.ties) << what;
}

/// Random rays (origins around `box`, some aimed inside it), half-lines and segments.
void random_rays(const Pair& p, const Eigen::AlignedBox3d& box, unsigned seed, int n) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> uni(-0.2, 1.2), len(0.05, 1.5);
  std::normal_distribution<double> gauss;
  const Vec3 lo = box.min(), ext = box.sizes();
  const auto in_box = [&] {
    return Vec3(lo + Vec3(uni(rng), uni(rng), uni(rng)).cwiseProduct(ext));
  };
  int ties = 0;
  const int defects_before = g_cgal_defects;
  for (int k = 0; k < n; ++k) {
    const Vec3 o = in_box();
    Vec3 d(gauss(rng), gauss(rng), gauss(rng));
    if (k % 2) d = in_box() - o;  // aimed at the objects
    d *= len(rng) * ext.norm() / d.norm();
    const double tmax = k % 3 == 0 ? kInf : len(rng);
    ties += expect_same_ray(p, o, d, tmax, "random ray " + std::to_string(k));
    if (k % 8 == 0) expect_same_solid_queries(p, o, o + d, "random segment " + std::to_string(k));
  }
  EXPECT_EQ(ties, 0) << "random rays should not tie exactly";
  EXPECT_EQ(g_cgal_defects, defects_before) << "random rays are never collinear with an edge";
}

void random_normals(const SceneGeometry& g, const Eigen::AlignedBox3d& box, unsigned seed, int n) {
  const TrueNormals cert(g), cgal(g, false, ExactBackend::Cgal);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> uni(-0.1, 1.1);
  for (int k = 0; k < n; ++k) {
    const Vec3 x = box.min() + Vec3(uni(rng), uni(rng), uni(rng)).cwiseProduct(box.sizes());
    for (int s = 0; s < static_cast<int>(g.solids.size()); ++s)
      expect_same_normals(cert, cgal, s, x, "normal query " + std::to_string(k));
  }
}

Eigen::AlignedBox3d box_of(const MeshReference& r) {
  return r.bounds();
}

// --- the BVH alone ------------------------------------------------------------------------

TEST(Bvh, LineTraversalVisitsEveryTriangleTheSegmentMeetsAndNearestFindsTheMinimum) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> uni(0, 1), small(-0.05, 0.05);
  std::vector<Bvh::Corners> tris;
  for (int t = 0; t < 500; ++t) {
    const Vec3 c(uni(rng), uni(rng), uni(rng));
    tris.push_back({c, c + Vec3(small(rng), small(rng), small(rng)),
                    c + Vec3(small(rng), small(rng), small(rng))});
  }
  const detail::Bvh bvh(tris);
  ASSERT_EQ(bvh.size(), tris.size());
  for (int k = 0; k < 300; ++k) {
    const Vec3 p(uni(rng), uni(rng), uni(rng)), q(uni(rng), uni(rng), uni(rng));
    std::vector<int> visited(tris.size(), 0);
    bvh.traverse_line(p, q, k % 2 == 1, [&](std::uint32_t t, const Bvh::Corners& c) {
      EXPECT_TRUE(same(c[0], tris[t][0]));
      ++visited[t];
      return false;
    });
    for (std::size_t t = 0; t < tris.size(); ++t) {
      EXPECT_LE(visited[t], 1);
      const auto ans =
          detail::certified::line_triangle(p, q, k % 2 == 1, tris[t][0], tris[t][1], tris[t][2]);
      if (ans == detail::certified::Answer::Hit) {
        EXPECT_EQ(visited[t], 1) << "dropped " << t;
      }
    }
    // Nearest: brute-force minimum of the same distance (to the corners' centroid here).
    const auto dist = [&](std::uint32_t, const Bvh::Corners& c) {
      return ((c[0] + c[1] + c[2]) / 3 - p).norm();
    };
    double best = kInf;
    for (const auto& c : tris) best = std::min(best, dist(0, c));
    std::vector<std::uint32_t> found{99};  // cleared by nearest
    bvh.nearest(p, 0.02, 0.1, dist, found);
    std::vector<std::uint32_t> expected;
    for (std::uint32_t t = 0; t < tris.size(); ++t)
      if (dist(t, tris[t]) <= best + 0.02) expected.push_back(t);
    EXPECT_EQ(found, expected);
  }
}

/// Two right triangles per unit square of [0, 8]² in z = 0.
std::vector<Bvh::Corners> lattice_triangles() {
  std::vector<Bvh::Corners> tris;
  for (int i = 0; i < 8; ++i)
    for (int j = 0; j < 8; ++j) {
      tris.push_back({Vec3(i, j, 0), Vec3(i + 1, j, 0), Vec3(i, j + 1, 0)});
      tris.push_back({Vec3(i + 1, j + 1, 0), Vec3(i, j + 1, 0), Vec3(i + 1, j, 0)});
    }
  return tris;
}

TEST(Bvh, NearestReturnsEveryExactTieLikeBruteForce) {
  // A lattice of right triangles in z = 0 (two per unit square); the distance is the one to the
  // nearest corner, so a point above a lattice vertex is exactly equidistant from every
  // triangle sharing that vertex (up to 6), one above an edge midpoint from the 2 (or 4)
  // triangles having one of its ends. Margin 0 is valid: the corner distance is never below the
  // box distance. Oracle: brute force over all triangles; slack 0 (ties only) and 0.3.
  const std::vector<Bvh::Corners> tris = lattice_triangles();
  const detail::Bvh bvh(tris);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> uni(-1, 9);
  std::vector<Vec3> points;
  for (int i = 0; i <= 8; ++i)
    for (int j = 0; j <= 8; ++j) {
      points.emplace_back(i, j, 0.25 * (1 + (i + j) % 3));
      points.emplace_back(i + 0.5, j, 0.5);
    }
  for (int k = 0; k < 200; ++k) points.emplace_back(uni(rng), uni(rng), uni(rng) - 4);
  for (const Vec3& p : points)
    for (const double slack : {0.0, 0.3}) {
      const auto dist = [&](std::uint32_t, const Bvh::Corners& c) {
        return std::min({(c[0] - p).norm(), (c[1] - p).norm(), (c[2] - p).norm()});
      };
      double best = kInf;
      for (const auto& c : tris) best = std::min(best, dist(0, c));
      std::vector<std::uint32_t> expected;
      for (std::uint32_t t = 0; t < tris.size(); ++t)
        if (dist(t, tris[t]) <= best + slack) expected.push_back(t);
      std::vector<std::uint32_t> found;
      bvh.nearest(p, slack, 0.0, dist, found);
      EXPECT_EQ(found, expected) << p.transpose() << " slack " << slack;
    }
}

// --- the cell grid (nearest searches near the mesh) ----------------------------------------

/// Brute force of Bvh::nearest's contract: every triangle within best + slack.
template <class Dist>
std::vector<std::uint32_t> brute_nearest(const std::vector<Bvh::Corners>& tris, double slack,
                                         Dist&& dist) {
  double best = kInf;
  for (std::uint32_t t = 0; t < tris.size(); ++t) best = std::min(best, dist(t, tris[t]));
  std::vector<std::uint32_t> expected;
  for (std::uint32_t t = 0; t < tris.size(); ++t)
    if (dist(t, tris[t]) <= best + slack) expected.push_back(t);
  return expected;
}

TEST(CellGrid, NearestEqualsBruteForceNearTheMeshAndDefersFarFromIt) {
  // Two random soups of small triangles queried in turn (the search's per-thread seed then
  // comes from the other grid): near a triangle the grid must answer, and every answer, near or
  // far, must be brute force's. Distance: to the nearest corner (never below the box distance,
  // so margin 0 is valid).
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> uni(0, 1), small(-0.03, 0.03), jitter(-0.01, 0.01);
  std::vector<Bvh::Corners> soups[2];
  for (auto& tris : soups)
    for (int t = 0; t < 800; ++t) {
      const Vec3 c(uni(rng), uni(rng), 0.5 * uni(rng));
      tris.push_back({c, c + Vec3(small(rng), small(rng), small(rng)),
                      c + Vec3(small(rng), small(rng), small(rng))});
    }
  const detail::CellGrid grids[2] = {detail::CellGrid(soups[0]), detail::CellGrid(soups[1])};
  ASSERT_FALSE(grids[0].empty());
  ASSERT_GT(grids[0].num_cells(), 64u);
  int near_answered = 0, near = 0, far_answered = 0;
  for (int k = 0; k < 4000; ++k) {
    const int g = k % 2;
    const auto& tris = soups[g];
    const bool is_near = k % 4 < 2;
    const Vec3 p =
        is_near ? Vec3(tris[(k * 7) % tris.size()][1] + Vec3(jitter(rng), jitter(rng), jitter(rng)))
                : Vec3(2.5 * uni(rng) - 0.75, 2.5 * uni(rng) - 0.75, uni(rng) - 0.25);
    const double slack = k % 3 == 0 ? 0.01 : 0.0;
    const auto dist = [&](std::uint32_t, const Bvh::Corners& c) {
      return std::min({(c[0] - p).norm(), (c[1] - p).norm(), (c[2] - p).norm()});
    };
    std::vector<std::uint32_t> found{12345};
    const bool answered = grids[g].nearest(p, slack, 0.0, dist, found);
    near += is_near;
    near_answered += is_near && answered;
    far_answered += !is_near && answered;
    if (answered) {
      EXPECT_EQ(found, brute_nearest(tris, slack, dist)) << p.transpose();
    }
  }
  EXPECT_EQ(near_answered, near) << "a point next to a triangle is always answered";
  EXPECT_GT(far_answered, 0) << "some far points inside the grid are answered too";
}

TEST(CellGrid, ExactTiesOnCellFacesAndAFlatMeshMatchBruteForce) {
  // The lattice of NearestReturnsEveryExactTieLikeBruteForce: flat (one cell thick), cell edge
  // 1 (every triangle's extent), so points above lattice vertices and edge midpoints lie exactly
  // on cell faces and are exactly equidistant from several triangles.
  const std::vector<Bvh::Corners> tris = lattice_triangles();
  const detail::CellGrid grid(tris);
  ASSERT_FALSE(grid.empty());
  EXPECT_EQ(grid.cell_size(), 1.0);
  int answered = 0, total = 0;
  for (int i = 0; i <= 8; ++i)
    for (int j = 0; j <= 8; ++j)
      for (const Vec3& p : {Vec3(i, j, 0.25), Vec3(i + 0.5, j, 0.1), Vec3(i, j, 0.0)})
        for (const double slack : {0.0, 0.3}) {
          const auto dist = [&](std::uint32_t, const Bvh::Corners& c) {
            return std::min({(c[0] - p).norm(), (c[1] - p).norm(), (c[2] - p).norm()});
          };
          std::vector<std::uint32_t> found;
          ++total;
          if (!grid.nearest(p, slack, 0.0, dist, found)) continue;
          ++answered;
          EXPECT_EQ(found, brute_nearest(tris, slack, dist)) << p.transpose();
        }
  EXPECT_GT(answered, total * 9 / 10);
}

TEST(CellGrid, AHugeTriangleAmongSmallOnesLeavesTheGridEmpty) {
  // One triangle spanning the whole box would be listed in every cell: the grid refuses (every
  // search defers to the BVH) rather than grow past 32 entries per triangle.
  std::vector<Bvh::Corners> tris = {{Vec3(0, 0, 0), Vec3(100, 0, 100), Vec3(0, 100, 100)}};
  for (int t = 0; t < 50; ++t) {
    const Vec3 c(2 * t, t, 50);
    tris.push_back({c, c + Vec3(0.1, 0, 0), c + Vec3(0, 0.1, 0)});
  }
  const detail::CellGrid grid(tris);
  EXPECT_TRUE(grid.empty());
  std::vector<std::uint32_t> found;
  EXPECT_FALSE(grid.nearest(
      Vec3(1, 1, 1), 0, 0, [](std::uint32_t, const Bvh::Corners&) { return 0.0; }, found));
  EXPECT_TRUE(detail::CellGrid().empty());
}

TEST(Bvh, ZeroDirectionComponentsAndAxisRaysNeverDropACandidate) {
  // A unit-lattice of axis-aligned squares; rays along the axes from lattice points.
  std::vector<Bvh::Corners> tris;
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 6; ++j)
      tris.push_back({Vec3(i, j, 2), Vec3(i + 1, j, 2), Vec3(i, j + 1, 2)});
  const detail::Bvh bvh(tris);
  for (int i = 0; i <= 6; ++i)
    for (int j = 0; j <= 6; ++j) {
      std::vector<int> seen(tris.size(), 0);
      bvh.traverse_line(Vec3(i, j, 0), Vec3(i, j, 1), true, [&](std::uint32_t t, const auto&) {
        seen[t] = 1;
        return false;
      });
      for (std::size_t t = 0; t < tris.size(); ++t) {
        const int ti = static_cast<int>(t) / 6, tj = static_cast<int>(t) % 6;
        // The closed triangle contains (i, j, 2) iff it is one of its corners' lattice cells.
        const bool contains =
            (i == ti || i == ti + 1) && (j == tj || j == tj + 1) && (i - ti) + (j - tj) <= 1;
        if (contains) {
          EXPECT_EQ(seen[t], 1) << i << " " << j << " " << t;
        }
      }
    }
}

TEST(Certified, DecidesGenericCasesAndDefersDegenerateOnes) {
  using detail::certified::Answer;
  using detail::certified::line_triangle;
  const Vec3 a(0, 0, 0), b(1, 0, 0), c(0, 1, 0);
  EXPECT_EQ(line_triangle(Vec3(0.2, 0.2, 1), Vec3(0.2, 0.2, -1), false, a, b, c), Answer::Hit);
  EXPECT_EQ(line_triangle(Vec3(0.2, 0.2, 1), Vec3(0.2, 0.2, 0.5), false, a, b, c), Answer::Miss);
  EXPECT_EQ(line_triangle(Vec3(0.2, 0.2, 1), Vec3(0.2, 0.2, 0.5), true, a, b, c), Answer::Hit);
  EXPECT_EQ(line_triangle(Vec3(0.2, 0.2, 1), Vec3(0.2, 0.2, 2), true, a, b, c), Answer::Miss);
  EXPECT_EQ(line_triangle(Vec3(2, 2, 1), Vec3(2, 2, -1), false, a, b, c), Answer::Miss);
  // Degenerate: through an edge, a vertex, ending on the plane, lying in the plane.
  EXPECT_EQ(line_triangle(Vec3(0.5, 0, 1), Vec3(0.5, 0, -1), false, a, b, c), Answer::Unknown);
  EXPECT_EQ(line_triangle(Vec3(0, 0, 1), Vec3(0, 0, -1), false, a, b, c), Answer::Unknown);
  EXPECT_EQ(line_triangle(Vec3(0.2, 0.2, 1), Vec3(0.2, 0.2, 0), false, a, b, c), Answer::Unknown);
  EXPECT_EQ(line_triangle(Vec3(-1, 0.2, 0), Vec3(2, 0.2, 0), true, a, b, c), Answer::Unknown);
  // Parallel half-line above the plane: p and q at the same height.
  EXPECT_EQ(line_triangle(Vec3(0.2, 0.2, 1), Vec3(0.3, 0.2, 1), true, a, b, c), Answer::Unknown);
}

// --- the two backends ---------------------------------------------------------------------

/// Exactly representable boxes: integer and half-integer corners (apart: where solids touch,
/// CGAL's choice among exactly tied solids is its traversal order).
SceneGeometry lattice_boxes() {
  SceneGeometry g;
  g.solids.push_back({"cube", box_mesh(Vec3(0, 0, 0), Vec3(1, 1, 1))});
  g.solids.push_back({"slab", box_mesh(Vec3(3, 0.5, 0), Vec3(1.5, 0.5, 0.5))});
  g.solids.push_back({"bar", box_mesh(Vec3(0, 0, 3), Vec3(0.5, 2, 0.5))});
  g.solid_of = {-1, 0, 1, 2};
  return g;
}

TEST(CertifiedBackend, DegenerateRaysOnLatticeBoxesMatchCgal) {
  const SceneGeometry g = lattice_boxes();
  const Pair p(g);
  p.cert.reset_certified_stats();
  int rays = 0, ties = 0;
  // Origins on the half-integer lattice, integer directions: rays along faces, through edges
  // and vertices, segments ending exactly on faces, edges and vertices.
  for (int x = -6; x <= 8; x += 2)
    for (int y = -4; y <= 4; y += 2)
      for (int z = -4; z <= 8; z += 3)
        for (int dx = -1; dx <= 1; ++dx)
          for (int dy = -1; dy <= 1; ++dy)
            for (int dz = -2; dz <= 2; ++dz) {
              if (dx == 0 && dy == 0 && dz == 0) continue;
              if ((x + y + z + dx + dy + dz) % 3 != 0) continue;  // a third of them
              const Vec3 o(0.5 * x, 0.5 * y, 0.5 * z), d(dx, dy, dz);
              const double tmax = (x + z) % 4 == 0 ? kInf : 0.5 * ((y + 6) % 5 + 1);
              ties += expect_same_ray(p, o, d, tmax, "lattice ray " + std::to_string(rays));
              if (rays % 5 == 0)
                expect_same_solid_queries(p, o, o + 2 * d,
                                          "lattice segment " + std::to_string(rays));
              ++rays;
            }
  const auto st = p.cert.certified_stats();
  EXPECT_GT(rays, 1000);
  EXPECT_GT(st.fallbacks, 0u) << "the exact fallback must be exercised";
  EXPECT_GT(st.tests, st.fallbacks);
  RecordProperty("ties", ties);
  std::printf("lattice: %d rays, %llu tests, %llu fallbacks, %d exact ties, %d CGAL defects\n",
              rays, static_cast<unsigned long long>(st.tests),
              static_cast<unsigned long long>(st.fallbacks), ties, g_cgal_defects);
  EXPECT_EQ(p.cgal.certified_stats().tests, 0u);
}

TEST(CertifiedBackend, NormalsOnLatticeBoxesMatchCgalOnTrianglesEdgesAndVertices) {
  const SceneGeometry g = lattice_boxes();
  const TrueNormals cert(g), cgal(g, false, ExactBackend::Cgal);
  int n = 0;
  // Points on faces, edges and vertices, inside on bisectors (ties), outside near edges.
  for (int x = -5; x <= 9; ++x)
    for (int y = -6; y <= 6; ++y)
      for (int z = -4; z <= 9; ++z)
        for (int s = 0; s < 3; ++s) {
          if ((x + 2 * y + 3 * z + s) % 4 != 0) continue;
          expect_same_normals(cert, cgal, s, Vec3(0.5 * x, 0.5 * y, 0.5 * z),
                              "lattice point " + std::to_string(n++));
        }
  EXPECT_GT(n, 1000);
}

// Coordinates beyond ±2^99 (possible overflow): the float filter must step aside (every
// decision exact); tiny ones (2^-250, still free of underflow in orient3d): the answers match.
TEST(CertifiedBackend, HugeAndTinyCoordinatesFallBackToTheExactPredicate) {
  for (const double scale : {0x1p110, 0x1p-250}) {
    SceneGeometry g = lattice_boxes();
    for (auto& s : g.solids) std::get<TriangleMesh>(s.solid).V *= scale;  // exact: powers of 2
    const Pair p(g);
    p.cert.reset_certified_stats();
    std::mt19937 rng(3);
    std::uniform_int_distribution<int> coord(-8, 8), dir(-2, 2);
    for (int k = 0; k < 300; ++k) {
      const Vec3 o = scale * Vec3(0.5 * coord(rng), 0.5 * coord(rng), 0.5 * coord(rng));
      const Vec3 d = scale * Vec3(dir(rng), dir(rng), dir(rng) + 0.25);
      expect_same_ray(p, o, d, k % 2 ? kInf : 1.5, "scaled ray " + std::to_string(k));
    }
    const auto st = p.cert.certified_stats();
    EXPECT_GT(st.tests, 0u);
    if (scale > 1) {
      EXPECT_EQ(st.fallbacks, st.tests) << "scale " << scale;
    }
  }
}

SceneGeometry mixed_meshes() {
  SceneGeometry g;
  g.solids.push_back({"sphere", icosphere(Vec3(0.3, 0.4, 0.5), 0.2, 3)});
  g.solids.push_back(
      {"box", box_mesh(Vec3(0.7, 0.6, 0.4), Vec3(0.1, 0.2, 0.15), rotation(Vec3(1, 2, 3), 0.7))});
  g.solids.push_back({"torus", torus_mesh(Vec3(0.5, 0.5, 0.8), 0.2, 0.06, 12, 8)});
  g.solid_of = {-1, 0, 1, 2};
  return g;
}

TEST(CertifiedBackend, RandomRaysOnMeshesMatchCgalAndFloatsDecideAlmostAll) {
  const SceneGeometry g = mixed_meshes();
  const Pair p(g);
  p.cert.reset_certified_stats();
  random_rays(p, box_of(p.cgal), 2024, 1500);
  const auto st = p.cert.certified_stats();
  EXPECT_GT(st.tests, 10000u);
  EXPECT_LT(static_cast<double>(st.fallbacks), 1e-3 * static_cast<double>(st.tests));
  random_normals(g, box_of(p.cgal), 99, 1500);
}

TEST(CertifiedBackend, RandomTriangleSoupMatchesCgal) {
  std::mt19937 rng(31);
  std::uniform_real_distribution<double> uni(0, 1), small(-0.15, 0.15);
  TriangleMesh soup;
  const int nf = 400;
  soup.V.resize(3 * nf, 3);
  soup.F.resize(nf, 3);
  for (int f = 0; f < nf; ++f) {
    const Vec3 c(uni(rng), uni(rng), uni(rng));
    for (int i = 0; i < 3; ++i) {
      // Every tenth triangle with a corner on a coarse lattice (shared coordinates).
      const Vec3 v = f % 10 == 0 ? Vec3(std::round(4 * c.x()) / 4, std::round(4 * c.y()) / 4,
                                        std::round(4 * c.z()) / 4 + 0.125 * i)
                                 : Vec3(c + Vec3(small(rng), small(rng), small(rng)));
      soup.V.row(3 * f + i) = v.transpose();
      soup.F(f, i) = 3 * f + i;
    }
  }
  SceneGeometry g;
  g.solids.push_back({"soup", soup});
  g.solid_of = {-1, 0};
  const Pair p(g);
  random_rays(p, box_of(p.cgal), 5, 1500);
  random_normals(g, box_of(p.cgal), 6, 1000);
}

/// Exact visibility and depth images of a voxelized scene, both backends, bit for bit.
void expect_same_images(const std::vector<SceneInput>& inputs, int res) {
  const GridSpec spec = fit_grid(bounds(inputs), {.resolution = res});
  auto vz = voxelize_scene(inputs, spec, {});
  const SceneGeometry geometry = SceneGeometry::from(inputs, vz.report);
  const ClassifiedScene scene = classify(std::move(vz.scene), Border::Six);
  const SurfacePoints points = surface_points(scene);
  const Pair p(geometry);
  const Vec3 mid = spec.world(Vec3(res / 2.0, res / 2.0, res / 2.0));
  for (const Camera& cam :
       {Camera::orthographic(Vec3(0, 0, -1)), Camera::orthographic(Vec3(0.3, -0.5, -0.8)),
        Camera::perspective(mid + Vec3(0.4, 0.3, 2.5), mid)}) {
    EXPECT_EQ(p.cert.exact_visible(scene, points, cam), p.cgal.exact_visible(scene, points, cam));
    const ImageFrame frame = default_frame(spec, cam, 1.5);
    const DepthImage a = render_depth_mesh(p.cert, cam, frame),
                     b = render_depth_mesh(p.cgal, cam, frame);
    ASSERT_EQ(a.depth.size(), b.depth.size());
    EXPECT_EQ(0, std::memcmp(a.depth.data(), b.depth.data(), a.depth.size() * sizeof(float)));
    EXPECT_EQ(a.object, b.object);
  }
}

TEST(CertifiedBackend, ExactVisibilityAndDepthImagesMatchCgalBitForBit) {
  std::vector<SceneInput> in;
  for (auto& prim : paper_two_spheres()) in.push_back({prim.name, prim});
  expect_same_images(in, 48);
  // Axis-aligned boxes seen along the axes: pixel rays along faces and through edges.
  std::vector<SceneInput> boxes;
  boxes.push_back({"a", box_mesh(Vec3(0, 0, 0), Vec3(1, 1, 1))});
  boxes.push_back({"b", box_mesh(Vec3(2.5, 0, 0), Vec3(1, 1, 1))});
  expect_same_images(boxes, 24);
}

TEST(CertifiedBackend, SharedMeshesMatchCgal) {
  const std::filesystem::path dir = VOX_SHARED_MESHES;
  int done = 0;
  for (const char* name : {"sphere.obj", "torus.obj", "cube.obj", "spot.obj", "u_notch.off"}) {
    const auto path = dir / name;
    if (!std::filesystem::exists(path)) continue;
    SceneGeometry g;
    g.solids.push_back({name, read_mesh(path)});
    g.solid_of = {-1, 0};
    const Pair p(g);
    random_rays(p, box_of(p.cgal), 77, 300);
    random_normals(g, box_of(p.cgal), 78, 300);
    ++done;
  }
  if (done == 0) GTEST_SKIP() << "no shared meshes under " << dir;
}

}  // namespace
}  // namespace vox
