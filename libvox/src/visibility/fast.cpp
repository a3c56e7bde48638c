// SPDX-License-Identifier: GPL-3.0-or-later
// The fast visibility path (DESIGN.md: "an optimized traversal must return exactly what the
// plain one returns"). Same rays (the DiscreteRay walks, or for orthographic cameras a table
// recorded from one DiscreteRay), same decisions, same step counts as the reference in
// visibility.cpp; faster because
//  - labels live in 8^3 bricks: empty and full bricks are one table entry, mixed bricks two
//    512-bit masks (cache-resident even at 512^3), and the normal of a surface voxel is found
//    by a popcount rank instead of a binary search;
//  - an empty brick is passed in one jump along the same discrete ray (table index arithmetic
//    for orthographic rays, integer DDA steps without memory reads otherwise);
//  - once a ray has left the bounding box of all object voxels nothing can stop it: the rest
//    of the ray is only counted (steps), not read.

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <bit>
#include <climits>
#include <optional>
#include <type_traits>

#include "ray/ray_walk.hpp"
#include "visibility/accel.hpp"
#include "visibility/detail.hpp"
#include "vox/core/progress.hpp"
#include "vox/visibility/visibility.hpp"

namespace vox {
namespace {

using Layout = detail::AccelLayout;
using MixedBrick = Layout::MixedBrick;
constexpr int kB = Layout::kBrick;
constexpr int kBits = Layout::kBrickBits;

/// 8 labels packed 2 bits each (label n in bits 2n, 2n+1) -> surface and inside bytes.
inline void split8(std::uint32_t chunk, std::uint8_t& surface, std::uint8_t& inside) {
  auto compress = [](std::uint32_t x) {  // bits 0,2,4,..,14 -> bits 0..7
    x &= 0x5555u;
    x = (x | (x >> 1)) & 0x3333u;
    x = (x | (x >> 2)) & 0x0f0fu;
    x = (x | (x >> 4)) & 0x00ffu;
    return static_cast<std::uint8_t>(x);
  };
  const std::uint32_t lo = chunk & 0x5555u, hi = (chunk >> 1) & 0x5555u;
  surface = compress(lo & ~hi);
  inside = compress(hi & ~lo);
}

/// n <= 8 labels of a LabelGrid2 starting at linear index idx, packed as split8 expects.
inline std::uint32_t chunk_packed(const Words& w, std::size_t idx, int n) {
  const std::size_t wi = idx >> 5;
  const unsigned sh = 2 * static_cast<unsigned>(idx & 31);
  std::uint64_t v = w[wi] >> sh;
  if (sh > 48 && wi + 1 < w.size()) v |= w[wi + 1] << (64 - sh);
  return static_cast<std::uint32_t>(v & ((std::uint64_t{1} << (2 * n)) - 1));
}

inline std::uint32_t chunk_dense(const std::vector<Label>& l, std::size_t idx, int n) {
  std::uint32_t v = 0;
  for (int t = 0; t < n; ++t) v |= static_cast<std::uint32_t>(l[idx + t]) << (2 * t);
  return v;
}

/// empty_reach's octant of a ray moving with these signs per axis (0: either).
inline int octant_of(const int sign[3]) {
  return (sign[0] < 0 ? 1 : 0) | (sign[1] < 0 ? 2 : 0) | (sign[2] < 0 ? 4 : 0);
}

inline std::size_t brick_id(const std::array<int, 3>& nb, int x, int y, int z) {
  return static_cast<std::size_t>(x >> kBits) +
         static_cast<std::size_t>(nb[0]) *
             (static_cast<std::size_t>(y >> kBits) +
              static_cast<std::size_t>(nb[1]) * static_cast<std::size_t>(z >> kBits));
}

}  // namespace

// ---- construction ---------------------------------------------------------------------------

template <class Chunk>
static void build_bricks(const GridSpec& spec, const Chunk& chunk, std::array<int, 3>& nb,
                         std::vector<std::uint32_t>& table, std::vector<MixedBrick>& mixed,
                         Coord& lo, Coord& hi) {
  const int n[3] = {spec.dims[0], spec.dims[1], spec.dims[2]};
  for (int a = 0; a < 3; ++a) nb[a] = (n[a] + kB - 1) / kB;
  lo = {INT_MAX, INT_MAX, INT_MAX};
  hi = {INT_MIN, INT_MIN, INT_MIN};
  table.assign(static_cast<std::size_t>(nb[0]) * nb[1] * nb[2], Layout::kEmptyBrick);
  struct Slab {
    std::vector<std::pair<std::size_t, MixedBrick>> mixed;
    Coord lo{INT_MAX, INT_MAX, INT_MAX}, hi{INT_MIN, INT_MIN, INT_MIN};
  };
  std::vector<Slab> slabs(static_cast<std::size_t>(nb[2]));
  tbb::parallel_for(0, nb[2], [&](int bz) {
    Slab& slab = slabs[static_cast<std::size_t>(bz)];
    std::vector<MixedBrick> tmp(static_cast<std::size_t>(nb[0]));
    std::vector<int> inside_count(static_cast<std::size_t>(nb[0]));
    std::vector<int> occ_count(static_cast<std::size_t>(nb[0]));
    const int z0 = bz * kB, z1 = std::min(z0 + kB, n[2]);
    for (int by = 0; by < nb[1]; ++by) {
      const int y0 = by * kB, y1 = std::min(y0 + kB, n[1]);
      for (auto& t : tmp) t = MixedBrick{};
      std::fill(inside_count.begin(), inside_count.end(), 0);
      std::fill(occ_count.begin(), occ_count.end(), 0);
      for (int z = z0; z < z1; ++z)
        for (int y = y0; y < y1; ++y) {
          const std::size_t row = spec.linear({0, y, z});
          for (int bx = 0; bx < nb[0]; ++bx) {
            const int x0 = bx * kB, w = std::min(kB, n[0] - x0);
            const std::uint32_t c = chunk(row + static_cast<std::size_t>(x0), w);
            if (c == 0) continue;
            std::uint8_t s = 0, in = 0;
            split8(c, s, in);
            const unsigned sh = static_cast<unsigned>(kB * (y - y0));
            tmp[bx].surface[z - z0] |= std::uint64_t{s} << sh;
            tmp[bx].inside[z - z0] |= std::uint64_t{in} << sh;
            inside_count[bx] += std::popcount(in);
            const unsigned occ = s | in;
            if (occ == 0) continue;
            occ_count[bx] += std::popcount(occ);
            slab.lo = {std::min(slab.lo.i, x0 + std::countr_zero(occ)), std::min(slab.lo.j, y),
                       std::min(slab.lo.k, z)};
            slab.hi = {std::max(slab.hi.i, x0 + 31 - std::countl_zero(occ)), std::max(slab.hi.j, y),
                       std::max(slab.hi.k, z)};
          }
        }
      for (int bx = 0; bx < nb[0]; ++bx) {
        if (occ_count[bx] == 0) continue;
        const int cells = std::min(kB, n[0] - bx * kB) * (y1 - y0) * (z1 - z0);
        const std::size_t id = brick_id(nb, bx * kB, y0, z0);
        if (inside_count[bx] == cells) {
          table[id] = Layout::kFullBrick;
        } else {
          slab.mixed.emplace_back(id, tmp[bx]);
        }
      }
    }
  });
  std::size_t total = 0;
  for (const auto& s : slabs) total += s.mixed.size();
  mixed.clear();
  mixed.reserve(total);
  std::uint32_t base = 0;
  for (auto& s : slabs) {
    for (auto& [id, m] : s.mixed) {
      table[id] = Layout::kFirstSlot + static_cast<std::uint32_t>(mixed.size());
      m.base = base;
      std::uint32_t r = 0;
      for (int w = 0; w < kB; ++w) {
        m.rank[w] = static_cast<std::uint16_t>(r);
        r += static_cast<std::uint32_t>(std::popcount(m.surface[w]));
      }
      base += r;
      mixed.push_back(m);
    }
    for (int a = 0; a < 3; ++a) lo[a] = std::min(lo[a], s.lo[a]), hi[a] = std::max(hi[a], s.hi[a]);
  }
  if (lo.i > hi.i) lo = {0, 0, 0}, hi = {-1, -1, -1};  // no object voxel
}

/// empty_reach for octant o: r(b) = 0 for a non-empty brick, else 1 + the smallest r of its 7
/// neighbours b + (σ0·e0, σ1·e1, σ2·e2), e ∈ {0,1}^3 \ {0} (outside the grid: the cap), capped:
/// the 3D form of the largest-empty-square recurrence, swept from the far corner of the octant.
static std::vector<std::uint8_t> empty_reach_of(const std::vector<std::uint32_t>& table,
                                                const std::array<int, 3>& nb, int o, int cap) {
  std::vector<std::uint8_t> r(table.size());
  const int sigma[3] = {(o & 1) ? -1 : 1, (o & 2) ? -1 : 1, (o & 4) ? -1 : 1};
  auto at = [&](int x, int y, int z) -> int {
    if (x < 0 || y < 0 || z < 0 || x >= nb[0] || y >= nb[1] || z >= nb[2]) return cap;
    return r[static_cast<std::size_t>(x) +
             static_cast<std::size_t>(nb[0]) *
                 (static_cast<std::size_t>(y) + static_cast<std::size_t>(nb[1]) * z)];
  };
  // Visit each axis from the end σ points to, so the neighbours are done first.
  for (int zi = 0; zi < nb[2]; ++zi) {
    const int z = sigma[2] > 0 ? nb[2] - 1 - zi : zi;
    for (int yi = 0; yi < nb[1]; ++yi) {
      const int y = sigma[1] > 0 ? nb[1] - 1 - yi : yi;
      for (int xi = 0; xi < nb[0]; ++xi) {
        const int x = sigma[0] > 0 ? nb[0] - 1 - xi : xi;
        const std::size_t id =
            static_cast<std::size_t>(x) +
            static_cast<std::size_t>(nb[0]) *
                (static_cast<std::size_t>(y) + static_cast<std::size_t>(nb[1]) * z);
        if (table[id] != Layout::kEmptyBrick) {
          r[id] = 0;
          continue;
        }
        const int x1 = x + sigma[0], y1 = y + sigma[1], z1 = z + sigma[2];
        const int m = std::min({at(x1, y, z), at(x, y1, z), at(x, y, z1), at(x1, y1, z),
                                at(x1, y, z1), at(x, y1, z1), at(x1, y1, z1)});
        r[id] = static_cast<std::uint8_t>(std::min(m + 1, cap));
      }
    }
  }
  return r;
}

/// ahead_boxes (see AccelLayout): per axis the boxes of each brick layer's non-empty bricks
/// (clipped to the objects' box), then their running unions from either end.
static void build_ahead(Layout& L) {
  using Box = Layout::Box;
  auto join = [](Box& into, const Box& b) {
    if (b.lo.i > b.hi.i) return;
    if (into.lo.i > into.hi.i) {
      into = b;
      return;
    }
    for (int a = 0; a < 3; ++a)
      into.lo[a] = std::min(into.lo[a], b.lo[a]), into.hi[a] = std::max(into.hi[a], b.hi[a]);
  };
  for (int a = 0; a < 3; ++a) {
    std::vector<Box> layer(static_cast<std::size_t>(L.nb[a]));
    for (int bz = 0; bz < L.nb[2]; ++bz)
      for (int by = 0; by < L.nb[1]; ++by)
        for (int bx = 0; bx < L.nb[0]; ++bx) {
          if (L.bricks[brick_id(L.nb, bx * kB, by * kB, bz * kB)] == Layout::kEmptyBrick) continue;
          const int b[3] = {bx, by, bz};
          Box cube;
          for (int c = 0; c < 3; ++c) {
            cube.lo[c] = std::max(b[c] * kB, L.lo[c]);
            cube.hi[c] = std::min(b[c] * kB + kB - 1, L.hi[c]);
          }
          join(layer[static_cast<std::size_t>(b[a])], cube);
        }
    const int n = L.spec.dims[a];
    auto& up = L.ahead_boxes[static_cast<std::size_t>(2 * a)];
    auto& down = L.ahead_boxes[static_cast<std::size_t>(2 * a + 1)];
    up.assign(static_cast<std::size_t>(n), Box{});
    down.assign(static_cast<std::size_t>(n), Box{});
    Box acc;
    for (int c = n - 1; c >= 0; --c) {
      if ((c & (kB - 1)) == kB - 1 || c == n - 1)
        join(acc, layer[static_cast<std::size_t>(c >> kBits)]);
      up[static_cast<std::size_t>(c)] = acc;
    }
    acc = Box{};
    for (int c = 0; c < n; ++c) {
      if ((c & (kB - 1)) == 0) join(acc, layer[static_cast<std::size_t>(c >> kBits)]);
      down[static_cast<std::size_t>(c)] = acc;
    }
  }
}

/// What both constructors share once the bricks are built: the surface-point permutation (and
/// the checks on `points`), the empty reach per octant, and the dilated occupancy for mixed rays.
static void build_common(Layout& L, const SurfacePoints& points,
                         const VisibilityAccelOptions& options) {
  std::size_t surfaces = 0;
  for (const auto& m : L.mixed)
    surfaces += static_cast<std::size_t>(m.rank[kB - 1] + std::popcount(m.surface[kB - 1]));
  if (points.size() != surfaces)
    throw InvalidInput("visibility: " + std::to_string(points.size()) +
                       " surface points given, the labels have " + std::to_string(surfaces) +
                       " surface voxels");
  tbb::parallel_for(
      0, 8, [&](int o) { L.reach[o] = empty_reach_of(L.bricks, L.nb, o, Layout::kMaxReach); });
  build_ahead(L);
  L.perm.assign(surfaces, -1);
  std::size_t prev = 0;
  for (std::size_t n = 0; n < points.size(); ++n) {
    const Coord c = points.points[n];
    if (!L.spec.contains(c)) throw InvalidInput("visibility: surface point outside the grid");
    const std::size_t lin = L.spec.linear(c);
    if (n > 0 && lin <= prev)
      throw InvalidInput("visibility: surface points must be in increasing linear order");
    prev = lin;
    const std::int32_t slot = L.rank_of(c);
    if (slot < 0) throw InvalidInput("visibility: a given surface point is not a surface voxel");
    L.perm[static_cast<std::size_t>(slot)] = static_cast<std::int32_t>(n);
  }
  if (options.mixed_rays) {
    Grid3<std::uint8_t> objects(L.spec, 0);
    tbb::parallel_for(0, L.spec.dims[2], [&](int k) {
      for (int j = 0; j < L.spec.dims[1]; ++j)
        for (int i = 0; i < L.spec.dims[0]; ++i)
          objects.at({i, j, k}) = L.label({i, j, k}) != Label::Empty;
    });
    L.near = dilate26(objects);
  }
}

VisibilityAccel::VisibilityAccel(const LabelGrid2& labels, const SurfacePoints& points,
                                 const VisibilityAccelOptions& options) {
  auto L = std::make_shared<Layout>();
  L->spec = labels.spec();
  const auto& w = labels.words();
  build_bricks(
      L->spec, [&](std::size_t idx, int n) { return chunk_packed(w, idx, n); }, L->nb, L->bricks,
      L->mixed, L->lo, L->hi);
  build_common(*L, points, options);
  m_layout = std::move(L);
}

VisibilityAccel::VisibilityAccel(const ClassifiedScene& scene, const SurfacePoints& points,
                                 const VisibilityAccelOptions& options) {
  auto L = std::make_shared<Layout>();
  L->spec = scene.spec();
  if (scene.labels.spec().dims != L->spec.dims)
    throw InvalidInput("visibility: labels and ids have different grids");
  const auto& l = scene.labels.data();
  build_bricks(
      L->spec, [&](std::size_t idx, int n) { return chunk_dense(l, idx, n); }, L->nb, L->bricks,
      L->mixed, L->lo, L->hi);
  build_common(*L, points, options);
  m_layout = std::move(L);
}

std::int32_t Layout::rank_of(Coord c) const {
  const std::uint32_t t = bricks[brick_index(c)];
  if (t < kFirstSlot) return -1;
  const MixedBrick& m = mixed[t - kFirstSlot];
  const int w = c.k & (kB - 1);
  const unsigned bit = static_cast<unsigned>((c.i & (kB - 1)) + kB * (c.j & (kB - 1)));
  if (!((m.surface[w] >> bit) & 1u)) return -1;
  const std::uint64_t below = bit == 0 ? 0 : (m.surface[w] << (64 - bit));
  return static_cast<std::int32_t>(m.base + m.rank[w] + std::popcount(below));
}

Label Layout::label(Coord c) const {
  if (!spec.contains(c)) return Label::Empty;
  const std::uint32_t t = bricks[brick_index(c)];
  if (t == kEmptyBrick) return Label::Empty;
  if (t == kFullBrick) return Label::Inside;
  const MixedBrick& m = mixed[t - kFirstSlot];
  const int w = c.k & (kB - 1);
  const unsigned bit = static_cast<unsigned>((c.i & (kB - 1)) + kB * (c.j & (kB - 1)));
  if ((m.surface[w] >> bit) & 1u) return Label::Surface;
  if ((m.inside[w] >> bit) & 1u) return Label::Inside;
  return Label::Empty;
}

const GridSpec& VisibilityAccel::spec() const {
  return m_layout->spec;
}
std::size_t VisibilityAccel::point_count() const {
  return m_layout->perm.size();
}
bool VisibilityAccel::has_mixed_rays() const {
  return m_layout->near.size() != 0;
}
Coord VisibilityAccel::box_lo() const {
  return m_layout->lo;
}
Coord VisibilityAccel::box_hi() const {
  return m_layout->hi;
}
Label VisibilityAccel::label(Coord c) const {
  return m_layout->label(c);
}

std::int32_t VisibilityAccel::point_index(Coord c) const {
  if (!m_layout->spec.contains(c)) return -1;
  const std::int32_t r = m_layout->rank_of(c);
  return r < 0 ? -1 : m_layout->perm[static_cast<std::size_t>(r)];
}

std::size_t VisibilityAccel::memory_bytes() const {
  const Layout& L = *m_layout;
  return L.bricks.size() * (sizeof(std::uint32_t) + L.reach.size()) +
         L.mixed.size() * sizeof(MixedBrick) + L.perm.size() * sizeof(std::int32_t) + L.near.size();
}

detail::FastPathCounts& detail::fast_path_counts() {
  static FastPathCounts counts;
  return counts;
}

// ---- queries --------------------------------------------------------------------------------

namespace {

/// Orthographic rays are translates of one another: the voxel offsets of one ray, recorded
/// from a DiscreteRay in a grid large enough for every ray of the real grid, with, per axis,
/// the first entry whose offset reaches each distance (for the brick jumps and the exit).
struct StepTable {
  struct Entry {
    int d[3];
    bool walk;  // false: a supercover block voxel with more of its block to come
  };
  std::vector<Entry> entries;
  std::vector<std::int32_t> first[3];  // first[b][v]: first entry with |d_b| >= v
  int sign[3] = {0, 0, 0};

  StepTable(const Vec3& direction, const std::array<int, 3>& dims, const RayOptions& rays) {
    const std::array<int, 3> big{2 * dims[0] + 1, 2 * dims[1] + 1, 2 * dims[2] + 1};
    const Coord p0{dims[0], dims[1], dims[2]};
    DiscreteRay ray(p0, RayTarget::along(direction), big, rays);
    Coord q;
    while (ray.next(q))
      entries.push_back({{q.i - p0.i, q.j - p0.j, q.k - p0.k}, ray.at_walk_voxel()});
    const auto size = static_cast<std::int32_t>(entries.size());
    for (int b = 0; b < 3; ++b) {
      first[b].assign(static_cast<std::size_t>(dims[b]) + 2, size);
      int reached = 0;
      for (std::int32_t e = 0; e < size; ++e) {
        const int d = std::abs(entries[static_cast<std::size_t>(e)].d[b]);
        if (d != 0) sign[b] = entries[static_cast<std::size_t>(e)].d[b] > 0 ? 1 : -1;
        while (reached < d && reached + 1 < static_cast<int>(first[b].size()))
          first[b][static_cast<std::size_t>(++reached)] = e;
      }
      first[b][0] = 0;
    }
  }
};

/// r̃_p exactly as the reference computes it (camera.to_viewer(world(p))), computed on first
/// use: a perspective ray needs it only for a halfspace decision at a surface voxel, and most
/// points are classified back or front facing without it (front_facing below).
struct ViewerDir {
  const Camera& camera;
  Vec3 w;  // world(p)
  bool known = false;
  Vec3 r = Vec3::Zero();
  const Vec3& get() {
    if (!known) {
      r = camera.to_viewer(w);
      known = true;
    }
    return r;
  }
};

/// r̃ of an orthographic view: the same for every point.
struct FixedDir {
  const Vec3& r;
  const Vec3& get() const { return r; }
};

/// The reference's test N · r̃ > 0 (r̃ = to_viewer(w), perspective camera with centre c),
/// decided where possible from d = c − w (the difference to_viewer normalizes, computed alike)
/// without the square root and divisions. With D = N·d and M = Σ|N_b d_b| exact: to_viewer's
/// r̃_b = d_b/|d|·(1 + ρ_b), |ρ_b| <= 5u (squared norm γ3, root, division), and the computed
/// dot is Σ N_b r̃_b (1 + σ_b), |σ_b| <= γ3, so it equals D/|d| within 8.2u·M/|d| and has D's
/// sign when |D| > 8.2u·M (u = 2^-53). The computed s = fl(D) and m = fl(M) are within γ3·M,
/// so |s| > 2^-40·m proves it with a wide margin (directed rounding doubles u: still covered).
/// The range guards keep every product and the squared norm clear of overflow and of the
/// subnormal range (whose absolute errors the relative bounds do not cover); anything else
/// (including NaN) takes the reference's own computation.
inline bool front_facing(const Vec3& normal, const Vec3& c, ViewerDir& dir) {
  const double d0 = c.x() - dir.w.x(), d1 = c.y() - dir.w.y(), d2 = c.z() - dir.w.z();
  const double p0 = normal.x() * d0, p1 = normal.y() * d1, p2 = normal.z() * d2;
  const double s = p0 + p1 + p2, m = std::abs(p0) + std::abs(p1) + std::abs(p2);
  const double dmax = std::max({std::abs(d0), std::abs(d1), std::abs(d2)});
  const double nmax = std::max({std::abs(normal.x()), std::abs(normal.y()), std::abs(normal.z())});
  if (dmax >= 0x1p-500 && dmax <= 0x1p500 && nmax <= 0x1p400 && m >= 0x1p-600 * dmax) {
    if (s > 0x1p-40 * m) return true;
    if (s < -0x1p-40 * m) return false;
  }
  return normal.dot(dir.get()) > 0.0;
}

/// FastPathCounts of one chunk of points, added to the global counts at the chunk's end.
struct Tally {
  std::uint64_t jumps = 0, long_jumps = 0, jumped = 0, past = 0, counted = 0;
  void jump(std::int32_t n) {
    jumps += n > 0;
    long_jumps += n > 3 * kB;
    jumped += static_cast<std::uint64_t>(n);
  }
  /// A visible ray ended after `visited` of its `total` steps (the rest only counted).
  PointVisibility ended(std::int32_t visited, std::int32_t total) {
    counted += static_cast<std::uint64_t>(total - visited);
    return {PointState::Visible, {-1, -1, -1}, total};
  }
  void flush() const {
    auto& c = detail::fast_path_counts();
    c.jumps += jumps;
    c.long_jumps += long_jumps;
    c.jumped_voxels += jumped;
    c.past_objects += past;
    c.counted_voxels += counted;
  }
};

struct Query {
  const Layout& layout;
  const std::vector<Vec3>& normals;
  const Camera& camera;
  const VisibilityOptions& options;
  const GridSpec& spec;
  const std::uint32_t* table;
  const MixedBrick* mixed;
  const std::int32_t* perm;
  std::array<int, 3> nb;
  int dims[3];
  Coord lo, hi;  // objects' bounding box
  double eps2;
  Criterion::Kind kind;
  int skip;
  RayTarget persp_target;
  const StepTable* steps_table = nullptr;

  bool in_box(Coord q) const {
    return q.i >= lo.i && q.i <= hi.i && q.j >= lo.j && q.j <= hi.j && q.k >= lo.k && q.k <= hi.k;
  }
  bool in_grid(Coord q) const {
    return static_cast<unsigned>(q.i) < static_cast<unsigned>(dims[0]) &&
           static_cast<unsigned>(q.j) < static_cast<unsigned>(dims[1]) &&
           static_cast<unsigned>(q.k) < static_cast<unsigned>(dims[2]);
  }

  /// The reference's decision at a non-empty voxel q (Sect. 3): true when q decides p.
  /// `brick` is the brick's table value (full or mixed slot), label already known non-empty.
  template <class Dir>
  bool decide(Label label, const MixedBrick* m, int w, unsigned bit, Coord q, Coord p, Dir& r,
              std::int32_t steps, PointVisibility& out) const {
    if (label == Label::Inside) {
      out = {PointState::OccludedInside, q, steps};
      return true;
    }
    bool occludes = true;
    switch (kind) {
      case Criterion::Kind::Strict:
      case Criterion::Kind::Skip:
        break;
      case Criterion::Kind::Tangent:
        occludes = false;
        break;
      case Criterion::Kind::HalfSpace: {
        const std::uint64_t below = bit == 0 ? 0 : (m->surface[w] << (64 - bit));
        const std::int32_t n = perm[m->base + m->rank[w] + std::popcount(below)];
        occludes =
            detail::halfspace_occludes(normals[static_cast<std::size_t>(n)], r.get(), q, p, eps2);
        break;
      }
    }
    if (occludes) out = {PointState::OccludedSurface, q, steps};
    return occludes;
  }

  /// Label of the in-grid voxel q of a non-empty brick t; sets m/w/bit for decide().
  Label label_in(std::uint32_t t, Coord q, const MixedBrick*& m, int& w, unsigned& bit) const {
    if (t == Layout::kFullBrick) return Label::Inside;
    m = mixed + (t - Layout::kFirstSlot);
    w = q.k & (kB - 1);
    bit = static_cast<unsigned>((q.i & (kB - 1)) + kB * (q.j & (kB - 1)));
    if ((m->surface[w] >> bit) & 1u) return Label::Surface;
    if ((m->inside[w] >> bit) & 1u) return Label::Inside;
    return Label::Empty;
  }

  /// True when the ray, at a walk voxel q and moving with these signs, is past the box of
  /// every object voxel still ahead of it on some axis (AccelLayout::ahead_boxes): nothing can
  /// stop it any more.
  bool past_objects(Coord q, const int sign[3]) const {
    for (int a = 0; a < 3; ++a) {
      const Layout::Box& B = layout.ahead(a, sign[a], q[a]);
      if (B.lo.i > B.hi.i) return true;
      for (int b = 0; b < 3; ++b)
        if ((sign[b] >= 0 && q[b] > B.hi[b]) || (sign[b] <= 0 && q[b] < B.lo[b])) return true;
    }
    return false;
  }

  /// True when no voxel the ray still lists after the walk voxel q can be an object voxel:
  /// those voxels lie in [rest_lo, rest_hi] (the rest of the ray from an earlier walk voxel)
  /// and on the ray's side of q on every axis, and that box misses the box of the objects
  /// ahead of q along some axis (AccelLayout::ahead_boxes), or there are none.
  bool rest_misses_objects(Coord q, const int sign[3], const int rest_lo[3],
                           const int rest_hi[3]) const {
    int lo[3], hi[3];
    for (int b = 0; b < 3; ++b) {
      lo[b] = sign[b] < 0 ? rest_lo[b] : q[b];
      hi[b] = sign[b] > 0 ? rest_hi[b] : q[b];
      if (lo[b] > hi[b]) return true;  // nothing left (an empty rest box)
    }
    for (int a = 0; a < 3; ++a) {
      const Layout::Box& B = layout.ahead(a, sign[a], q[a]);
      if (B.lo.i > B.hi.i) return true;
      for (int b = 0; b < 3; ++b)
        if (hi[b] < B.lo[b] || lo[b] > B.hi[b]) return true;
    }
    return false;
  }

  /// The cube of empty bricks from q's empty brick toward the ray's octant (its empty_reach
  /// `reach` >= 1, with sign[a] the ray's direction on axis a), clipped to the grid.
  void reach_box(Coord q, std::uint8_t reach, const int sign[3], int blo[3], int bhi[3]) const {
    const int r = reach - 1;
    for (int a = 0; a < 3; ++a) {
      const int b = q[a] >> kBits;
      if (sign[a] >= 0) {
        blo[a] = b * kB;
        bhi[a] = std::min((b + r) * kB + kB - 1, dims[a] - 1);
      } else {
        blo[a] = std::max(b - r, 0) * kB;
        bhi[a] = std::min(b * kB + kB - 1, dims[a] - 1);
      }
    }
  }

  /// Orthographic 26/6/6s: walk the shared step table.
  [[gnu::always_inline]] PointVisibility walk_table(Coord p, const FixedDir& r,
                                                    Tally& tally) const {
    const StepTable& T = *steps_table;
    const auto* E = T.entries.data();
    const auto size = static_cast<std::int32_t>(T.entries.size());
    std::int32_t steps = 0;
    PointVisibility out;
    const std::uint8_t* reach = layout.empty_reach(octant_of(T.sign));
    const bool supercover = options.rays.ties == TiePolicy::Supercover;
    bool rest_known = false;
    int rest_lo[3] = {0, 0, 0}, rest_hi[3] = {-1, -1, -1};
    for (std::int32_t i = 0; i < size;) {
      const auto& e = E[i];
      const Coord q{p.i + e.d[0], p.j + e.d[1], p.k + e.d[2]};
      if (!in_grid(q)) {
        if (!e.walk) {
          ++i;
          continue;
        }
        break;
      }
      ++steps;
      // Past the objects' box nothing can stop the ray. Only walk voxels are monotone along
      // the ray; a supercover block voxel outside the box may precede one inside it.
      if (!in_box(q)) {
        if (e.walk) return tally.ended(steps, total_listed(p));
        ++i;
        continue;
      }
      // The octant's empty reach (256 KiB at 512^3) says whether the brick is empty; only a
      // non-empty brick's table entry (1 MiB) is read.
      const std::size_t id = brick_id(nb, q.i, q.j, q.k);
      const std::uint8_t rb = reach[id];
      if (rb != 0 && e.walk) {
        if (!rest_known) {
          // Once per ray: the box from p to its last walk voxel in the grid (one more voxel
          // toward the ray's side for a supercover block after it).
          rest_known = true;
          const auto& last = E[last_in_grid(p) - 1].d;
          for (int b = 0; b < 3; ++b) {
            const int pad = supercover ? T.sign[b] : 0;
            rest_lo[b] = std::min(p[b], p[b] + last[b] + pad);
            rest_hi[b] = std::max(p[b], p[b] + last[b] + pad);
          }
        }
        if (rest_misses_objects(q, T.sign, rest_lo, rest_hi)) {
          ++tally.past;
          return tally.ended(steps, total_listed(p));
        }
        // Every entry before j lies in this brick (and in the grid): listed, all empty. (At a
        // walk entry |d_b| is the largest offset reached so far; block voxels come between.)
        int blo[3], bhi[3];
        reach_box(q, rb, T.sign, blo, bhi);
        std::int32_t j = size;
        for (int b = 0; b < 3; ++b) {
          if (T.sign[b] == 0) continue;
          const int room = T.sign[b] > 0 ? bhi[b] - q[b] : q[b] - blo[b];
          j = std::min(j, T.first[b][static_cast<std::size_t>(std::abs(e.d[b]) + room + 1)]);
        }
        steps += j - i - 1;
        tally.jump(j - i - 1);
        i = j;
        continue;
      }
      ++i;
      if (rb != 0) continue;
      // A non-empty brick: decide q, then the following entries while they stay in this
      // brick and in the grid, without looking the brick up again (the outer loop would
      // find the same brick; its exit past the objects' box is only a shortcut).
      const std::uint32_t t = table[id];
      const int bx = q.i >> kBits, by = q.j >> kBits, bz = q.k >> kBits;
      Coord c = q;
      for (;;) {
        if (kind != Criterion::Kind::Skip || steps > skip) {
          const MixedBrick* m = nullptr;
          int w = 0;
          unsigned bit = 0;
          const Label label = label_in(t, c, m, w, bit);
          if (label != Label::Empty && decide(label, m, w, bit, c, p, r, steps, out)) return out;
        }
        if (i >= size) break;
        const auto& n = E[i];
        c = Coord{p.i + n.d[0], p.j + n.d[1], p.k + n.d[2]};
        if ((c.i >> kBits) != bx || (c.j >> kBits) != by || (c.k >> kBits) != bz || !in_grid(c))
          break;
        ++steps;
        ++i;
      }
    }
    return {PointVisibility{PointState::Visible, {-1, -1, -1}, steps}};
  }

  /// The first table entry whose voxel, from p, lies outside the grid on an axis (every
  /// entry before it lies in the grid); at least 1 for p in the grid.
  std::int32_t last_in_grid(Coord p) const {
    const StepTable& T = *steps_table;
    std::int32_t g = static_cast<std::int32_t>(T.entries.size());
    for (int b = 0; b < 3; ++b) {
      if (T.sign[b] == 0) continue;
      const int room = T.sign[b] > 0 ? dims[b] - 1 - p[b] : p[b];
      g = std::min(g, T.first[b][static_cast<std::size_t>(room + 1)]);
    }
    return g;
  }

  /// Number of voxels the orthographic ray from p lists before it leaves the grid.
  std::int32_t total_listed(Coord p) const {
    const StepTable& T = *steps_table;
    const std::int32_t g = last_in_grid(p);
    std::int32_t n = g;
    for (std::int32_t e = g; e < static_cast<std::int32_t>(T.entries.size()); ++e) {
      const auto& en = T.entries[static_cast<std::size_t>(e)];
      if (en.walk) break;
      if (in_grid({p.i + en.d[0], p.j + en.d[1], p.k + en.d[2]})) ++n;
    }
    return n;
  }

  /// Any camera and ray model: one DiscreteRay per point (the reference's), empty bricks
  /// passed by DiscreteRay::jump_within where the model supports it. The ray's walk runs
  /// inline (detail::RayWalk on 64-bit terms) unless it needs 128-bit terms.
  /// `walk`: scratch reused from ray to ray (make_narrow_walk resets it).
  template <class Dir>
  PointVisibility walk_ray(Coord p, Dir& r, detail::RayWalk<std::int64_t>& walk,
                           Tally& tally) const {
    RayOptions rays = options.rays;
    const bool use_near = rays.model == RayModel::Mixed;
    rays.near_is_dilated = true;
    const Grid3<std::uint8_t>* near = use_near ? &layout.near : nullptr;
    const RayTarget along = camera.is_perspective() ? RayTarget{} : RayTarget::along(r.get());
    const RayTarget& target = camera.is_perspective() ? persp_target : along;
    if (detail::make_narrow_walk(p, target, spec.dims, rays, near, walk))
      return walk_with(walk, p, r, tally);
    DiscreteRay ray(p, target, spec.dims, rays, near);
    return walk_with(ray, p, r, tally);
  }

  template <class Ray, class Dir>
  [[gnu::always_inline]] PointVisibility walk_with(Ray& ray, Coord p, Dir& r, Tally& tally) const {
    const int sign[3] = {ray.sign(0), ray.sign(1), ray.sign(2)};
    const std::uint8_t* reach = layout.empty_reach(octant_of(sign));
    Coord q;
    std::int32_t steps = 0;
    PointVisibility out;
    // rest_box: the ray's voxels after the walk voxel where it was taken (at step rest_from)
    // lie in [rest_lo, rest_hi], `rest` of them; kUnknown: not taken yet, kNone: unsupported.
    constexpr std::int32_t kUnknown = -1, kNone = -2;
    std::int32_t rest = kUnknown, rest_from = 0;
    int rest_lo[3] = {0, 0, 0}, rest_hi[3] = {-1, -1, -1};
    // The voxels the loop below would pass over with `continue` at once: an empty voxel of a
    // mixed brick in the objects' box (or any voxel of a non-empty brick skip ignores).
    auto passes = [&](Coord v, std::int32_t n) {
      if (!in_box(v)) return false;
      const std::size_t id = brick_id(nb, v.i, v.j, v.k);
      if (reach[id] != 0) return false;
      if (kind == Criterion::Kind::Skip && n <= skip) return true;
      const MixedBrick* m = nullptr;
      int w = 0;
      unsigned bit = 0;
      return label_in(table[id], v, m, w, bit) == Label::Empty;
    };
    for (;;) {
      bool listed;
      if constexpr (std::is_same_v<Ray, detail::RayWalk<std::int64_t>>) {
        // 6- and 26-rays: the walk runs on its own over the voxels the loop would pass at
        // once.
        listed = ray.next_while(q, steps, passes);
      } else {
        listed = ray.next(q);
        steps += listed;
      }
      if (!listed) break;
      if (rest == kUnknown) rest_from = steps;
      if (!in_box(q)) {
        if (ray.at_walk_voxel()) return tally.ended(steps, steps + ray.count_rest());
        continue;  // a supercover block voxel (see walk_table)
      }
      const std::size_t id = brick_id(nb, q.i, q.j, q.k);
      const std::uint8_t rb = reach[id];  // non-zero: an empty brick (see walk_table)
      if (rb != 0) {
        if (ray.at_walk_voxel()) {
          if constexpr (std::is_same_v<Ray, detail::RayWalk<std::int64_t>>) {
            // Once per ray (at its first empty brick): the box of the rest of the ray and
            // its length; afterwards the ray ends as soon as the rest, from q on, misses
            // the objects still ahead.
            if (rest == kUnknown) rest = ray.rest_box(rest_lo, rest_hi, rest) ? rest : kNone;
            if (rest >= 0) {
              if (rest_misses_objects(q, sign, rest_lo, rest_hi)) {
                ++tally.past;
                return tally.ended(steps, rest_from + rest);
              }
            } else if (past_objects(q, sign)) {
              ++tally.past;
              return tally.ended(steps, steps + ray.count_rest());
            }
          } else if (past_objects(q, sign)) {
            ++tally.past;
            return tally.ended(steps, steps + ray.count_rest());
          }
        }
        int blo[3], bhi[3];
        reach_box(q, rb, sign, blo, bhi);
        const std::int32_t n = ray.jump_within(blo, bhi);
        tally.jump(n);
        steps += n;
        continue;
      }
      if (kind == Criterion::Kind::Skip && steps <= skip) continue;
      const std::uint32_t t = table[id];
      const MixedBrick* m = nullptr;
      int w = 0;
      unsigned bit = 0;
      const Label label = label_in(t, q, m, w, bit);
      if (label == Label::Empty) continue;
      if (decide(label, m, w, bit, q, p, r, steps, out)) return out;
    }
    return {PointState::Visible, {-1, -1, -1}, steps};
  }
};

std::vector<PointVisibility> run(const VisibilityAccel& accel, const SurfacePoints& points,
                                 const std::vector<Vec3>& normals, const Camera& camera,
                                 const VisibilityOptions& options) {
  detail::check_inputs(points, normals, options);
  if (points.size() != accel.point_count())
    throw InvalidInput("visibility: " + std::to_string(points.size()) +
                       " surface points, the acceleration structure was built for " +
                       std::to_string(accel.point_count()));
  const bool mixed = options.rays.model == RayModel::Mixed;
  if (mixed && !accel.has_mixed_rays())
    throw InvalidInput(
        "visibility: mixed rays need a VisibilityAccel built with mixed_rays = true");
  const Layout& L = detail::layout_of(accel);
  const GridSpec& spec = L.spec;
  Query Q{L,
          normals,
          camera,
          options,
          spec,
          L.bricks.data(),
          L.mixed.data(),
          L.perm.data(),
          L.nb,
          {spec.dims[0], spec.dims[1], spec.dims[2]},
          L.lo,
          L.hi,
          options.parallel_eps * options.parallel_eps,
          options.criterion.kind,
          options.criterion.skip,
          RayTarget::toward_point(spec.index(camera.centre()))};
  // r̃_p: one value for an orthographic camera; per point from the centre otherwise.
  const bool ortho = !camera.is_perspective();
  const Vec3 ortho_r = ortho ? camera.to_viewer(Vec3::Zero()) : Vec3::Zero();
  std::optional<StepTable> table;
  if (ortho && !mixed && !points.points.empty()) {
    table.emplace(ortho_r, spec.dims, options.rays);
    Q.steps_table = &*table;
  }
  const Vec3 centre = ortho ? Vec3::Zero() : camera.centre();
  std::vector<PointVisibility> out(points.size());
  ProgressScope progress("visibility", points.size());
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, points.size(), 256), [&](const auto& rg) {
    Tally tally;
    detail::RayWalk<std::int64_t> walk;
    const FixedDir fixed{ortho_r};
    for (std::size_t n = rg.begin(); n != rg.end(); ++n) {
      const Coord p = points.points[n];
      if (ortho) {
        if (!(normals[n].dot(ortho_r) > 0.0)) {
          out[n] = PointVisibility{};  // back facing
          continue;
        }
        out[n] = Q.steps_table ? Q.walk_table(p, fixed, tally) : Q.walk_ray(p, fixed, walk, tally);
        continue;
      }
      // r̃_p, as the reference computes it: spec.world(p) per component (the same products and
      // sums; Eigen's packed form stalls here on a store-forwarding miss).
      ViewerDir r{camera, Vec3(spec.origin.x() + spec.h * static_cast<double>(p.i),
                               spec.origin.y() + spec.h * static_cast<double>(p.j),
                               spec.origin.z() + spec.h * static_cast<double>(p.k))};
      if (!front_facing(normals[n], centre, r)) {
        out[n] = PointVisibility{};  // back facing
        continue;
      }
      out[n] = Q.walk_ray(p, r, walk, tally);
    }
    tally.flush();
    progress.advance(rg.size());
  });
  return out;
}

}  // namespace

std::vector<PointVisibility> compute_visibility(const VisibilityAccel& accel,
                                                const SurfacePoints& points,
                                                const std::vector<Vec3>& normals,
                                                const Camera& camera,
                                                const VisibilityOptions& options) {
  detail::check_no_reference(options, "a VisibilityAccel");
  detail::check_camera_with(accel.spec(), camera, [&](Coord q) -> std::string {
    return accel.label(q) != Label::Empty ? "an object" : std::string();
  });
  return run(accel, points, normals, camera, options);
}

std::vector<PointVisibility> compute_visibility(const LabelGrid2& labels,
                                                const SurfacePoints& points,
                                                const std::vector<Vec3>& normals,
                                                const Camera& camera,
                                                const VisibilityOptions& options) {
  detail::check_no_reference(options, "packed labels");
  detail::check_inputs(points, normals, options);
  const VisibilityAccel accel(labels, points,
                              {.mixed_rays = options.rays.model == RayModel::Mixed});
  return compute_visibility(accel, points, normals, camera, options);
}

std::vector<PointVisibility> compute_visibility(const ClassifiedScene& scene,
                                                const SurfacePoints& points,
                                                const std::vector<Vec3>& normals,
                                                const Camera& camera,
                                                const VisibilityOptions& options) {
  if (options.reference)
    return detail::reference_visibility(scene, points, normals, camera, options);
  detail::check_inputs(points, normals, options);
  detail::check_camera(scene, camera);  // names the object, as the reference does
  const VisibilityAccel accel(scene, points, {.mixed_rays = options.rays.model == RayModel::Mixed});
  return run(accel, points, normals, camera, options);
}

}  // namespace vox
