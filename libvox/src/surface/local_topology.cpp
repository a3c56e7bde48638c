// SPDX-License-Identifier: GPL-3.0-or-later
// Local (3×3×3) topology: Bertrand's topological numbers, Morgenthaler–Rosenfeld simple surface
// points and the Malandain–Bertrand–Ayache classes. Component counting on the 26 neighbours
// with precomputed adjacency masks; no lookup table.
#include <bit>
#include <string>

#include "surface/local_topology.hpp"
#include "vox/core/error.hpp"
#include "vox/surface/surface.hpp"

namespace vox {
namespace detail {
namespace {

constexpr int iabs(int v) {
  return v < 0 ? -v : v;
}

constexpr NbTables make_tables() {
  NbTables t;
  for (int a = 0; a < 27; ++a) {
    if (a == kCentreBit) continue;
    const int ax = a % 3, ay = (a / 3) % 3, az = a / 9;
    const int l1c = iabs(ax - 1) + iabs(ay - 1) + iabs(az - 1);
    if (l1c == 1) t.n6 |= NbMask{1} << a;
    if (l1c <= 2) t.n18 |= NbMask{1} << a;
    t.n26 |= NbMask{1} << a;
    for (int b = 0; b < 27; ++b) {
      if (b == a || b == kCentreBit) continue;
      const int dx = iabs(ax - b % 3), dy = iabs(ay - (b / 3) % 3), dz = iabs(az - b / 9);
      if (dx > 1 || dy > 1 || dz > 1) continue;
      t.adj26[a] |= NbMask{1} << b;
      if (dx + dy + dz == 1) t.adj6[a] |= NbMask{1} << b;
    }
  }
  return t;
}

constexpr NbTables kTables = make_tables();

}  // namespace

const NbTables& nb_tables() {
  return kTables;
}

NbMask to_mask(const std::array<bool, 27>& X) {
  NbMask m = 0;
  for (int b = 0; b < 27; ++b)
    if (X[b] && b != kCentreBit) m |= NbMask{1} << b;
  return m;
}

int nb_components(NbMask set, const std::array<NbMask, 27>& adj, std::array<NbMask, 27>& out) {
  set &= kTables.n26;
  int n = 0;
  while (set) {
    NbMask comp = set & (~set + 1);
    NbMask frontier = comp;
    while (frontier) {
      NbMask grow = 0;
      for (NbMask f = frontier; f; f &= f - 1) grow |= adj[std::countr_zero(f)];
      grow &= set & ~comp;
      comp |= grow;
      frontier = grow;
    }
    set &= ~comp;
    out[n++] = comp;
  }
  return n;
}

int t26(NbMask X) {
  std::array<NbMask, 27> comps;
  return nb_components(X & kTables.n26, kTables.adj26, comps);
}

int t6(NbMask X) {
  std::array<NbMask, 27> comps;
  const int n = nb_components(X & kTables.n18, kTables.adj6, comps);
  int count = 0;
  for (int c = 0; c < n; ++c) count += (comps[c] & kTables.n6) != 0;
  return count;
}

int topological_number(NbMask X, Connectivity alpha) {
  switch (alpha) {
    case Connectivity::Six:
      return t6(X);
    case Connectivity::TwentySix:
      return t26(X);
    case Connectivity::Eighteen:
      break;
  }
  throw InvalidInput("topological_number: connectivity must be 6 or 26, got " +
                     std::to_string(static_cast<int>(alpha)));
}

bool is_simple(NbMask X, Connectivity kappa) {
  const NbMask Xbar = ~X & kTables.n26;
  switch (kappa) {
    case Connectivity::TwentySix:
      return t26(X) == 1 && t6(Xbar) == 1;
    case Connectivity::Six:
      return t6(X) == 1 && t26(Xbar) == 1;
    case Connectivity::Eighteen:
      break;
  }
  throw InvalidInput("is_simple: kappa must be 6 or 26, got " +
                     std::to_string(static_cast<int>(kappa)));
}

bool is_mr_surface_point(NbMask S, Connectivity m) {
  if (m != Connectivity::Six && m != Connectivity::TwentySix)
    throw InvalidInput("is_mr_surface_point: m must be 6 or 26, got " +
                       std::to_string(static_cast<int>(m)));
  const bool m26 = m == Connectivity::TwentySix;
  const auto& adj_m = m26 ? kTables.adj26 : kTables.adj6;
  const auto& adj_n = m26 ? kTables.adj6 : kTables.adj26;
  const NbMask touch_m = m26 ? kTables.n26 : kTables.n6;  // m-neighbours of p
  const NbMask touch_n = m26 ? kTables.n6 : kTables.n26;  // n-neighbours of p
  S &= kTables.n26;
  const NbMask Sbar = ~S & kTables.n26;

  // (i) S ∩ N*26(p) is exactly one m-component, and it is m-adjacent to p.
  std::array<NbMask, 27> comps;
  if (nb_components(S, adj_m, comps) != 1 || !(comps[0] & touch_m)) return false;

  // (ii) exactly two n-components of (Z^3 − S) ∩ N*26(p) are n-adjacent to p. Further
  // components not n-adjacent to p are allowed (DESIGN.md counts the adjacent ones). This
  // changes nothing in practice: for n = 26 every component is 26-adjacent to p, and an
  // exhaustive run over all 2^26 neighbourhoods found no (26,6) point passing (i)-(iii) with such
  // an extra 6-component.
  const int nc = nb_components(Sbar, adj_n, comps);
  NbMask ab[2] = {0, 0};
  int found = 0;
  for (int c = 0; c < nc; ++c) {
    if (!(comps[c] & touch_n)) continue;
    if (found == 2) return false;
    ab[found++] = comps[c];
  }
  if (found != 2) return false;

  // (iii) every q ∈ S m-adjacent to p is n-adjacent to both A and B.
  for (NbMask q = S & touch_m; q; q &= q - 1) {
    const NbMask near_q = adj_n[std::countr_zero(q)];
    if (!(near_q & ab[0]) || !(near_q & ab[1])) return false;
  }
  return true;
}

MbaClass mba_class(int C, int Cbar) {
  if (C < 0 || Cbar < 0)
    throw InvalidInput("mba_class: negative topological number (" + std::to_string(C) + ", " +
                       std::to_string(Cbar) + ")");
  if (Cbar == 0) return MbaClass::Interior;
  if (C == 0) return MbaClass::Isolated;
  if (Cbar == 1) {
    if (C == 1) return MbaClass::Border;
    if (C == 2) return MbaClass::Curve;
    return MbaClass::CurvesJunction;
  }
  if (Cbar == 2) return C == 1 ? MbaClass::Surface : MbaClass::SurfaceCurveJunction;
  return C == 1 ? MbaClass::SurfacesJunction : MbaClass::SurfacesCurveJunction;
}

const char* mba_class_cname(MbaClass c) {
  switch (c) {
    case MbaClass::Interior:
      return "interior";
    case MbaClass::Isolated:
      return "isolated";
    case MbaClass::Border:
      return "border";
    case MbaClass::Curve:
      return "curve";
    case MbaClass::CurvesJunction:
      return "curves junction";
    case MbaClass::Surface:
      return "surface";
    case MbaClass::SurfaceCurveJunction:
      return "surface-curve junction";
    case MbaClass::SurfacesJunction:
      return "surfaces junction";
    case MbaClass::SurfacesCurveJunction:
      return "surfaces-curve junction";
  }
  return "?";
}

}  // namespace detail

int topological_number(const std::array<bool, 27>& X, Connectivity alpha) {
  return detail::topological_number(detail::to_mask(X), alpha);
}

bool is_simple(const std::array<bool, 27>& X, Connectivity kappa) {
  return detail::is_simple(detail::to_mask(X), kappa);
}

bool is_mr_surface_point(const std::array<bool, 27>& S_nb, Connectivity m) {
  return detail::is_mr_surface_point(detail::to_mask(S_nb), m);
}

std::string mba_class_name(int C, int Cbar) {
  return detail::mba_class_cname(detail::mba_class(C, Cbar));
}

}  // namespace vox
