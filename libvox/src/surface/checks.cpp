// SPDX-License-Identifier: GPL-3.0-or-later
// The named surface-topology checks of DESIGN.md ("Surface-topology checks"), per object, in
// index space. Z^3 − O is everything that is not a voxel of this object: other objects' voxels
// and the (infinite) space beyond the grid.
//
// Everything is computed on the object's bounding box grown by one voxel on every side (the
// box may stick out of the grid; voxels there are empty). That outer layer holds no voxel of O,
// is 6-connected and touches all of Z^3 beyond the box, so every component of a set containing
// Z^3 − O meets the box in exactly one component: counts on the box are counts on Z^3.
#include <algorithm>
#include <array>
#include <bit>
#include <climits>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include "surface/check_common.hpp"
#include "surface/local_topology.hpp"
#include "vox/core/error.hpp"
#include "vox/core/progress.hpp"
#include "vox/surface/surface.hpp"

namespace vox {
namespace {

using detail::make_result;
using detail::NbMask;
using detail::NbMemo;
using detail::o_results;
using detail::s_results;

constexpr std::uint8_t kInO = 1, kInS = 2, kInI = 4;

std::string coord_str(Coord c) {
  return "(" + std::to_string(c.i) + "," + std::to_string(c.j) + "," + std::to_string(c.k) + ")";
}

/// The object on its bounding box grown by one voxel; x-fastest like the grid, so ascending
/// local indices are ascending global linear order.
struct Box {
  Coord base;  ///< global coordinate of local (0,0,0)
  int nx = 0, ny = 0, nz = 0;
  std::vector<std::uint8_t> flags;   ///< kInO | kInS | kInI
  std::vector<std::size_t> surface;  ///< local indices of S, ascending
  std::size_t object_voxels = 0;
  std::array<std::ptrdiff_t, 27> nb_delta{};  ///< local index offset of neighbourhood bit b

  std::size_t idx(int i, int j, int k) const {
    return static_cast<std::size_t>(i) +
           static_cast<std::size_t>(nx) *
               (static_cast<std::size_t>(j) + static_cast<std::size_t>(ny) * k);
  }
  Coord local(std::size_t id) const {
    const std::size_t sx = nx, sy = ny;
    return {static_cast<int>(id % sx), static_cast<int>((id / sx) % sy),
            static_cast<int>(id / (sx * sy))};
  }
  Coord global(std::size_t id) const { return local(id) + base; }
  bool contains(Coord c) const {
    return c.i >= 0 && c.j >= 0 && c.k >= 0 && c.i < nx && c.j < ny && c.k < nz;
  }
  /// 27-bit mask of the neighbourhood of an interior box voxel restricted to `flag`.
  NbMask gather(std::size_t id, std::uint8_t flag) const {
    NbMask m = 0;
    for (int b = 0; b < 27; ++b)
      if (b != detail::kCentreBit && (flags[id + nb_delta[b]] & flag)) m |= NbMask{1} << b;
    return m;
  }
};

Box make_box(const ClassifiedScene& cs, ObjectId object, bool serial) {
  const IdGrid& ids = cs.scene.ids;
  const GridSpec& spec = ids.spec();
  if (cs.labels.spec().dims != spec.dims || cs.labels.size() != ids.size())
    throw InvalidInput("check_object: labels grid does not match the scene grid");
  if (object == 0) throw InvalidInput("check_object: object id 0 is the empty label");
  // Bounding box and count, per slice in parallel, then reduced in slice order.
  struct Extent {
    Coord lo{INT_MAX, INT_MAX, INT_MAX}, hi{INT_MIN, INT_MIN, INT_MIN};
    std::size_t count = 0;
  };
  std::vector<Extent> slices(static_cast<std::size_t>(std::max(spec.dims[2], 0)));
  const auto scan = [&](int k) {
    Extent& e = slices[k];
    for (int j = 0; j < spec.dims[1]; ++j) {
      const ObjectId* row = ids.data().data() + spec.linear({0, j, k});
      for (int i = 0; i < spec.dims[0]; ++i)
        if (row[i] == object) {
          ++e.count;
          e.lo = {std::min(e.lo.i, i), std::min(e.lo.j, j), k};
          e.hi = {std::max(e.hi.i, i), std::max(e.hi.j, j), k};
        }
    }
  };
  if (serial)
    for (int k = 0; k < spec.dims[2]; ++k) scan(k);
  else
    tbb::parallel_for(0, spec.dims[2], scan);
  Coord lo{INT_MAX, INT_MAX, INT_MAX}, hi{INT_MIN, INT_MIN, INT_MIN};
  std::size_t count = 0;
  for (const Extent& e : slices) {
    if (!e.count) continue;
    count += e.count;
    lo = {std::min(lo.i, e.lo.i), std::min(lo.j, e.lo.j), std::min(lo.k, e.lo.k)};
    hi = {std::max(hi.i, e.hi.i), std::max(hi.j, e.hi.j), std::max(hi.k, e.hi.k)};
  }
  if (count == 0)
    throw InvalidInput("check_object: object " + std::to_string(object) + " has no voxels");

  Box box;
  box.base = lo - Coord{1, 1, 1};
  box.nx = hi.i - lo.i + 3;
  box.ny = hi.j - lo.j + 3;
  box.nz = hi.k - lo.k + 3;
  box.object_voxels = count;
  box.flags.assign(static_cast<std::size_t>(box.nx) * box.ny * box.nz, 0);
  for (int k = lo.k; k <= hi.k; ++k)
    for (int j = lo.j; j <= hi.j; ++j)
      for (int i = lo.i; i <= hi.i; ++i) {
        const Coord c{i, j, k};
        if (ids.at(c) != object) continue;
        const Label l = cs.labels.at(c);
        if (l == Label::Empty)
          throw InvalidInput("check_object: voxel " + coord_str(c) + " of object " +
                             std::to_string(object) + " is labelled empty (classify first)");
        const Coord q = c - box.base;
        box.flags[box.idx(q.i, q.j, q.k)] = kInO | (l == Label::Surface ? kInS : kInI);
      }
  for (std::size_t id = 0; id < box.flags.size(); ++id)
    if (box.flags[id] & kInS) box.surface.push_back(id);
  for (int dz = -1; dz <= 1; ++dz)
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx)
        box.nb_delta[detail::nb_bit(dx, dy, dz)] =
            dx +
            static_cast<std::ptrdiff_t>(box.nx) * (dy + static_cast<std::ptrdiff_t>(box.ny) * dz);
  return box;
}

/// Result of a per-surface-point check from its pass flags (one per entry of box.surface).
CheckResult tally(std::string name, const Box& box, const std::vector<std::uint8_t>& ok,
                  std::size_t max_examples, const std::string& what) {
  std::size_t failed = 0;
  std::vector<Coord> examples;
  for (std::size_t s = 0; s < ok.size(); ++s) {
    if (ok[s]) continue;
    ++failed;
    if (examples.size() < max_examples) examples.push_back(box.global(box.surface[s]));
  }
  return detail::point_result(std::move(name), ok.size(), failed, std::move(examples), what);
}

/// α-components of the box voxels with (flags & mask) == want; label −1 elsewhere. Components
/// are numbered in the order of their first voxel (ascending local index, i.e. linear order).
/// Runs of such voxels along x are found per row in parallel; runs of neighbouring rows that
/// are α-adjacent are joined by union-find (rows (j, k) and (j', k') with |j − j'|, |k − k'| <= 1:
/// 6 needs one of them equal and overlapping x ranges, 26 ranges within one voxel); then
/// every run's voxels get its component's number, in parallel. Linear in the box voxels plus
/// the runs, and the only serial part is the union over runs.
int label_components(const Box& box, std::uint8_t mask, std::uint8_t want, Connectivity alpha,
                     std::unique_ptr<std::int32_t[]>& label) {
  const int nx = box.nx, ny = box.ny, nz = box.nz;
  const std::size_t rows = static_cast<std::size_t>(ny) * static_cast<std::size_t>(nz);
  auto row_of = [&](int j, int k) {
    return static_cast<std::size_t>(j) + static_cast<std::size_t>(ny) * static_cast<std::size_t>(k);
  };
  // 1. Runs per row, collected per slice in parallel, then placed in row order.
  std::vector<std::vector<detail::RowRun>> slice_runs(static_cast<std::size_t>(nz));
  detail::BoxRuns R;
  std::vector<std::size_t>& row_start = R.row_start;
  row_start.assign(rows + 1, 0);
  tbb::parallel_for(0, nz, [&](int k) {
    auto& out = slice_runs[static_cast<std::size_t>(k)];
    for (int j = 0; j < ny; ++j) {
      const std::uint8_t* f = box.flags.data() + box.idx(0, j, k);
      std::size_t n = 0;
      for (int i = 0; i < nx;) {
        if ((f[i] & mask) != want) {
          ++i;
          continue;
        }
        const int i0 = i;
        while (i < nx && (f[i] & mask) == want) ++i;
        out.push_back({i0, i});
        ++n;
      }
      row_start[row_of(j, k) + 1] = n;
    }
  });
  for (std::size_t r = 0; r < rows; ++r) row_start[r + 1] += row_start[r];
  std::vector<detail::RowRun>& runs = R.runs;
  runs.resize(row_start[rows]);
  tbb::parallel_for(0, nz, [&](int k) {
    const auto& in = slice_runs[static_cast<std::size_t>(k)];
    std::copy(in.begin(), in.end(),
              runs.begin() + static_cast<std::ptrdiff_t>(row_start[row_of(0, k)]));
  });
  slice_runs.clear();
  // 2. Union-find over runs, components numbered in the order of their first run.
  std::vector<std::int32_t> comp;
  const int comps = detail::number_components(R, ny, nz, alpha, comp);
  // Not value-initialised: every entry is written below, row by row in parallel (a serial
  // fill of this box-sized array and its page faults cost more than the labelling).
  label.reset(new std::int32_t[box.flags.size()]);
  tbb::parallel_for(0, nz, [&](int k) {
    for (int j = 0; j < ny; ++j) {
      const std::size_t r = row_of(j, k);
      std::int32_t* row = label.get() + box.idx(0, j, k);
      int i = 0;
      for (std::size_t n = row_start[r]; n < row_start[r + 1]; ++n) {
        std::fill(row + i, row + runs[n].i0, -1);
        std::fill(row + runs[n].i0, row + runs[n].i1, comp[n]);
        i = runs[n].i1;
      }
      std::fill(row + i, row + nx, -1);
    }
  });
  return comps;
}

CheckResult check_o6_connected(const Box& box, std::size_t max_examples) {
  std::unique_ptr<std::int32_t[]> label;
  const int comps = label_components(box, kInO, kInO, Connectivity::Six, label);
  std::vector<std::size_t> sizes(comps, 0);
  for (std::size_t id = 0; id < box.flags.size(); ++id)
    if (label[id] >= 0) ++sizes[label[id]];
  // Failing voxels: those outside the largest component (the earliest one on ties).
  const int largest =
      static_cast<int>(std::max_element(sizes.begin(), sizes.end()) - sizes.begin());
  std::vector<Coord> examples;
  for (std::size_t id = 0; id < box.flags.size() && examples.size() < max_examples; ++id)
    if (label[id] >= 0 && label[id] != largest) examples.push_back(box.global(id));
  CheckResult r =
      make_result("o6_connected", box.object_voxels, box.object_voxels - sizes[largest],
                  std::move(examples), "O has " + std::to_string(comps) + " 6-components");
  return r;
}

/// α-offsets as local index deltas (the first neighbour_count(α) entries of kOffsets26).
std::array<std::ptrdiff_t, 26> offset_deltas(const Box& box) {
  std::array<std::ptrdiff_t, 26> delta{};
  for (int q = 0; q < 26; ++q) {
    const Coord o = kOffsets26[q];
    delta[q] = o.i + static_cast<std::ptrdiff_t>(box.nx) *
                         (o.j + static_cast<std::ptrdiff_t>(box.ny) * o.k);
  }
  return delta;
}

/// Global Rosenfeld thin separation: Z^3 − S has exactly two α-components and every p ∈ S is
/// α-adjacent to both. Failing points: p ∈ S that are α-adjacent to a number of components of
/// Z^3 − S other than two (with exactly two components: not adjacent to both). pass iff there
/// are exactly two components and no point fails. `label`/`comps`: the α-components of Z^3 − S
/// on the box (label_components(box, kInS, 0, α)).
CheckResult check_separating(const Box& box, Connectivity alpha, const std::int32_t* label,
                             int comps, std::size_t max_examples) {
  const int n = neighbour_count(alpha);
  const std::array<std::ptrdiff_t, 26> delta = offset_deltas(box);
  std::vector<std::uint8_t> ok(box.surface.size());
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, ok.size(), 512),
                    [&](const tbb::blocked_range<std::size_t>& r) {
                      for (std::size_t s = r.begin(); s != r.end(); ++s) {
                        std::int32_t seen[2] = {-1, -1};
                        int distinct = 0;
                        for (int q = 0; q < n && distinct <= 2; ++q) {
                          const std::int32_t l = label[box.surface[s] + delta[q]];
                          if (l < 0 || l == seen[0] || l == seen[1]) continue;
                          if (distinct < 2) seen[distinct] = l;
                          ++distinct;
                        }
                        ok[s] = distinct == 2;
                      }
                    });
  const std::string a = std::to_string(n);
  CheckResult r = tally("separating(" + a + ")", box, ok, max_examples,
                        "not " + a + "-adjacent to exactly two components");
  r.detail = "Z^3-S has " + std::to_string(comps) + " " + a + "-components; " + r.detail;
  r.pass = r.pass && comps == 2;
  return r;
}

/// The result of separating_components(α) from the per-component complement counts and the
/// per-point pass flags (shared by the fast and the reference implementation, so that both
/// word the detail identically). comp_of[s]: the S-component of box.surface[s].
CheckResult separating_components_result(const Box& box, Connectivity alpha,
                                         const std::vector<int>& complement_comps,
                                         const std::vector<std::int32_t>& comp_of,
                                         const std::vector<std::uint8_t>& ok,
                                         std::size_t max_examples) {
  std::vector<std::uint8_t> comp_fails(complement_comps.size(), 0);
  for (std::size_t s = 0; s < ok.size(); ++s)
    if (!ok[s]) comp_fails[static_cast<std::size_t>(comp_of[s])] = 1;
  CheckResult r = tally("", box, ok, max_examples, "");
  return detail::separating_components_result(alpha, complement_comps, std::move(comp_fails),
                                              r.tested, r.failed, std::move(r.examples));
}

/// separating_components(α), linear: S-components C (26-components of S; `comp_of` per surface
/// point) and α-components L of Z^3 − S (`l_label`) are the nodes of a bipartite graph G, with an
/// edge C–L iff some point of C is α-adjacent to L. Z^3 − C = (Z^3 − S) ∪ (S − C), and two
/// α-adjacent points of Z^3 − C lie in the same node or in an adjacent pair of nodes (distinct
/// S-components are not even 26-adjacent); each other S-component C' is α-connected inside
/// Z^3 − C (two 26-adjacent points of C' are 6-joined inside the 2×2(×2) box they span, whose
/// points are in C' or in Z^3 − S). So the α-components of Z^3 − C are the connected
/// components of G − C: one DFS (Tarjan's low points) gives, for every C, the number of
/// components of G − C and, for every neighbour L of C, which of them holds L. A point of C
/// passes iff G − C has exactly two components and its α-neighbours in Z^3 − S meet both.
CheckResult check_separating_components(const Box& box, Connectivity alpha,
                                        const std::vector<std::int32_t>& comp_of, int K,
                                        const std::int32_t* l_label, int m,
                                        std::size_t max_examples) {
  const int n = neighbour_count(alpha);
  const std::array<std::ptrdiff_t, 26> delta = offset_deltas(box);
  const std::size_t ns = box.surface.size();
  // 1. Edges (C, L), deduplicated per block of points, then globally; sorted by (C, L).
  std::vector<std::vector<std::uint64_t>> block_edges((ns + 511) / 512);
  tbb::parallel_for(std::size_t{0}, block_edges.size(), [&](std::size_t b) {
    std::vector<std::uint64_t>& out = block_edges[b];
    for (std::size_t s = b * 512; s < std::min(ns, (b + 1) * 512); ++s) {
      const std::size_t id = box.surface[s];
      const std::uint64_t c = static_cast<std::uint32_t>(comp_of[s]);
      std::int32_t last = -1;
      for (int q = 0; q < n; ++q) {
        const std::int32_t l = l_label[id + delta[q]];
        if (l < 0 || l == last) continue;
        last = l;
        out.push_back(c << 32 | static_cast<std::uint32_t>(l));
      }
    }
    std::sort(out.begin(), out.end());
    out.erase(std::unique(out.begin(), out.end()), out.end());
  });
  std::vector<std::uint64_t> edges;
  for (const auto& e : block_edges) edges.insert(edges.end(), e.begin(), e.end());
  block_edges.clear();
  // 2. The graph's DFS: complement components per C and the piece of each edge.
  const detail::ComponentGraph g = detail::component_graph(std::move(edges), m, K);
  // 3. Per point: the pieces its α-neighbours in Z^3 − S lie in.
  std::vector<std::uint8_t> ok(ns);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, ns, 512),
                    [&](const tbb::blocked_range<std::size_t>& r) {
                      for (std::size_t s = r.begin(); s != r.end(); ++s) {
                        const std::size_t id = box.surface[s];
                        const int c = comp_of[s];
                        if (g.complement_comps[static_cast<std::size_t>(c)] != 2) {
                          ok[s] = 0;
                          continue;
                        }
                        bool seen[2] = {false, false};
                        for (int q = 0; q < n; ++q) {
                          const std::int32_t l = l_label[id + delta[q]];
                          if (l >= 0) seen[g.piece_of(c, l)] = true;
                        }
                        ok[s] = seen[0] && seen[1];
                      }
                    });
  return separating_components_result(box, alpha, g.complement_comps, comp_of, ok, max_examples);
}

/// α-components of the box voxels with member(id), by a plain serial breadth-first flood; label
/// −1 elsewhere. The reference implementations' labelling (no runs, no union-find).
template <class Member>
int flood_box(const Box& box, Connectivity alpha, Member&& member,
              std::vector<std::int32_t>& label) {
  const int n = neighbour_count(alpha);
  label.assign(box.flags.size(), -1);
  std::vector<std::size_t> queue;
  int comps = 0;
  for (std::size_t seed = 0; seed < box.flags.size(); ++seed) {
    if (label[seed] >= 0 || !member(seed)) continue;
    label[seed] = comps;
    queue.assign(1, seed);
    for (std::size_t h = 0; h < queue.size(); ++h) {
      const Coord c = box.local(queue[h]);
      for (int q = 0; q < n; ++q) {
        const Coord d = c + kOffsets26[q];
        if (!box.contains(d)) continue;
        const std::size_t id = box.idx(d.i, d.j, d.k);
        if (label[id] >= 0 || !member(id)) continue;
        label[id] = comps;
        queue.push_back(id);
      }
    }
    ++comps;
  }
  return comps;
}

/// separating_components(α), the plain reference: per S-component C, flood Z^3 − C over the
/// whole box and look at each point's α-neighbours. O(#components × box), serial.
CheckResult check_separating_components_reference(const Box& box, Connectivity alpha,
                                                  std::size_t max_examples) {
  std::vector<std::int32_t> s_label, label;
  const int K = flood_box(
      box, Connectivity::TwentySix, [&](std::size_t id) { return (box.flags[id] & kInS) != 0; },
      s_label);
  const int n = neighbour_count(alpha);
  const std::array<std::ptrdiff_t, 26> delta = offset_deltas(box);
  std::vector<int> complement_comps(static_cast<std::size_t>(K));
  std::vector<std::int32_t> comp_of(box.surface.size());
  std::vector<std::uint8_t> ok(box.surface.size());
  for (std::size_t s = 0; s < box.surface.size(); ++s) comp_of[s] = s_label[box.surface[s]];
  for (int c = 0; c < K; ++c) {
    const int comps = flood_box(
        box, alpha, [&](std::size_t id) { return s_label[id] != c; }, label);
    complement_comps[static_cast<std::size_t>(c)] = comps;
    for (std::size_t s = 0; s < box.surface.size(); ++s) {
      if (comp_of[s] != c) continue;
      std::set<std::int32_t> seen;
      for (int q = 0; q < n; ++q) {
        const std::int32_t l = label[box.surface[s] + delta[q]];
        if (l >= 0) seen.insert(l);
      }
      ok[s] = comps == 2 && seen.size() == 2;
    }
  }
  return separating_components_result(box, alpha, complement_comps, comp_of, ok, max_examples);
}

/// Critical configurations (Latecki's well-composedness) of the set `flag`: in each 2×2 square
/// of the three orientations the two checkerboards, in each 2×2×2 cube exactly two antipodal
/// voxels in the set or exactly two antipodal voxels out of it. Windows: the three squares and the
/// cube whose min corner lies in [lo−1, hi]^3 (bbox of O): every window that meets O.
CheckResult check_well_composed(const Box& box, std::uint8_t flag, std::string name,
                                std::size_t max_examples) {
  const int cx = box.nx - 1, cy = box.ny - 1, cz = box.nz - 1;  // corners per axis
  std::vector<std::size_t> slice_failed(cz, 0);
  std::vector<std::vector<Coord>> slice_examples(cz);
  const std::size_t sx = box.nx, sxy = static_cast<std::size_t>(box.nx) * box.ny;
  tbb::parallel_for(0, cz, [&](int k) {
    for (int j = 0; j < cy; ++j)
      for (int i = 0; i < cx; ++i) {
        const std::size_t id = box.idx(i, j, k);
        bool v[8];
        int in = 0;
        for (int b = 0; b < 8; ++b) {
          v[b] = box.flags[id + (b & 1) + ((b >> 1) & 1) * sx + ((b >> 2) & 1) * sxy] & flag;
          in += v[b];
        }
        auto checker = [&](int a, int b, int c, int d) {  // a,d and b,c diagonal
          return (v[a] && v[d] && !v[b] && !v[c]) || (v[b] && v[c] && !v[a] && !v[d]);
        };
        int critical = checker(0, 1, 2, 3) + checker(0, 1, 4, 5) + checker(0, 2, 4, 6);
        if (in == 2 || in == 6) {
          const bool want = in == 2;  // the two odd voxels
          for (int b = 0; b < 4; ++b)
            if (v[b] == want && v[7 - b] == want) ++critical;
        }
        if (critical) {
          slice_failed[k] += critical;
          if (slice_examples[k].size() < max_examples)
            slice_examples[k].push_back(Coord{i, j, k} + box.base);
        }
      }
  });
  std::size_t failed = 0;
  std::vector<Coord> examples;
  for (int k = 0; k < cz; ++k) {
    failed += slice_failed[k];
    for (Coord c : slice_examples[k])
      if (examples.size() < max_examples) examples.push_back(c);
  }
  const std::size_t tested = 4 * static_cast<std::size_t>(cx) * cy * cz;
  return make_result(std::move(name), tested, failed, std::move(examples),
                     std::to_string(failed) + " critical configurations");
}

/// The word-parallel form of check_tunnels26 (detail::tunnels26_words) on the box rows of X as
/// bits.
void tunnels26_words(const Box& box, std::uint8_t set, const std::vector<Coord>& forward,
                     std::vector<std::size_t>& slice_tested, std::vector<std::size_t>& slice_failed,
                     std::vector<std::vector<Coord>>& slice_examples, std::size_t max_examples) {
  const int nx = box.nx, ny = box.ny, nz = box.nz;
  const int W = (nx + 63) / 64;
  auto row_of = [&](int j, int k) {
    return static_cast<std::size_t>(j) + static_cast<std::size_t>(ny) * static_cast<std::size_t>(k);
  };
  std::vector<std::uint64_t> bits(static_cast<std::size_t>(ny) * nz * W, 0);
  tbb::parallel_for(0, nz, [&](int k) {
    for (int j = 0; j < ny; ++j) {
      const std::uint8_t* f = box.flags.data() + box.idx(0, j, k);
      std::uint64_t* out = bits.data() + row_of(j, k) * W;
      for (int i = 0; i < nx; ++i)
        if (f[i] & set) out[i >> 6] |= std::uint64_t{1} << (i & 63);
    }
  });
  detail::tunnels26_words(
      nx, ny, nz, box.base, [&](int j, int k, int w) { return bits[row_of(j, k) * W + w]; },
      forward, slice_tested, slice_failed, slice_examples, max_examples);
}

/// tunnels26: unordered pairs (a, b) of points of Z^3 − O that are 26- but not 6-adjacent and
/// that no 6-path of points of Z^3 − O joins inside the box spanned by a and b. Edge pairs (two
/// coordinates differ): the two other voxels of their 2×2 square are both in O. Corner pairs:
/// no 6-path from a to b inside their 2×2×2 cube (equivalently no monotone one). A 26-connected
/// ray steps across O there (the paper's Fig. 2(a)); every O voxel of the window is 6-adjacent to
/// a or b, hence a surface point, so the step never visits I. Counting these steps is the same as
/// flooding Z^3 − I with 26-steps and counting the steps that cross O. Examples: a, the earlier
/// voxel of the pair in linear order.
///
/// Parameterised by the set X that the steps cross (kInO: tunnels26; kInI: i_tunnels26, pairs
/// of Z^3 − I crossing I, where a and b may be surface points). In both cases the pairs
/// examined are those with both ends in the box (bbox of O grown by one), which holds every
/// pair whose window meets X ⊆ O. `serial` (the reference) runs the coordinate form below in
/// one thread; otherwise tunnels26_words does the same tests 64 voxels at a time, in parallel.
CheckResult check_tunnels26(const Box& box, std::uint8_t set, const std::string& name,
                            const std::string& what, bool serial, std::size_t max_examples) {
  const std::vector<Coord> forward = detail::tunnel_forward_offsets();
  auto in_o = [&](Coord c) {  // in X
    return box.contains(c) && (box.flags[box.idx(c.i, c.j, c.k)] & set);
  };
  std::vector<std::size_t> slice_failed(box.nz, 0), slice_tested(box.nz, 0);
  std::vector<std::vector<Coord>> slice_examples(box.nz);
  const auto slice = [&](int k) {
    for (int j = 0; j < box.ny; ++j)
      for (int i = 0; i < box.nx; ++i) {
        const Coord a{i, j, k};
        if (in_o(a)) continue;
        for (Coord d : forward) {
          const Coord b = a + d;
          if (!box.contains(b) || in_o(b)) continue;
          ++slice_tested[k];
          Coord unit[3];  // a's neighbours towards b along each axis
          int axes = 0;
          for (int ax = 0; ax < 3; ++ax) {
            if (d[ax] == 0) continue;
            Coord u = a;
            u[ax] += d[ax];
            unit[axes++] = u;
          }
          bool tunnel;
          if (axes == 2) {
            tunnel = in_o(unit[0]) && in_o(unit[1]);
          } else {
            // 6-path a → u_s → a + e_s + e_t → b exists iff some u_s and some w_t (t ≠ s) are
            // free, where w_t = b − e_t.
            tunnel = true;
            for (int s = 0; s < 3 && tunnel; ++s) {
              if (in_o(unit[s])) continue;
              for (int t = 0; t < 3 && tunnel; ++t)
                if (t != s && !in_o(b - (unit[t] - a))) tunnel = false;
            }
          }
          if (tunnel) {
            ++slice_failed[k];
            if (slice_examples[k].size() < max_examples) slice_examples[k].push_back(a + box.base);
          }
        }
      }
  };
  if (serial)
    for (int k = 0; k < box.nz; ++k) slice(k);
  else
    tunnels26_words(box, set, forward, slice_tested, slice_failed, slice_examples, max_examples);
  return detail::tunnels_result(name, what, slice_tested, slice_failed, slice_examples,
                                max_examples);
}

/// Everything local to one surface point, computed in one parallel pass.
struct PointEval {
  enum : std::uint8_t { S26 = 1, S6 = 2, Mr26 = 4, Mr6 = 8, Simple26 = 16, Simple6 = 32 };
  std::uint8_t ok = 0;
  detail::MbaClass mba26 = detail::MbaClass::Interior, mba6 = detail::MbaClass::Interior;
};

CheckResult mba_result(std::string name, const Box& box, const std::vector<PointEval>& eval,
                       bool pair26, std::size_t max_examples) {
  std::array<std::size_t, detail::kMbaClassCount> counts{};
  std::vector<std::uint8_t> ok(eval.size());
  for (std::size_t s = 0; s < eval.size(); ++s) {
    const detail::MbaClass c = pair26 ? eval[s].mba26 : eval[s].mba6;
    ++counts[static_cast<int>(c)];
    ok[s] = c == detail::MbaClass::Surface;
  }
  CheckResult r = tally(std::move(name), box, ok, max_examples, "are not of class surface");
  for (int c = 0; c < detail::kMbaClassCount; ++c)
    if (counts[c])
      r.histogram[detail::mba_class_cname(static_cast<detail::MbaClass>(c))] = counts[c];
  return r;
}

}  // namespace

std::vector<CheckResult> check_object(const ClassifiedScene& scene, ObjectId object,
                                      const CheckOptions& options) {
  const std::size_t max_examples = static_cast<std::size_t>(std::max(0, options.max_examples));
  ProgressScope progress("check", 9);  // phases
  const Box box = make_box(scene, object, options.reference);
  progress.advance();
  const auto& t = detail::nb_tables();

  std::vector<PointEval> eval(box.surface.size());
  tbb::enumerable_thread_specific<NbMemo> s_memo, o_memo;
  const bool reference = options.reference;
  const auto evaluate = [&](const tbb::blocked_range<std::size_t>& r) {
    NbMemo& sm = s_memo.local();
    NbMemo& om = o_memo.local();
    for (std::size_t s = r.begin(); s != r.end(); ++s) {
      const std::size_t id = box.surface[s];
      const NbMask O = box.gather(id, kInO), S = box.gather(id, kInS), I = box.gather(id, kInI);
      PointEval& e = eval[s];
      if (I & t.n26) e.ok |= PointEval::S26;
      if (I & t.n6) e.ok |= PointEval::S6;
      const std::uint16_t sv = reference ? s_results(S) : sm.get(S, s_results);
      const std::uint16_t ov = reference ? o_results(O) : om.get(O, o_results);
      if (sv & 1) e.ok |= PointEval::Mr26;
      if (sv & 2) e.ok |= PointEval::Mr6;
      if (ov & 1) e.ok |= PointEval::Simple26;
      if (ov & 2) e.ok |= PointEval::Simple6;
      e.mba26 = static_cast<detail::MbaClass>((sv >> 2) & 15);
      e.mba6 = static_cast<detail::MbaClass>((sv >> 6) & 15);
    }
  };
  // The reference evaluates every point directly, in one thread.
  if (reference)
    evaluate(tbb::blocked_range<std::size_t>(0, eval.size()));
  else
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, eval.size(), 256), evaluate);
  progress.advance();
  auto flag = [&](std::uint8_t bit) {
    std::vector<std::uint8_t> ok(eval.size());
    for (std::size_t s = 0; s < eval.size(); ++s) ok[s] = (eval[s].ok & bit) != 0;
    return ok;
  };

  std::vector<CheckResult> out;
  out.push_back(check_o6_connected(box, max_examples));
  out.push_back(tally("s26_touches_inside", box, flag(PointEval::S26), max_examples,
                      "have no 26-neighbour in I"));
  out.push_back(tally("s6_touches_inside", box, flag(PointEval::S6), max_examples,
                      "have no 6-neighbour in I"));
  // separating(α) and separating_components(α) share the α-components of Z^3 − S; one
  // box-sized label array at a time (the S-components are kept per surface point only).
  const Connectivity alphas[2] = {Connectivity::Six, Connectivity::TwentySix};
  std::vector<std::int32_t> comp_of;  // S-component (26-component of S) per surface point
  int K = 0;                          // number of S-components
  if (!reference) {
    std::unique_ptr<std::int32_t[]> s_label;
    K = label_components(box, kInS, kInS, Connectivity::TwentySix, s_label);
    comp_of.resize(box.surface.size());
    for (std::size_t s = 0; s < comp_of.size(); ++s) comp_of[s] = s_label[box.surface[s]];
  }
  progress.advance();
  CheckResult components[2];
  for (int a = 0; a < 2; ++a) {
    std::unique_ptr<std::int32_t[]> label;
    const int comps = label_components(box, kInS, 0, alphas[a], label);
    out.push_back(check_separating(box, alphas[a], label.get(), comps, max_examples));
    components[a] = reference ? check_separating_components_reference(box, alphas[a], max_examples)
                              : check_separating_components(box, alphas[a], comp_of, K, label.get(),
                                                            comps, max_examples);
    progress.advance();
  }
  out.push_back(tally("mr(26,6)", box, flag(PointEval::Mr26), max_examples, "fail"));
  out.push_back(tally("mr(6,26)", box, flag(PointEval::Mr6), max_examples, "fail"));
  out.push_back(mba_result("mba_class(26,6)", box, eval, true, max_examples));
  out.push_back(mba_result("mba_class(6,26)", box, eval, false, max_examples));
  // simple(κ,λ) is informational: pass means every surface point is simple for X = O.
  out.push_back(
      tally("simple(26,6)", box, flag(PointEval::Simple26), max_examples, "are not simple"));
  out.push_back(
      tally("simple(6,26)", box, flag(PointEval::Simple6), max_examples, "are not simple"));
  progress.advance();
  out.push_back(check_well_composed(box, kInO, "well_composed(O)", max_examples));
  out.push_back(check_well_composed(box, kInI, "well_composed(I)", max_examples));
  progress.advance();
  out.push_back(check_tunnels26(box, kInO, "tunnels26", "O", reference, max_examples));
  progress.advance();
  out.push_back(std::move(components[0]));
  out.push_back(std::move(components[1]));
  out.push_back(check_tunnels26(box, kInI, "i_tunnels26", "I", reference, max_examples));
  progress.advance();
  return out;
}

}  // namespace vox
