// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Brute-force oracles for the surface tests: plain coordinate lists, std::set, BFS with
// vox::adjacent, and whole-grid floods on a grid padded by one layer. Slow and obvious on
// purpose; they share no code with libvox/src/surface.

#include <array>
#include <cstdlib>
#include <functional>
#include <map>
#include <queue>
#include <random>
#include <set>
#include <vector>

#include "vox/core/grid.hpp"
#include "vox/core/scene.hpp"

namespace vox::test {

inline int l1(Coord c) {
  return std::abs(c.i) + std::abs(c.j) + std::abs(c.k);
}
inline int linf(Coord c) {
  return std::max({std::abs(c.i), std::abs(c.j), std::abs(c.k)});
}
inline int nb_index(Coord o) {
  return (o.i + 1) + 3 * (o.j + 1) + 9 * (o.k + 1);
}

/// Components (as coordinate lists) of `pts` under α-adjacency, in order of first member.
inline std::vector<std::vector<Coord>> components(const std::vector<Coord>& pts,
                                                  Connectivity alpha) {
  std::vector<int> comp(pts.size(), -1);
  std::vector<std::vector<Coord>> out;
  for (std::size_t s = 0; s < pts.size(); ++s) {
    if (comp[s] >= 0) continue;
    const int c = static_cast<int>(out.size());
    out.emplace_back();
    std::queue<std::size_t> q;
    q.push(s);
    comp[s] = c;
    while (!q.empty()) {
      const std::size_t a = q.front();
      q.pop();
      out[c].push_back(pts[a]);
      for (std::size_t b = 0; b < pts.size(); ++b)
        if (comp[b] < 0 && adjacent(pts[a], pts[b], alpha)) {
          comp[b] = c;
          q.push(b);
        }
    }
  }
  return out;
}

inline bool any_adjacent(const std::vector<Coord>& comp, Coord p, Connectivity alpha) {
  for (Coord c : comp)
    if (adjacent(c, p, alpha)) return true;
  return false;
}

/// Offsets o ∈ N*26(0) with in[o] == want and l1(o) ≤ max_l1.
inline std::vector<Coord> offsets_where(const std::array<bool, 27>& in, bool want, int max_l1 = 3) {
  std::vector<Coord> pts;
  for (int dz = -1; dz <= 1; ++dz)
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        const Coord o{dx, dy, dz};
        if (l1(o) == 0 || l1(o) > max_l1) continue;
        if (in[nb_index(o)] == want) pts.push_back(o);
      }
  return pts;
}

/// Bertrand: T26 = #26-components of X ∩ N*26; T6 = #6-components of X ∩ N*18 6-adjacent to 0.
inline int oracle_t(const std::array<bool, 27>& X, Connectivity alpha, bool complement = false) {
  if (alpha == Connectivity::TwentySix)
    return static_cast<int>(components(offsets_where(X, !complement), alpha).size());
  int n = 0;
  for (auto& c : components(offsets_where(X, !complement, 2), Connectivity::Six))
    n += any_adjacent(c, {0, 0, 0}, Connectivity::Six);
  return n;
}

inline bool oracle_simple(const std::array<bool, 27>& X, Connectivity kappa) {
  const Connectivity lambda =
      kappa == Connectivity::TwentySix ? Connectivity::Six : Connectivity::TwentySix;
  return oracle_t(X, kappa) == 1 && oracle_t(X, lambda, true) == 1;
}

/// Morgenthaler–Rosenfeld on the full 3×3×3 cube, as DESIGN.md words it.
inline bool oracle_mr(const std::array<bool, 27>& S, Connectivity m) {
  const Connectivity n = m == Connectivity::TwentySix ? Connectivity::Six : Connectivity::TwentySix;
  const Coord p{0, 0, 0};
  const auto sc = components(offsets_where(S, true), m);
  if (sc.size() != 1 || !any_adjacent(sc[0], p, m)) return false;
  std::vector<std::vector<Coord>> ab;
  for (auto& c : components(offsets_where(S, false), n))
    if (any_adjacent(c, p, n)) ab.push_back(c);
  if (ab.size() != 2) return false;
  for (Coord q : sc[0])
    if (adjacent(q, p, m) && (!any_adjacent(ab[0], q, n) || !any_adjacent(ab[1], q, n)))
      return false;
  return true;
}

inline std::array<bool, 27> random_nb(std::mt19937& rng, double density) {
  std::bernoulli_distribution bit(density);
  std::array<bool, 27> X{};
  for (int b = 0; b < 27; ++b) X[b] = b != 13 && bit(rng);
  return X;
}

/// Scene with one grid and ids given by f(coord).
inline Scene make_scene(std::array<int, 3> dims, const std::function<ObjectId(Coord)>& f) {
  Scene s;
  s.ids = IdGrid(GridSpec{dims, Vec3::Zero(), 1.0});
  for (int k = 0; k < dims[2]; ++k)
    for (int j = 0; j < dims[1]; ++j)
      for (int i = 0; i < dims[0]; ++i) s.ids.at({i, j, k}) = f({i, j, k});
  s.recount();
  return s;
}

/// Whole-grid oracle for one object on the grid padded by `pad` layers (outside = empty).
/// S and I are recomputed here from the ids (border6 or border26).
struct PaddedObject {
  std::array<int, 3> dims{};  // padded dims
  int pad = 2;
  std::vector<char> o, s;
  std::size_t at(Coord c) const {
    return static_cast<std::size_t>(c.i) +
           dims[0] * (static_cast<std::size_t>(c.j) + dims[1] * c.k);
  }
  bool contains(Coord c) const {
    return c.i >= 0 && c.j >= 0 && c.k >= 0 && c.i < dims[0] && c.j < dims[1] && c.k < dims[2];
  }
  bool in_o(Coord c) const { return contains(c) && o[at(c)]; }
  bool in_s(Coord c) const { return contains(c) && s[at(c)]; }
  bool in_i(Coord c) const { return in_o(c) && !in_s(c); }
  Coord to_grid(Coord c) const { return c - Coord{pad, pad, pad}; }
  template <class F>
  void for_each(F&& f) const {
    for (int k = 0; k < dims[2]; ++k)
      for (int j = 0; j < dims[1]; ++j)
        for (int i = 0; i < dims[0]; ++i) f(Coord{i, j, k});
  }
};

inline PaddedObject padded(const Scene& scene, ObjectId id, Border border, int pad = 2) {
  PaddedObject P;
  P.pad = pad;
  const auto d = scene.spec().dims;
  P.dims = {d[0] + 2 * pad, d[1] + 2 * pad, d[2] + 2 * pad};
  P.o.assign(static_cast<std::size_t>(P.dims[0]) * P.dims[1] * P.dims[2], 0);
  P.s = P.o;
  P.for_each([&](Coord c) {
    const Coord g = P.to_grid(c);
    P.o[P.at(c)] = scene.spec().contains(g) && scene.ids.at(g) == id;
  });
  const Connectivity a = border == Border::Six ? Connectivity::Six : Connectivity::TwentySix;
  P.for_each([&](Coord c) {
    if (!P.o[P.at(c)]) return;
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const Coord q = c + Coord{dx, dy, dz};
          if (adjacent(c, q, a) && !P.in_o(q)) P.s[P.at(c)] = 1;
        }
  });
  return P;
}

/// Component label of every point with member(c), flood with α over the padded grid.
inline int flood(const PaddedObject& P, const std::function<bool(Coord)>& member,
                 Connectivity alpha, std::vector<int>& label) {
  label.assign(P.o.size(), -1);
  int n = 0;
  P.for_each([&](Coord seed) {
    if (!member(seed) || label[P.at(seed)] >= 0) return;
    std::queue<Coord> q;
    q.push(seed);
    label[P.at(seed)] = n;
    while (!q.empty()) {
      const Coord c = q.front();
      q.pop();
      for (int dz = -1; dz <= 1; ++dz)
        for (int dy = -1; dy <= 1; ++dy)
          for (int dx = -1; dx <= 1; ++dx) {
            const Coord d = c + Coord{dx, dy, dz};
            if (!P.contains(d) || !adjacent(c, d, alpha) || !member(d) || label[P.at(d)] >= 0)
              continue;
            label[P.at(d)] = n;
            q.push(d);
          }
    }
    ++n;
  });
  return n;
}

/// 27 booleans of `pred` around c.
inline std::array<bool, 27> nb_of(Coord c, const std::function<bool(Coord)>& pred) {
  std::array<bool, 27> X{};
  for (int dz = -1; dz <= 1; ++dz)
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        const Coord o{dx, dy, dz};
        if (l1(o) > 0) X[nb_index(o)] = pred(c + o);
      }
  return X;
}

}  // namespace vox::test
