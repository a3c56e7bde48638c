// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// \file Private: the parts of the surface-topology checks shared by the dense form (checks.cpp,
/// on a byte-flag box) and the packed form (packed_checks.cpp, on bit planes and row runs), so
/// that both word their results identically: result assembly, union-find over row runs, the
/// memoized 3×3×3 predicates, the graph of S-components and complement components behind
/// separating_components, and the word-parallel tunnel test.

#include <algorithm>
#include <bit>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <vector>

#include <tbb/parallel_for.h>

#include "surface/local_topology.hpp"
#include "vox/core/grid.hpp"
#include "vox/surface/surface.hpp"

namespace vox::detail {

/// A result with fraction and pass (failed == 0) filled in.
CheckResult make_result(std::string name, std::size_t tested, std::size_t failed,
                        std::vector<Coord> examples, std::string detail);

/// A per-surface-point check over `tested` points: detail "F of N surface points <what>".
CheckResult point_result(std::string name, std::size_t tested, std::size_t failed,
                         std::vector<Coord> examples, const std::string& what);

/// A maximal run [i0, i1) of voxels of some set in one row of a box.
struct RowRun {
  std::int32_t i0, i1;
};

/// The runs of a set on a box of ny × nz rows, row by row in linear order: row r = j + ny·k
/// holds runs [row_start[r], row_start[r + 1]), ascending.
struct BoxRuns {
  std::vector<RowRun> runs;
  std::vector<std::size_t> row_start;
};

/// α-components of the runs (6: runs of rows (j±1, k), (j, k±1) with overlapping x ranges;
/// 26: rows within one in j and k, x ranges within one voxel), by serial union-find over the
/// runs. comp[r] = component of run r, numbered in the order of each component's first run
/// (i.e. first voxel in linear order). Returns the number of components.
/// \throws InvalidInput for 2^32 − 1 runs or more.
int number_components(const BoxRuns& R, int ny, int nz, Connectivity alpha,
                      std::vector<std::int32_t>& comp);

/// Memo of the 3×3×3 predicates: the results are pure functions of a 26-bit neighbourhood, and
/// a surface repeats few distinct neighbourhoods, so a direct-mapped table per thread turns most
/// component floods into one lookup. Bits of the value: see s_results / o_results.
class NbMemo {
 public:
  NbMemo() : m_keys(kSize, 0), m_values(kSize, 0) {}
  template <class F>
  std::uint16_t get(NbMask key, F&& compute) {
    const std::size_t slot = (key * 0x9E3779B1u) >> (32 - kBits);
    const std::uint32_t tagged = key | 0x80000000u;  // never 0: empty slots hold 0
    if (m_keys[slot] != tagged) {
      m_keys[slot] = tagged;
      m_values[slot] = compute(key);
    }
    return m_values[slot];
  }

 private:
  static constexpr int kBits = 14;
  static constexpr std::size_t kSize = std::size_t{1} << kBits;
  std::vector<std::uint32_t> m_keys;
  std::vector<std::uint16_t> m_values;
};

/// Functions of S ∩ N*26(p): bit 0 mr(26,6), bit 1 mr(6,26), bits 2-5 mba(26,6) class, bits 6-9
/// mba(6,26) class.
std::uint16_t s_results(NbMask S);
/// Functions of O ∩ N*26(p): bit 0 simple(26,6), bit 1 simple(6,26).
std::uint16_t o_results(NbMask O);

/// The bipartite graph G of separating_components(α): nodes are the m α-components L of
/// Z^3 − S and the K S-components C, with an edge C–L iff some point of C is α-adjacent to L.
/// For each C, the α-components of Z^3 − C are the connected components of G − C (see
/// checks.cpp); one DFS (Tarjan's low points) gives their number and which of them holds each
/// neighbour L of C.
struct ComponentGraph {
  std::vector<std::uint64_t> edges;   ///< C << 32 | L, sorted, unique
  std::vector<std::size_t> c_start;   ///< C's edges are edges[c_start[C], c_start[C + 1])
  std::vector<int> complement_comps;  ///< per C: α-components of Z^3 − C
  std::vector<std::int32_t> piece;    ///< per edge: the component of G − C holding L
  /// The piece of edge (c, l). \pre the edge exists.
  std::int32_t piece_of(int c, std::int32_t l) const {
    const auto e0 = edges.begin() + static_cast<std::ptrdiff_t>(c_start[c]);
    const auto e1 = edges.begin() + static_cast<std::ptrdiff_t>(c_start[c + 1]);
    const std::uint64_t key = static_cast<std::uint64_t>(c) << 32 | static_cast<std::uint32_t>(l);
    return piece[static_cast<std::size_t>(std::lower_bound(e0, e1, key) - edges.begin())];
  }
};
/// From the edges (any order, duplicates allowed), m complement components and K S-components.
ComponentGraph component_graph(std::vector<std::uint64_t> edges, int m, int K);

/// separating_components(α) from the per-point tally (tested = |S|, failed, first examples),
/// the complement counts per S-component and which S-components hold a failing point.
CheckResult separating_components_result(Connectivity alpha,
                                         const std::vector<int>& complement_comps,
                                         std::vector<std::uint8_t> comp_fails, std::size_t tested,
                                         std::size_t failed, std::vector<Coord> examples);

/// The non-6 offsets with first nonzero of (k, j, i) positive (one per unordered 26-pair).
std::vector<Coord> tunnel_forward_offsets();

/// The tests of tunnels26 (checks.cpp, check_tunnels26) on 64 voxels at a time on a box of
/// nx × ny × nz voxels whose local (0,0,0) is `base`: word(j, k, w) is word w of row (j, k) of
/// the set X (bit b = voxel 64w + b; bits at and beyond nx are 0). For every forward offset d
/// the pair, unit-neighbour and b − e_t voxels of a whole word of a's are shifted words of the
/// rows involved. Per slice k: pairs examined, tunnel pairs and the first examples (in the order
/// of the coordinate form: a in linear order, then d in `forward` order). Rows and bits outside
/// the box hold no X; a pair counts only if b is in the box. Parallel over slices (TBB).
template <class Word>
void tunnels26_words(int nx, int ny, int nz, Coord base, Word&& word_of,
                     const std::vector<Coord>& forward, std::vector<std::size_t>& slice_tested,
                     std::vector<std::size_t>& slice_failed,
                     std::vector<std::vector<Coord>>& slice_examples, std::size_t max_examples) {
  const int W = (nx + 63) / 64;
  const std::uint64_t last_mask = nx % 64 ? (std::uint64_t{1} << (nx % 64)) - 1 : ~std::uint64_t{0};
  auto valid = [&](int w, int dx) {  // a's positions in the box whose x + dx is in the box too
    std::uint64_t m = w + 1 == W ? last_mask : ~std::uint64_t{0};
    if (dx > 0 && w + 1 == W) m &= m >> 1;         // x + 1 < nx
    if (dx < 0 && w == 0) m &= ~std::uint64_t{1};  // x − 1 >= 0
    return m;
  };
  const int nd = static_cast<int>(forward.size());
  tbb::parallel_for(0, nz, [&](int k) {
    std::size_t tested = 0, failed = 0;
    std::vector<Coord>& examples = slice_examples[static_cast<std::size_t>(k)];
    std::uint64_t tunnel[26];
    // The rows (j + dj, k + dk), dj ∈ {−1, 0, 1}, dk ∈ {0, 1}, that the pairs of row j touch,
    // each seen from a's positions shifted by di ∈ {−1, 0, 1} (zero outside the box), and per
    // word the X of all six rows.
    std::vector<std::uint64_t> rows(static_cast<std::size_t>(18 * W)), near(W);
    auto word = [&](Coord o, int w) {
      return rows[static_cast<std::size_t>((((o.j + 1) + 3 * o.k) * 3 + (o.i + 1)) * W + w)];
    };
    bool in_range[26];
    for (int j = 0; j < ny; ++j) {
      for (int n = 0; n < nd; ++n)
        in_range[n] = j + forward[n].j >= 0 && j + forward[n].j < ny && k + forward[n].k < nz;
      std::fill(near.begin(), near.end(), 0);
      bool any_x = false;
      for (int q = 0; q < 6; ++q) {
        const int jj = j + q % 3 - 1, kk = k + q / 3;
        std::uint64_t* r = rows.data() + static_cast<std::size_t>(q * 3 * W);
        if (jj < 0 || jj >= ny || kk >= nz) {
          std::fill(r, r + 3 * W, 0);
          continue;
        }
        for (int w = 0; w < W; ++w) {
          r[W + w] = word_of(jj, kk, w);
          near[w] |= r[W + w];
          any_x = any_x || r[W + w];
        }
      }
      if (!any_x) {  // no X around the row: every pair with a in it is examined, none tunnels
        for (int n = 0; n < nd; ++n)
          if (in_range[n]) tested += static_cast<std::size_t>(nx - std::abs(forward[n].i));
        continue;
      }
      for (int q = 0; q < 6; ++q) {
        std::uint64_t* r = rows.data() + static_cast<std::size_t>(q * 3 * W);
        for (int w = 0; w < W; ++w) {
          const std::uint64_t x = r[W + w];
          r[w] = (x << 1) | (w > 0 ? r[W + w - 1] >> 63 : 0);              // di = −1
          r[2 * W + w] = (x >> 1) | (w + 1 < W ? r[W + w + 1] << 63 : 0);  // di = +1
        }
      }
      for (int w = 0; w < W; ++w) {
        const std::uint64_t A = ~word({0, 0, 0}, w) & valid(w, 0);
        if (!A) continue;
        // No X in the words w − 1 .. w + 1 of rows (j − 1 .. j + 1, k .. k + 1): every pair of
        // the word is examined and none is a tunnel (most of the box away from X).
        if (!(near[w] | (w > 0 ? near[w - 1] : 0) | (w + 1 < W ? near[w + 1] : 0))) {
          for (int n = 0; n < nd; ++n)
            if (in_range[n])
              tested += static_cast<std::size_t>(std::popcount(A & valid(w, forward[n].i)));
          continue;
        }
        std::uint64_t any = 0;
        for (int n = 0; n < nd; ++n) {
          const Coord d = forward[n];
          tunnel[n] = 0;
          if (!in_range[n]) continue;
          const std::uint64_t pairs = A & ~word(d, w) & valid(w, d.i);
          tested += static_cast<std::size_t>(std::popcount(pairs));
          if (!pairs) continue;
          // u_ax = a + d_ax e_ax and w_ax = b − d_ax e_ax for the axes where d is nonzero.
          std::uint64_t u[3] = {0, 0, 0}, wt[3] = {0, 0, 0};
          int axes = 0;
          for (int ax = 0; ax < 3; ++ax) {
            if (d[ax] == 0) continue;
            Coord e{0, 0, 0};
            e[ax] = d[ax];
            u[axes] = word(e, w);
            wt[axes] = word(d - e, w);
            ++axes;
          }
          std::uint64_t t;
          if (axes == 2) {
            t = pairs & u[0] & u[1];
          } else {
            t = pairs & (u[0] | (wt[1] & wt[2])) & (u[1] | (wt[0] & wt[2])) &
                (u[2] | (wt[0] & wt[1]));
          }
          tunnel[n] = t;
          any |= t;
          failed += static_cast<std::size_t>(std::popcount(t));
        }
        for (std::uint64_t m = any; m && examples.size() < max_examples; m &= m - 1) {
          const int bit = std::countr_zero(m);
          for (int n = 0; n < nd && examples.size() < max_examples; ++n)
            if (tunnel[n] >> bit & 1) examples.push_back(Coord{64 * w + bit, j, k} + base);
        }
      }
    }
    slice_tested[static_cast<std::size_t>(k)] = tested;
    slice_failed[static_cast<std::size_t>(k)] = failed;
  });
}

/// tunnels26 / i_tunnels26 from the per-slice counts and examples (slices in order).
CheckResult tunnels_result(const std::string& name, const std::string& what,
                           const std::vector<std::size_t>& slice_tested,
                           const std::vector<std::size_t>& slice_failed,
                           const std::vector<std::vector<Coord>>& slice_examples,
                           std::size_t max_examples);

}  // namespace vox::detail
