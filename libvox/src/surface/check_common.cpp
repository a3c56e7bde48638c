// SPDX-License-Identifier: GPL-3.0-or-later
// The parts of the surface checks shared by the dense and the packed check_object
// (surface/check_common.hpp).
#include "surface/check_common.hpp"

#include <algorithm>
#include <climits>
#include <cstddef>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "vox/core/error.hpp"

namespace vox {
namespace detail {

CheckResult make_result(std::string name, std::size_t tested, std::size_t failed,
                        std::vector<Coord> examples, std::string detail) {
  CheckResult r;
  r.name = std::move(name);
  r.tested = tested;
  r.failed = failed;
  r.pass = failed == 0;
  r.fraction =
      tested == 0 ? 1.0 : static_cast<double>(tested - failed) / static_cast<double>(tested);
  r.examples = std::move(examples);
  r.detail = std::move(detail);
  return r;
}

CheckResult point_result(std::string name, std::size_t tested, std::size_t failed,
                         std::vector<Coord> examples, const std::string& what) {
  std::string detail =
      std::to_string(failed) + " of " + std::to_string(tested) + " surface points " + what;
  return make_result(std::move(name), tested, failed, std::move(examples), std::move(detail));
}

int number_components(const BoxRuns& R, int ny, int nz, Connectivity alpha,
                      std::vector<std::int32_t>& comp) {
  const std::vector<RowRun>& runs = R.runs;
  const std::vector<std::size_t>& row_start = R.row_start;
  if (runs.size() >= UINT32_MAX)
    throw InvalidInput("check_object: 2^32 - 1 or more runs in the object's box");
  auto row_of = [&](int j, int k) {
    return static_cast<std::size_t>(j) + static_cast<std::size_t>(ny) * static_cast<std::size_t>(k);
  };
  // Union-find over runs; the root is the smallest run index (the first run in order).
  std::vector<std::uint32_t> parent(runs.size());
  for (std::size_t r = 0; r < parent.size(); ++r) parent[r] = static_cast<std::uint32_t>(r);
  auto find = [&](std::uint32_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  auto unite = [&](std::uint32_t x, std::uint32_t y) {
    x = find(x);
    y = find(y);
    if (x == y) return;
    if (x < y) std::swap(x, y);
    parent[x] = y;
  };
  const bool six = alpha == Connectivity::Six;
  const int slack = six ? 0 : 1;  // 26: x ranges may be one voxel apart
  // Earlier neighbour rows (dj, dk): 6: (−1, 0), (0, −1); 26: also (−1, −1), (1, −1).
  const int nbr[4][2] = {{-1, 0}, {0, -1}, {-1, -1}, {1, -1}};
  const int nnbr = six ? 2 : 4;
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j) {
      const std::size_t r = row_of(j, k);
      for (int t = 0; t < nnbr; ++t) {
        const int j2 = j + nbr[t][0], k2 = k + nbr[t][1];
        if (j2 < 0 || j2 >= ny || k2 < 0) continue;
        const std::size_t r2 = row_of(j2, k2);
        // Merge-walk the two sorted run lists; the run that ends first is done.
        std::size_t a = row_start[r], b = row_start[r2];
        const std::size_t ae = row_start[r + 1], be = row_start[r2 + 1];
        while (a < ae && b < be) {
          if (runs[a].i0 < runs[b].i1 + slack && runs[b].i0 < runs[a].i1 + slack)
            unite(static_cast<std::uint32_t>(a), static_cast<std::uint32_t>(b));
          if (runs[a].i1 < runs[b].i1)
            ++a;
          else
            ++b;
        }
      }
    }
  // Component numbers in the order of each component's first run.
  comp.resize(runs.size());
  int comps = 0;
  for (std::size_t r = 0; r < runs.size(); ++r) {
    const std::uint32_t root = find(static_cast<std::uint32_t>(r));
    comp[r] = root == r ? comps++ : comp[root];
  }
  return comps;
}

std::uint16_t s_results(NbMask S) {
  const auto& t = nb_tables();
  const NbMask Sbar = ~S & t.n26;
  std::uint16_t v = 0;
  if (is_mr_surface_point(S, Connectivity::TwentySix)) v |= 1;
  if (is_mr_surface_point(S, Connectivity::Six)) v |= 2;
  v |= static_cast<std::uint16_t>(static_cast<int>(mba_class(t26(S), t6(Sbar))) << 2);
  v |= static_cast<std::uint16_t>(static_cast<int>(mba_class(t6(S), t26(Sbar))) << 6);
  return v;
}

std::uint16_t o_results(NbMask O) {
  std::uint16_t v = 0;
  if (is_simple(O, Connectivity::TwentySix)) v |= 1;
  if (is_simple(O, Connectivity::Six)) v |= 2;
  return v;
}

ComponentGraph component_graph(std::vector<std::uint64_t> edges_in, int m, int K) {
  ComponentGraph g;
  std::vector<std::uint64_t>& edges = g.edges;
  edges = std::move(edges_in);
  std::sort(edges.begin(), edges.end());
  edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
  auto edge_c = [&](std::size_t e) { return static_cast<int>(edges[e] >> 32); };
  auto edge_l = [&](std::size_t e) { return static_cast<int>(edges[e] & 0xffffffffu); };

  // Undirected CSR over nodes 0..m−1 (L) and m..m+K−1 (C).
  const std::size_t N = static_cast<std::size_t>(m) + static_cast<std::size_t>(K);
  std::vector<std::size_t> start(N + 1, 0);
  for (std::size_t e = 0; e < edges.size(); ++e) {
    ++start[static_cast<std::size_t>(edge_l(e)) + 1];
    ++start[static_cast<std::size_t>(m + edge_c(e)) + 1];
  }
  for (std::size_t v = 0; v < N; ++v) start[v + 1] += start[v];
  std::vector<std::uint32_t> adj(start[N]);
  {
    std::vector<std::size_t> fill(start.begin(), start.end() - 1);
    for (std::size_t e = 0; e < edges.size(); ++e) {
      const std::uint32_t l = static_cast<std::uint32_t>(edge_l(e));
      const std::uint32_t c = static_cast<std::uint32_t>(m + edge_c(e));
      adj[fill[l]++] = c;
      adj[fill[c]++] = l;
    }
  }
  // C's adjacency (its L neighbours, ascending) is edges[c_start[c], c_start[c + 1]).
  std::vector<std::size_t>& c_start = g.c_start;
  c_start.assign(static_cast<std::size_t>(K) + 1, 0);
  for (std::size_t e = 0; e < edges.size(); ++e) ++c_start[static_cast<std::size_t>(edge_c(e)) + 1];
  for (int c = 0; c < K; ++c) c_start[c + 1] += c_start[c];

  // Iterative DFS: discovery time, low point and parent of every node.
  constexpr std::uint32_t kNone = UINT32_MAX;
  std::vector<std::uint32_t> disc(N, kNone), low(N), parent(N, kNone);
  std::vector<std::size_t> next(start.begin(), start.end() - 1);
  std::vector<std::uint32_t> stack;
  std::uint32_t timer = 0;
  int roots = 0;
  for (std::size_t r = 0; r < N; ++r) {
    if (disc[r] != kNone) continue;
    ++roots;
    disc[r] = low[r] = timer++;
    stack.push_back(static_cast<std::uint32_t>(r));
    while (!stack.empty()) {
      const std::uint32_t v = stack.back();
      if (next[v] < start[v + 1]) {
        const std::uint32_t u = adj[next[v]++];
        if (disc[u] == kNone) {
          parent[u] = v;
          disc[u] = low[u] = timer++;
          stack.push_back(u);
        } else if (u != parent[v]) {  // edges are simple: the one to the parent is the tree edge
          low[v] = std::min(low[v], disc[u]);
        }
      } else {
        stack.pop_back();
        if (parent[v] != kNone) low[parent[v]] = std::min(low[parent[v]], low[v]);
      }
    }
  }
  // Per C: the components of G − C and the one holding each neighbour L. Piece 0 is the
  // part containing C's DFS parent (absent for a root); each child subtree u with
  // low[u] >= disc[C] (all of them at a root) is a piece of its own; other child subtrees
  // reach above C and join piece 0.
  g.complement_comps.assign(static_cast<std::size_t>(K), 0);
  g.piece.assign(edges.size(), 0);
  std::vector<std::uint32_t> children;
  std::vector<std::int32_t> child_piece;
  for (int c = 0; c < K; ++c) {
    const std::uint32_t v = static_cast<std::uint32_t>(m + c);
    const bool root = parent[v] == kNone;
    children.clear();
    child_piece.clear();
    int pieces = root ? 0 : 1;
    for (std::size_t a = start[v]; a < start[v + 1]; ++a)
      if (parent[adj[a]] == v) children.push_back(adj[a]);
    std::sort(children.begin(), children.end(),
              [&](std::uint32_t x, std::uint32_t y) { return disc[x] < disc[y]; });
    for (std::uint32_t u : children)
      child_piece.push_back(root || low[u] >= disc[v] ? pieces++ : 0);
    g.complement_comps[static_cast<std::size_t>(c)] = roots - 1 + pieces;
    for (std::size_t e = c_start[c]; e < c_start[c + 1]; ++e) {
      const std::uint32_t l = static_cast<std::uint32_t>(edge_l(e));
      if (disc[l] < disc[v]) continue;  // an ancestor: piece 0
      // A descendant: subtrees are contiguous in discovery order, so l lies in the subtree of
      // the last child discovered before it.
      const auto it =
          std::upper_bound(children.begin(), children.end(), disc[l],
                           [&](std::uint32_t t, std::uint32_t u) { return t < disc[u]; });
      g.piece[e] = child_piece[static_cast<std::size_t>(it - children.begin()) - 1];
    }
  }
  return g;
}

CheckResult separating_components_result(Connectivity alpha,
                                         const std::vector<int>& complement_comps,
                                         std::vector<std::uint8_t> comp_fails, std::size_t tested,
                                         std::size_t failed, std::vector<Coord> examples) {
  const std::size_t K = complement_comps.size();
  std::size_t not_two = 0;
  for (std::size_t c = 0; c < K; ++c)
    if (complement_comps[c] != 2) comp_fails[c] = 1, ++not_two;
  std::size_t failing = 0;
  for (std::uint8_t f : comp_fails) failing += f;
  const std::string a = std::to_string(neighbour_count(alpha));
  CheckResult r =
      point_result("separating_components(" + a + ")", tested, failed, std::move(examples),
                   "fail (component not separating, or not " + a + "-adjacent to both sides)");
  r.detail = "S has " + std::to_string(K) + " 26-components, " + std::to_string(failing) +
             " fail (" + std::to_string(not_two) + " with Z^3-C not two " + a + "-components); " +
             r.detail;
  return r;
}

std::vector<Coord> tunnel_forward_offsets() {
  std::vector<Coord> forward;
  for (int q = 6; q < 26; ++q) {
    const Coord o = kOffsets26[q];
    if (o.k > 0 || (o.k == 0 && (o.j > 0 || (o.j == 0 && o.i > 0)))) forward.push_back(o);
  }
  return forward;
}

CheckResult tunnels_result(const std::string& name, const std::string& what,
                           const std::vector<std::size_t>& slice_tested,
                           const std::vector<std::size_t>& slice_failed,
                           const std::vector<std::vector<Coord>>& slice_examples,
                           std::size_t max_examples) {
  std::size_t failed = 0, tested = 0;
  std::vector<Coord> examples;
  for (std::size_t k = 0; k < slice_failed.size(); ++k) {
    failed += slice_failed[k];
    tested += slice_tested[k];
    for (Coord c : slice_examples[k])
      if (examples.size() < max_examples) examples.push_back(c);
  }
  return make_result(name, tested, failed, std::move(examples),
                     std::to_string(failed) + " 26-steps cross " + what);
}

}  // namespace detail

}  // namespace vox
