// SPDX-License-Identifier: GPL-3.0-or-later
// validate(): exact topology counts, and self-intersections with CGAL (the only CGAL
// translation unit of the mesh module).
#include <CGAL/Polygon_mesh_processing/self_intersections.h>
#include <CGAL/box_intersection_d.h>

#include <algorithm>
#include <array>
#include <cstdint>
#include <iterator>
#include <numeric>
#include <utility>
#include <vector>

#include "detail/cgal_types.hpp"
#include "vox/mesh/mesh.hpp"

namespace vox {
namespace {

using detail::K;
using detail::Point3;

class UnionFind {
 public:
  explicit UnionFind(std::size_t n) : m_parent(n) {
    std::iota(m_parent.begin(), m_parent.end(), 0);
  }
  std::size_t find(std::size_t x) {
    while (m_parent[x] != x) x = m_parent[x] = m_parent[m_parent[x]];
    return x;
  }
  void unite(std::size_t a, std::size_t b) {
    a = find(a);
    b = find(b);
    if (a != b) m_parent[std::max(a, b)] = std::min(a, b);
  }

 private:
  std::vector<std::size_t> m_parent;
};

/// Do two distinct, non-degenerate triangles of a soup intersect other than in the vertices and
/// edges they share by index? The same rules as CGAL PMP's self_intersections() on a
/// Surface_mesh (internal::do_faces_intersect), with adjacency taken from vertex indices, so
/// that non-manifold meshes, which Surface_mesh cannot hold, are judged alike.
bool soup_faces_intersect(const std::array<int, 3>& a, const std::array<int, 3>& b,
                          const std::vector<Point3>& P) {
  int shared = 0, ia[3], ib[3];
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      if (a[i] == b[j]) {
        ia[shared] = i;
        ib[shared] = j;
        ++shared;
      }
  const K::Triangle_3 ta(P[a[0]], P[a[1]], P[a[2]]), tb(P[b[0]], P[b[1]], P[b[2]]);
  if (shared == 3) return false;  // same vertex set: reported as a duplicate face instead
  if (shared == 2) {
    // Common edge pq: they intersect iff the triangles fold onto each other (coplanar, third
    // vertices on the same side of pq).
    const Point3& p = P[a[ia[0]]];
    const Point3& q = P[a[ia[1]]];
    const Point3& r = P[a[3 - ia[0] - ia[1]]];
    const Point3& s = P[b[3 - ib[0] - ib[1]]];
    return CGAL::coplanar(p, q, r, s) && CGAL::coplanar_orientation(p, q, r, s) == CGAL::POSITIVE;
  }
  if (shared == 1) {
    // Common vertex: they intersect iff an opposite edge meets the other triangle.
    const K::Segment_3 sa(P[a[(ia[0] + 1) % 3]], P[a[(ia[0] + 2) % 3]]);
    const K::Segment_3 sb(P[b[(ib[0] + 1) % 3]], P[b[(ib[0] + 2) % 3]]);
    return CGAL::do_intersect(ta, sb) || CGAL::do_intersect(tb, sa);
  }
  return CGAL::do_intersect(ta, tb);
}

std::size_t soup_self_intersections(const TriangleMesh& m, const std::vector<char>& usable,
                                    const std::vector<Point3>& P) {
  using Box = CGAL::Box_intersection_d::Box_with_info_d<double, 3, std::size_t,
                                                        CGAL::Box_intersection_d::ID_EXPLICIT>;
  std::vector<Box> boxes;
  for (Eigen::Index f = 0; f < m.F.rows(); ++f) {
    if (!usable[static_cast<std::size_t>(f)]) continue;
    boxes.emplace_back(P[m.F(f, 0)].bbox() + P[m.F(f, 1)].bbox() + P[m.F(f, 2)].bbox(),
                       static_cast<std::size_t>(f));
  }
  std::size_t count = 0;
  auto face = [&](std::size_t f) {
    const auto i = static_cast<Eigen::Index>(f);
    return std::array<int, 3>{m.F(i, 0), m.F(i, 1), m.F(i, 2)};
  };
  CGAL::box_self_intersection_d(boxes.begin(), boxes.end(), [&](const Box& x, const Box& y) {
    if (soup_faces_intersect(face(x.info()), face(y.info()), P)) ++count;
  });
  return count;
}

}  // namespace

MeshReport validate(const TriangleMesh& m, const ValidateOptions& options) {
  MeshReport r;
  r.vertices = m.num_vertices();
  r.faces = m.num_faces();
  const std::size_t nv = r.vertices, nf = r.faces;
  if (m.V.cols() != 3 && nv > 0) throw InvalidInput("validate: V must be #V by 3");
  if (m.F.cols() != 3 && nf > 0) throw InvalidInput("validate: F must be #F by 3");
  for (std::size_t f = 0; f < nf; ++f)
    for (int c = 0; c < 3; ++c) {
      const int v = m.F(static_cast<Eigen::Index>(f), c);
      if (v < 0 || static_cast<std::size_t>(v) >= nv)
        throw InvalidInput("validate: face " + std::to_string(f) + " references vertex " +
                           std::to_string(v) + ", but the mesh has " + std::to_string(nv));
    }

  std::vector<char> finite(nv);
  std::vector<Point3> P(nv);
  for (std::size_t v = 0; v < nv; ++v) {
    const auto i = static_cast<Eigen::Index>(v);
    finite[v] = m.V.row(i).allFinite();
    r.nonfinite_vertices += !finite[v];
    P[v] = Point3(m.V(i, 0), m.V(i, 1), m.V(i, 2));
  }

  // Per face: repeated index or (finite) collinear corners = degenerate.
  std::vector<char> repeated(nf), usable(nf);
  for (std::size_t f = 0; f < nf; ++f) {
    const auto i = static_cast<Eigen::Index>(f);
    const int a = m.F(i, 0), b = m.F(i, 1), c = m.F(i, 2);
    repeated[f] = a == b || b == c || a == c;
    const bool fin = finite[a] && finite[b] && finite[c];
    const bool degenerate = repeated[f] || (fin && CGAL::collinear(P[a], P[b], P[c]));
    r.degenerate_faces += degenerate;
    usable[f] = fin && !degenerate;
  }

  // Edges: sort (undirected key, direction) records; a group is one undirected edge.
  struct EdgeUse {
    std::uint64_t key;
    bool forward;  // used as (min, max)
  };
  std::vector<EdgeUse> uses;
  uses.reserve(3 * nf);
  for (std::size_t f = 0; f < nf; ++f) {
    if (repeated[f]) continue;
    for (int c = 0; c < 3; ++c) {
      const int u = m.F(static_cast<Eigen::Index>(f), c),
                w = m.F(static_cast<Eigen::Index>(f), (c + 1) % 3);
      const auto lo = static_cast<std::uint64_t>(std::min(u, w)),
                 hi = static_cast<std::uint64_t>(std::max(u, w));
      uses.push_back({lo * nv + hi, u < w});
    }
  }
  std::sort(uses.begin(), uses.end(), [](const EdgeUse& x, const EdgeUse& y) {
    return x.key != y.key ? x.key < y.key : x.forward < y.forward;
  });
  for (std::size_t i = 0; i < uses.size();) {
    std::size_t j = i;
    while (j < uses.size() && uses[j].key == uses[i].key) ++j;
    const std::size_t n = j - i;
    if (n == 1)
      ++r.boundary_edges;
    else if (n > 2)
      ++r.nonmanifold_edges;
    else if (uses[i].forward == uses[i + 1].forward)
      ++r.inconsistent_edges;
    i = j;
  }

  // Vertex fans: the faces around v, joined when they share an edge (v, w).
  std::vector<std::size_t> start(nv + 1, 0);
  for (std::size_t f = 0; f < nf; ++f) {
    if (repeated[f]) continue;
    for (int c = 0; c < 3; ++c)
      ++start[static_cast<std::size_t>(m.F(static_cast<Eigen::Index>(f), c)) + 1];
  }
  std::partial_sum(start.begin(), start.end(), start.begin());
  std::vector<std::size_t> star(start.back()), fill(start.begin(), start.end() - 1);
  for (std::size_t f = 0; f < nf; ++f) {
    if (repeated[f]) continue;
    for (int c = 0; c < 3; ++c)
      star[fill[static_cast<std::size_t>(m.F(static_cast<Eigen::Index>(f), c))]++] = f;
  }
  std::vector<std::pair<int, std::size_t>> link;  // (other vertex w, position in the star)
  for (std::size_t v = 0; v < nv; ++v) {
    const std::size_t b = start[v], n = start[v + 1] - b;
    if (n < 2) continue;
    link.clear();
    for (std::size_t k = 0; k < n; ++k) {
      const auto f = static_cast<Eigen::Index>(star[b + k]);
      for (int c = 0; c < 3; ++c)
        if (static_cast<std::size_t>(m.F(f, c)) != v) link.emplace_back(m.F(f, c), k);
    }
    std::sort(link.begin(), link.end());
    UnionFind fans(n);
    for (std::size_t k = 1; k < link.size(); ++k)
      if (link[k].first == link[k - 1].first) fans.unite(link[k].second, link[k - 1].second);
    std::size_t roots = 0;
    for (std::size_t k = 0; k < n; ++k) roots += fans.find(k) == k;
    r.nonmanifold_vertices += roots > 1;
  }

  // Duplicate faces: same vertex set as an earlier face.
  std::vector<std::array<int, 3>> sets(nf);
  for (std::size_t f = 0; f < nf; ++f) {
    const auto i = static_cast<Eigen::Index>(f);
    sets[f] = {m.F(i, 0), m.F(i, 1), m.F(i, 2)};
    std::sort(sets[f].begin(), sets[f].end());
  }
  std::sort(sets.begin(), sets.end());
  r.duplicate_faces =
      nf - static_cast<std::size_t>(std::unique(sets.begin(), sets.end()) - sets.begin());

  // Components: faces joined through shared vertices.
  UnionFind comp(nv);
  std::vector<char> used(nv, 0);
  for (std::size_t f = 0; f < nf; ++f) {
    const auto i = static_cast<Eigen::Index>(f);
    comp.unite(static_cast<std::size_t>(m.F(i, 0)), static_cast<std::size_t>(m.F(i, 1)));
    comp.unite(static_cast<std::size_t>(m.F(i, 0)), static_cast<std::size_t>(m.F(i, 2)));
    for (int c = 0; c < 3; ++c) used[static_cast<std::size_t>(m.F(i, c))] = 1;
  }
  for (std::size_t v = 0; v < nv; ++v) r.components += used[v] && comp.find(v) == v;

  // Signed volume (divergence theorem), relative to a point near the mesh for accuracy;
  // faces with non-finite corners are left out.
  Vec3 ref = Vec3::Zero();
  {
    Eigen::AlignedBox3d box;
    for (std::size_t v = 0; v < nv; ++v)
      if (finite[v] && used[v]) box.extend(Vec3(m.V.row(static_cast<Eigen::Index>(v)).transpose()));
    if (!box.isEmpty()) ref = box.center();
  }
  double six_volume = 0;
  for (std::size_t f = 0; f < nf; ++f) {
    const auto i = static_cast<Eigen::Index>(f);
    if (!finite[m.F(i, 0)] || !finite[m.F(i, 1)] || !finite[m.F(i, 2)]) continue;
    const Vec3 a = m.V.row(m.F(i, 0)).transpose() - ref, b = m.V.row(m.F(i, 1)).transpose() - ref,
               c = m.V.row(m.F(i, 2)).transpose() - ref;
    six_volume += a.dot(b.cross(c));
  }
  r.signed_volume = six_volume / 6.0;

  if (options.self_intersections) {
    r.self_intersections_checked = true;
    bool use_pmp = r.nonmanifold_edges == 0 && r.nonmanifold_vertices == 0 &&
                   r.inconsistent_edges == 0 && r.nonfinite_vertices == 0 &&
                   r.degenerate_faces == 0 && r.duplicate_faces == 0;
    detail::SurfaceMesh sm;
    if (use_pmp) use_pmp = detail::to_surface_mesh(m, sm) == 0;
    if (use_pmp) {
      std::vector<std::pair<detail::SurfaceMesh::Face_index, detail::SurfaceMesh::Face_index>>
          pairs;
      CGAL::Polygon_mesh_processing::self_intersections(sm, std::back_inserter(pairs));
      for (const auto& [f, g] : pairs) r.self_intersections += f != g;
    } else {
      r.self_intersections = soup_self_intersections(m, usable, P);
    }
  }
  return r;
}

}  // namespace vox
