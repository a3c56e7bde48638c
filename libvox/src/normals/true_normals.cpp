// SPDX-License-Identifier: GPL-3.0-or-later
// `true` normals (DESIGN.md, Normals): closest point on the object's own mesh through a CGAL
// AABB tree, with angle-weighted pseudo-normals on edges and vertices (Bærentzen & Aanæs,
// "Signed distance computation using the angle weighted pseudonormal", TVCG 2005), or the
// analytic gradient of a primitive. The only CGAL translation unit of the normals module.
// `true:phong` interpolates the corner normals of vox::corner_normals (computed by the OpenMesh
// translation unit, libvox/src/mesh/openmesh_tools.cpp) over the same closest features.
#include <algorithm>
#include <array>
#include <cmath>
#include <exception>
#include <iterator>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "detail/cgal_types.hpp"
#include "exact/bvh.hpp"
#include "exact/cell_grid.hpp"
#include "vox/core/error.hpp"
#include "vox/core/progress.hpp"
#include "vox/mesh/remesh.hpp"
#include "vox/normals/normals.hpp"

namespace vox {

namespace {

using detail::K;
using detail::TriangleList;
using detail::TriangleTree;

/// Closest point on triangle abc to p with its barycentric coordinates (Ericson, Real-Time
/// Collision Detection, Sect. 5.1.5): point = l[0]·a + l[1]·b + l[2]·c.
struct TriangleClosest {
  Vec3 point;
  std::array<double, 3> l;
};

TriangleClosest closest_on_triangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return {a, {1, 0, 0}};
  const Vec3 bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return {b, {0, 1, 0}};
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) {
    const double v = d1 / (d1 - d3);
    return {a + v * ab, {1 - v, v, 0}};
  }
  const Vec3 cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return {c, {0, 0, 1}};
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) {
    const double w = d2 / (d2 - d6);
    return {a + w * ac, {1 - w, 0, w}};
  }
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
    const double w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
    return {b + w * (c - b), {0, 1 - w, w}};
  }
  const double denom = 1.0 / (va + vb + vc);
  const double v = vb * denom, w = vc * denom;
  return {a + ab * v + ac * w, {1 - v - w, v, w}};
}

/// One mesh solid: its non-degenerate triangles in a BVH (backend Certified) or a CGAL AABB
/// tree (backend Cgal), and the pseudo-normals.
struct MeshSolid {
  std::vector<Vec3> V;
  std::vector<std::array<int, 3>> F;
  std::vector<std::size_t> tri_face;           ///< tree triangle → face of F
  std::vector<std::array<double, 3>> heights;  ///< per face: distance of vertex i to edge i
  std::vector<Vec3> face_n, vertex_n, edge_n;
  std::vector<std::array<int, 3>> face_edge;  ///< per face: edge opposite vertex i
  double eps = 0;                             ///< on-edge tolerance (1e-9 × bounding-box diagonal)
  double tie_distance = 0;                    ///< 1e-10 × diagonal
  double tie_separation = 0;                  ///< 1e-4 × diagonal
  TriangleList triangles;
  std::unique_ptr<TriangleTree> tree;  ///< backend Cgal
  detail::Bvh bvh;                     ///< backend Certified (same triangles, same indices)
  detail::CellGrid grid;  ///< backend Certified: the searches near the mesh (same indices)
  // true:phong only (empty otherwise).
  std::vector<std::array<Vec3, 3>> corner_n;        ///< per face: corner normals
  std::vector<std::array<double, 3>> corner_angle;  ///< per face: angle at each corner
  std::vector<std::vector<int>> edge_faces;         ///< per edge: its faces
  std::vector<std::vector<int>> vertex_faces;       ///< per vertex: its faces

  MeshSolid(const TriangleMesh& m, const std::string& name, bool phong, ExactBackend backend);

  /// The true:phong normal of a closest feature at closest point x (zero when it sums to 0).
  Vec3 phong_face(std::size_t f, const std::array<double, 3>& l) const;
  Vec3 phong_edge(int e, const Vec3& x) const;
  Vec3 phong_vertex(int v) const;
};

MeshSolid::MeshSolid(const TriangleMesh& m, const std::string& name, bool phong,
                     ExactBackend backend) {
  const std::string who =
      std::string("normals '") + (phong ? "true:phong" : "true") + "': mesh '" + name + "'";
  if (m.V.cols() != 3 || m.F.cols() != 3 || m.F.rows() == 0)
    throw InvalidInput(who + " has no faces or is not #V×3 / #F×3");
  V.resize(m.num_vertices());
  for (std::size_t v = 0; v < V.size(); ++v) {
    V[v] = m.V.row(static_cast<Eigen::Index>(v)).transpose();
    if (!V[v].allFinite())
      throw InvalidInput(who + " has a non-finite vertex " + std::to_string(v));
  }
  F.resize(m.num_faces());
  for (std::size_t f = 0; f < F.size(); ++f)
    for (int i = 0; i < 3; ++i) {
      const int v = m.F(static_cast<Eigen::Index>(f), i);
      if (v < 0 || static_cast<std::size_t>(v) >= V.size())
        throw InvalidInput(who + ": face " + std::to_string(f) + " has vertex index " +
                           std::to_string(v) + " out of range");
      F[f][i] = v;
    }

  Eigen::AlignedBox3d box;
  for (const Vec3& v : V) box.extend(v);
  eps = 1e-9 * box.diagonal().norm();
  tie_distance = 1e-10 * box.diagonal().norm();
  tie_separation = 1e-4 * box.diagonal().norm();

  // Face normals, heights, edges.
  face_n.assign(F.size(), Vec3::Zero());
  heights.assign(F.size(), {0, 0, 0});
  face_edge.assign(F.size(), {-1, -1, -1});
  // Edge ids in order of first appearance (a hash map: the same ids as an ordered map).
  struct PairHash {
    std::size_t operator()(const std::pair<int, int>& e) const {
      return std::hash<std::uint64_t>()((static_cast<std::uint64_t>(e.first) << 32) ^
                                        static_cast<std::uint32_t>(e.second));
    }
  };
  std::unordered_map<std::pair<int, int>, int, PairHash> edge_id;
  edge_id.reserve(2 * F.size());
  std::vector<detail::Bvh::Corners> corners;
  std::vector<Vec3> edge_sum;
  vertex_n.assign(V.size(), Vec3::Zero());
  std::vector<Vec3> vertex_first(V.size(), Vec3::Zero());
  if (phong) {
    corner_angle.assign(F.size(), {0, 0, 0});
    vertex_faces.resize(V.size());
  }
  for (std::size_t f = 0; f < F.size(); ++f) {
    const Vec3 &a = V[F[f][0]], &b = V[F[f][1]], &c = V[F[f][2]];
    const Vec3 cr = (b - a).cross(c - a);
    const double area2 = cr.norm();
    const Vec3 n = area2 > 0 ? Vec3(cr / area2) : Vec3::Zero();
    face_n[f] = n;
    for (int i = 0; i < 3; ++i) {
      const int u = F[f][(i + 1) % 3], w = F[f][(i + 2) % 3];
      const double len = (V[w] - V[u]).norm();
      heights[f][i] = len > 0 ? area2 / len : 0.0;
      const auto key = std::minmax(u, w);
      auto [it, inserted] = edge_id.emplace(key, static_cast<int>(edge_sum.size()));
      if (inserted) edge_sum.push_back(Vec3::Zero());
      if (phong) {
        if (inserted) edge_faces.emplace_back();
        edge_faces[it->second].push_back(static_cast<int>(f));
      }
      face_edge[f][i] = it->second;
      edge_sum[it->second] += n;
      // Angle of the face at vertex i (Bærentzen–Aanæs weight).
      const Vec3 e1 = V[u] - V[F[f][i]], e2 = V[w] - V[F[f][i]];
      const double angle = std::atan2(e1.cross(e2).norm(), e1.dot(e2));
      vertex_n[F[f][i]] += angle * n;
      if (phong) {
        corner_angle[f][i] = angle;
        vertex_faces[F[f][i]].push_back(static_cast<int>(f));
      }
      if (vertex_first[F[f][i]] == Vec3::Zero()) vertex_first[F[f][i]] = n;
    }
    if (area2 > 0) {
      triangles.emplace_back(detail::to_point(a), detail::to_point(b), detail::to_point(c));
      tri_face.push_back(f);
      if (backend == ExactBackend::Certified) corners.push_back({a, b, c});
    }
  }
  if (triangles.empty()) throw InvalidInput(who + " has only degenerate faces");
  for (std::size_t v = 0; v < V.size(); ++v) {
    const double len = vertex_n[v].norm();
    vertex_n[v] = len > 0 ? Vec3(vertex_n[v] / len) : vertex_first[v];
  }
  edge_n.resize(edge_sum.size());
  for (std::size_t e = 0; e < edge_sum.size(); ++e) {
    const double len = edge_sum[e].norm();
    edge_n[e] = len > 0 ? Vec3(edge_sum[e] / len) : Vec3::Zero();
  }
  if (phong) {
    try {
      corner_n = corner_normals(m, kCreaseAngleDegrees, name);
    } catch (const InvalidInput& e) {
      throw InvalidInput("normals 'true:phong': " + std::string(e.what()) + "; use 'true'");
    }
  }
  if (backend == ExactBackend::Cgal) {
    tree = std::make_unique<TriangleTree>(triangles.begin(), triangles.end());
    tree->build();
    tree->accelerate_distance_queries();  // built now, so concurrent const queries are safe
  } else {
    bvh = detail::Bvh(corners);
    grid = detail::CellGrid(corners);
  }
}

Vec3 MeshSolid::phong_face(std::size_t f, const std::array<double, 3>& l) const {
  const Vec3 s = l[0] * corner_n[f][0] + l[1] * corner_n[f][1] + l[2] * corner_n[f][2];
  const double len = s.norm();
  return len > 0 ? Vec3(s / len) : Vec3::Zero();
}

Vec3 MeshSolid::phong_edge(int e, const Vec3& x) const {
  Vec3 s = Vec3::Zero();
  for (const int f : edge_faces[e])
    s += phong_face(f, closest_on_triangle(x, V[F[f][0]], V[F[f][1]], V[F[f][2]]).l);
  const double len = s.norm();
  return len > 0 ? Vec3(s / len) : Vec3::Zero();
}

Vec3 MeshSolid::phong_vertex(int v) const {
  Vec3 s = Vec3::Zero();
  for (const int f : vertex_faces[v])
    for (int i = 0; i < 3; ++i)
      if (F[f][i] == v) s += corner_angle[f][i] * corner_n[f][i];
  const double len = s.norm();
  return len > 0 ? Vec3(s / len) : Vec3::Zero();
}

struct Solid {
  std::optional<Primitive> primitive;
  std::unique_ptr<MeshSolid> mesh;
};

}  // namespace

struct TrueNormals::Impl {
  bool phong = false;
  ExactBackend backend = ExactBackend::Certified;
  std::vector<Solid> solids;
  std::vector<int> solid_of;
  std::vector<std::string> names;
};

TrueNormals::TrueNormals(const SceneGeometry& geometry, bool phong, ExactBackend backend)
    : m_impl(std::make_unique<Impl>()) {
  m_impl->phong = phong;
  m_impl->backend = backend;
  m_impl->solid_of = geometry.solid_of;
  // Solids are built in parallel; the first error in solid order is reported.
  const std::size_t n = geometry.solids.size();
  m_impl->solids.resize(n);
  std::vector<std::exception_ptr> errors(n);
  tbb::parallel_for(std::size_t{0}, n, [&](std::size_t i) {
    const SceneInput& in = geometry.solids[i];
    try {
      if (const auto* prim = std::get_if<Primitive>(&in.solid))
        m_impl->solids[i].primitive = *prim;
      else
        m_impl->solids[i].mesh =
            std::make_unique<MeshSolid>(std::get<TriangleMesh>(in.solid), in.name, phong, backend);
    } catch (...) {
      errors[i] = std::current_exception();
    }
  });
  for (const auto& e : errors)
    if (e) std::rethrow_exception(e);
  for (const SceneInput& in : geometry.solids) m_impl->names.push_back(in.name);
  for (std::size_t id = 0; id < geometry.solid_of.size(); ++id)
    if (geometry.solid_of[id] >= static_cast<int>(geometry.solids.size()))
      throw InvalidInput("normals 'true': object " + std::to_string(id) + " refers to solid " +
                         std::to_string(geometry.solid_of[id]) + " of " +
                         std::to_string(geometry.solids.size()));
}

bool TrueNormals::phong() const {
  return m_impl->phong;
}

TrueNormals::~TrueNormals() = default;
TrueNormals::TrueNormals(TrueNormals&&) noexcept = default;
TrueNormals& TrueNormals::operator=(TrueNormals&&) noexcept = default;

TrueNormals::Query TrueNormals::query(int solid, const Vec3& p_ws) const {
  if (solid < 0 || solid >= static_cast<int>(m_impl->solids.size()))
    throw InvalidInput("normals 'true': no solid " + std::to_string(solid));
  const Solid& s = m_impl->solids[solid];
  Query q;
  if (s.primitive) {
    q.normal = s.primitive->normal(p_ws);
    q.closest = p_ws;
    return q;
  }
  const MeshSolid& m = *s.mesh;
  thread_local std::vector<std::size_t> tris;  // reused: no allocation per query
  tris.clear();
  thread_local std::vector<std::pair<std::uint32_t, TriangleClosest>> evaluated;
  evaluated.clear();
  if (m.tree) {
    const detail::Point3 pt = detail::to_point(p_ws);
    const auto hit = m.tree->closest_point_and_primitive(pt);
    const double d = std::sqrt(CGAL::squared_distance(pt, hit.first));

    // Every triangle that may be as close (within ε), in face order, for ties.
    const double h = d + 2 * m.eps;
    const K::Iso_cuboid_3 box(detail::Point3(p_ws.x() - h, p_ws.y() - h, p_ws.z() - h),
                              detail::Point3(p_ws.x() + h, p_ws.y() + h, p_ws.z() + h));
    std::vector<TriangleTree::Primitive_id> ids;
    m.tree->all_intersected_primitives(box, std::back_inserter(ids));
    tris.reserve(ids.size() + 1);
    for (const auto& id : ids)
      tris.push_back(static_cast<std::size_t>(std::distance(m.triangles.cbegin(), id)));
    tris.push_back(static_cast<std::size_t>(std::distance(m.triangles.cbegin(), hit.second)));
    std::sort(tris.begin(), tris.end());
    tris.erase(std::unique(tris.begin(), tris.end()), tris.end());
  } else {
    // Backend Certified: every triangle whose own distance (closest_on_triangle, the function
    // the loop below uses) is within 2ε of the minimum own distance over ALL triangles. Why
    // the result is bit-identical to the CGAL path: the loop below reads only candidates with
    // dist ≤ dmin + tie_distance (tie_distance = ε/10), in (dist, face) order, and dmin is the
    // minimum of that same function; the CGAL path's candidates (box of half-size d + 2ε
    // around the CGAL closest point at distance d, plus that triangle) contain the global
    // argmin and every triangle within dmin + tie_distance, and so does this list; the other
    // candidates of either list are skipped by the `break`. The BVH prunes a node only when
    // its (lowered) box distance exceeds best + 2ε + ε, i.e. assuming the own distance of a
    // triangle is never below its true distance by ε = 1e-9 × diagonal (its rounding is
    // ~1e-16 relative), the same assumption under which the CGAL box query finds them.
    // The search's results are kept (few: ~5 per query) for the loop below, which would
    // compute the very same values again (same function, same corner doubles).
    const auto own = [&](std::uint32_t t, const detail::Bvh::Corners& c) {
      const TriangleClosest tc = closest_on_triangle(p_ws, c[0], c[1], c[2]);
      evaluated.push_back({t, tc});
      return (tc.point - p_ws).norm();
    };
    thread_local std::vector<std::uint32_t> found;
    // The grid answers points near the mesh (the 27 cells around the query prove it), the
    // BVH the others; both return exactly the set described above (cell_grid.hpp).
    if (!m.grid.nearest(p_ws, 2 * m.eps, m.eps, own, found))
      m.bvh.nearest(p_ws, 2 * m.eps, m.eps, own, found);
    for (const std::uint32_t t : found) tris.push_back(t);
  }

  struct Candidate {
    std::size_t face;
    TriangleClosest c;
    double dist;
  };
  thread_local std::vector<Candidate> cands;  // reused: no allocation per query
  cands.clear();
  double dmin = std::numeric_limits<double>::infinity();
  for (std::size_t t : tris) {
    const std::size_t f = m.tri_face[t];
    const auto known = std::find_if(evaluated.begin(), evaluated.end(),
                                    [&](const auto& e) { return e.first == t; });
    const auto c = known != evaluated.end()
                       ? known->second
                       : closest_on_triangle(p_ws, m.V[m.F[f][0]], m.V[m.F[f][1]], m.V[m.F[f][2]]);
    const double dist = (c.point - p_ws).norm();
    dmin = std::min(dmin, dist);
    cands.push_back({f, c, dist});
  }

  // Closest features: the nearest candidate, plus every candidate as near (within
  // tie_distance) whose closest point is elsewhere (at least tie_separation from each one
  // already taken). Without the separation a point near an edge would also "tie" with that
  // edge, whose distance exceeds the face's only quadratically. Order: distance, then face.
  std::sort(cands.begin(), cands.end(), [](const Candidate& a, const Candidate& b) {
    return a.dist != b.dist ? a.dist < b.dist : a.face < b.face;
  });
  thread_local std::vector<std::pair<Feature, int>> features;
  thread_local std::vector<Vec3> taken;
  features.clear();
  taken.clear();
  Vec3 sum = Vec3::Zero();
  for (const Candidate& c : cands) {
    if (c.dist > dmin + m.tie_distance) break;
    bool separate = true;
    for (const Vec3& t : taken) separate = separate && (c.c.point - t).norm() >= m.tie_separation;
    if (!separate) continue;
    taken.push_back(c.c.point);
    std::array<bool, 3> near{};
    int count = 0;
    for (int i = 0; i < 3; ++i) {
      near[i] = c.c.l[i] * m.heights[c.face][i] <= m.eps;
      count += near[i];
    }
    std::pair<Feature, int> feat;
    Vec3 n;
    if (count == 0) {
      feat = {Feature::Face, static_cast<int>(c.face)};
      n = m.face_n[c.face];
    } else if (count == 1) {
      const int i = near[0] ? 0 : (near[1] ? 1 : 2);
      const int e = m.face_edge[c.face][i];
      feat = {Feature::Edge, e};
      n = m.edge_n[e];
    } else {
      int i = 0;  // the vertex whose opposite edge is not near (or the largest coordinate)
      if (count == 2)
        i = !near[0] ? 0 : (!near[1] ? 1 : 2);
      else
        i = static_cast<int>(std::max_element(c.c.l.begin(), c.c.l.end()) - c.c.l.begin());
      const int v = m.F[c.face][i];
      feat = {Feature::Vertex, v};
      n = m.vertex_n[v];
    }
    if (m_impl->phong) {
      Vec3 smooth;
      if (feat.first == Feature::Face)
        smooth = m.phong_face(c.face, c.c.l);
      else if (feat.first == Feature::Edge)
        smooth = m.phong_edge(feat.second, c.c.point);
      else
        smooth = m.phong_vertex(feat.second);
      if (smooth != Vec3::Zero()) n = smooth;  // else the feature's `true` normal
    }
    if (std::find(features.begin(), features.end(), feat) != features.end()) continue;
    if (features.empty()) {
      q.normal = n;
      q.closest = c.c.point;
      q.distance = c.dist;
      q.feature = feat.first;
    }
    features.push_back(feat);
    sum += n;
  }
  q.ties = static_cast<int>(features.size());
  if (features.size() > 1 && sum.norm() > 0) q.normal = sum.normalized();
  return q;
}

std::vector<Vec3> TrueNormals::normals(const ClassifiedScene& scene,
                                       const SurfacePoints& points) const {
  return normals(scene.spec(), points);
}

std::vector<Vec3> TrueNormals::normals(const GridSpec& spec, const SurfacePoints& points) const {
  if (points.objects.size() != points.points.size())
    throw InvalidInput("normals 'true': " + std::to_string(points.points.size()) + " points but " +
                       std::to_string(points.objects.size()) + " object ids");
  const auto& solid_of = m_impl->solid_of;
  std::vector<bool> checked(65536, false);
  for (ObjectId id : points.objects) {
    if (checked[id]) continue;
    checked[id] = true;
    if (id >= solid_of.size() || solid_of[id] < 0)
      throw InvalidInput(std::string("normals '") + (m_impl->phong ? "true:phong" : "true") +
                         "' need the source mesh or primitive of object " + std::to_string(id));
  }
  std::vector<Vec3> out(points.size());
  ProgressScope progress("normals", points.size());
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, points.size(), 64),
                    [&](const tbb::blocked_range<std::size_t>& r) {
                      for (std::size_t n = r.begin(); n != r.end(); ++n)
                        out[n] = normal(solid_of[points.objects[n]], spec.world(points.points[n]));
                      progress.advance(r.size());
                    });
  return out;
}

}  // namespace vox
