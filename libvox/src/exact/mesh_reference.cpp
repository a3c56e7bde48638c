// SPDX-License-Identifier: GPL-3.0-or-later
// Mesh reference (DESIGN.md, Exact references): one CGAL AABB tree over every triangle of the
// scene for occlusion, TrueNormals over the same meshes for m(p) and its true normal. The
// only CGAL translation unit of the exact module.
#include <algorithm>
#include <cmath>
#include <iterator>
#include <string>
#include <utility>
#include <vector>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "detail/cgal_types.hpp"
#include "vox/core/error.hpp"
#include "vox/core/progress.hpp"
#include "vox/exact/exact.hpp"
#include "vox/mesh/primitive.hpp"
#include "vox/normals/normals.hpp"

namespace vox {

using detail::Point3;
using detail::Ray3;
using detail::Segment3;
using detail::TriangleList;
using detail::TriangleTree;

struct MeshReference::Impl {
  std::vector<int> solid_of;        ///< by ObjectId, as in SceneGeometry
  std::vector<ObjectId> object_of;  ///< by solid: lowest object id (0: none)
  std::vector<std::string> names;   ///< by solid
  std::unique_ptr<TrueNormals> normals;
  TriangleList triangles;
  std::vector<int> tri_solid;
  std::vector<Vec3> tri_normal;
  Eigen::MatrixXd corners;
  Eigen::AlignedBox3d box;
  double eps = 0;
  std::unique_ptr<TriangleTree> tree;
};

MeshReference::MeshReference(const SceneGeometry& geometry, const MeshReferenceOptions& options)
    : m_impl(std::make_unique<Impl>()) {
  Impl& m = *m_impl;
  if (!(options.epsilon_rel >= 0) || !std::isfinite(options.epsilon_rel))
    throw InvalidInput("mesh reference: epsilon_rel must be finite and >= 0, got " +
                       std::to_string(options.epsilon_rel));
  // Every solid as a world-space mesh; TrueNormals then sees meshes only (no analytic normals),
  // so m(p), its normal and the occluders are one and the same surface.
  SceneGeometry meshed;
  meshed.solid_of = geometry.solid_of;
  for (const SceneInput& in : geometry.solids) {
    TriangleMesh mesh;
    if (const auto* prim = std::get_if<Primitive>(&in.solid))
      mesh = prim->mesh(options.primitive_detail);
    else
      mesh = std::get<TriangleMesh>(in.solid);
    if (mesh.F.rows() == 0)
      throw InvalidInput("mesh reference: solid '" + in.name + "' has no faces");
    meshed.solids.push_back({in.name, std::move(mesh)});
    m.names.push_back(in.name);
  }
  m.normals = std::make_unique<TrueNormals>(meshed);
  m.solid_of = geometry.solid_of;
  m.object_of.assign(geometry.solids.size(), 0);
  for (std::size_t id = 1; id < geometry.solid_of.size(); ++id) {
    const int s = geometry.solid_of[id];
    if (s >= 0 && s < static_cast<int>(m.object_of.size()) && m.object_of[s] == 0)
      m.object_of[s] = static_cast<ObjectId>(id);
  }

  std::vector<Vec3> corners;
  for (std::size_t s = 0; s < meshed.solids.size(); ++s) {
    const TriangleMesh& mesh = std::get<TriangleMesh>(meshed.solids[s].solid);
    for (Eigen::Index f = 0; f < mesh.F.rows(); ++f) {
      const Vec3 a = mesh.V.row(mesh.F(f, 0)).transpose(), b = mesh.V.row(mesh.F(f, 1)).transpose(),
                 c = mesh.V.row(mesh.F(f, 2)).transpose();
      const Vec3 n = (b - a).cross(c - a);
      if (!(n.norm() > 0)) continue;  // zero-area faces occlude nothing their neighbours do not
      m.triangles.emplace_back(detail::to_point(a), detail::to_point(b), detail::to_point(c));
      m.tri_solid.push_back(static_cast<int>(s));
      m.tri_normal.push_back(n.normalized());
      corners.push_back(a);
      corners.push_back(b);
      corners.push_back(c);
      m.box.extend(a);
      m.box.extend(b);
      m.box.extend(c);
    }
  }
  if (m.triangles.empty()) throw InvalidInput("mesh reference: the scene has no triangle");
  m.corners.resize(static_cast<Eigen::Index>(corners.size()), 3);
  for (std::size_t i = 0; i < corners.size(); ++i)
    m.corners.row(static_cast<Eigen::Index>(i)) = corners[i].transpose();
  m.eps = options.epsilon_rel * m.box.diagonal().norm();
  m.tree = std::make_unique<TriangleTree>(m.triangles.begin(), m.triangles.end());
  m.tree->build();  // now, so that concurrent const queries never trigger the lazy build
}

MeshReference::~MeshReference() = default;
MeshReference::MeshReference(MeshReference&&) noexcept = default;
MeshReference& MeshReference::operator=(MeshReference&&) noexcept = default;

namespace {

void require_ray(const Vec3& origin, const Vec3& dir, double tmax) {
  if (!origin.allFinite() || !dir.allFinite() || !(dir.squaredNorm() > 0) || std::isnan(tmax))
    throw InvalidInput(
        "mesh reference: bad ray (non-finite origin or direction, zero direction, "
        "or NaN tmax)");
}

}  // namespace

bool MeshReference::any_hit(const Vec3& origin, const Vec3& dir, double tmax) const {
  require_ray(origin, dir, tmax);
  if (!(tmax > 0)) return false;
  const Point3 o = detail::to_point(origin);
  if (std::isinf(tmax)) return m_impl->tree->do_intersect(Ray3(o, detail::to_point(origin + dir)));
  return m_impl->tree->do_intersect(Segment3(o, detail::to_point(origin + tmax * dir)));
}

std::optional<Hit> MeshReference::closest_hit(const Vec3& origin, const Vec3& dir,
                                              double tmax) const {
  require_ray(origin, dir, tmax);
  if (tmax < 0) return std::nullopt;
  const Impl& m = *m_impl;
  const Ray3 ray(detail::to_point(origin), detail::to_point(origin + dir));
  const auto res = m.tree->first_intersection(ray);
  if (!res) return std::nullopt;
  const double dd = dir.squaredNorm();
  auto param = [&](const Point3& p) { return (Vec3(p.x(), p.y(), p.z()) - origin).dot(dir) / dd; };
  double t = 0;
  if (const Point3* p = boost::get<Point3>(&res->first)) {
    t = param(*p);
  } else if (const Segment3* s = boost::get<Segment3>(&res->first)) {
    t = std::min(param(s->source()), param(s->target()));
  } else {
    return std::nullopt;
  }
  t = std::max(t, 0.0);
  if (t > tmax) return std::nullopt;
  Hit h;
  h.t = t;
  h.point = origin + t * dir;
  h.triangle = static_cast<std::size_t>(std::distance(m.triangles.cbegin(), res->second));
  h.solid = m.tri_solid[h.triangle];
  h.object = m.object_of[h.solid];
  h.normal = m.tri_normal[h.triangle];
  return h;
}

ExactPointQuery MeshReference::query_point(ObjectId object, const Vec3& p_ws,
                                           const Camera& camera) const {
  const Impl& m = *m_impl;
  if (object >= m.solid_of.size() || m.solid_of[object] < 0 ||
      m.solid_of[object] >= static_cast<int>(m.names.size()))
    throw InvalidInput("exact reference 'mesh' needs the source mesh or primitive of object " +
                       std::to_string(object));
  const TrueNormals::Query q = m.normals->query(m.solid_of[object], p_ws);
  ExactPointQuery out;
  out.closest = q.closest;
  out.normal = q.normal;
  const Vec3 r = camera.to_viewer(q.closest);
  out.is_front_facing = q.normal.dot(r) > 0.0;
  if (!out.is_front_facing) return out;
  const Vec3 start = q.closest + m.eps * q.normal;
  if (camera.is_perspective())
    out.is_occluded = any_hit(start, camera.centre() - start, 1.0);
  else
    out.is_occluded = any_hit(start, r);
  return out;
}

std::vector<std::uint8_t> MeshReference::exact_visible(const GridSpec& spec,
                                                       const SurfacePoints& points,
                                                       const Camera& camera) const {
  if (points.objects.size() != points.points.size())
    throw InvalidInput("exact reference 'mesh': " + std::to_string(points.points.size()) +
                       " points but " + std::to_string(points.objects.size()) + " object ids");
  std::vector<bool> checked(65536, false);
  for (ObjectId id : points.objects) {
    if (checked[id]) continue;
    checked[id] = true;
    if (id >= m_impl->solid_of.size() || m_impl->solid_of[id] < 0)
      throw InvalidInput("exact reference 'mesh' needs the source mesh or primitive of object " +
                         std::to_string(id));
  }
  std::vector<std::uint8_t> out(points.size(), 0);
  ProgressScope progress("exact reference", points.size());
  tbb::parallel_for(
      tbb::blocked_range<std::size_t>(0, points.size(), 64),
      [&](const tbb::blocked_range<std::size_t>& r) {
        for (std::size_t n = r.begin(); n != r.end(); ++n)
          out[n] =
              query_point(points.objects[n], spec.world(points.points[n]), camera).is_visible();
        progress.advance(r.size());
      });
  return out;
}

int MeshReference::solid_of(ObjectId id) const {
  const Impl& m = *m_impl;
  if (id >= m.solid_of.size()) return -1;
  const int s = m.solid_of[id];
  return s >= 0 && s < static_cast<int>(m.names.size()) ? s : -1;
}

namespace {

/// Segment parameters t ∈ [0, 1] of the intersections of [a, b] with the triangles of `solid`
/// (both ends of an overlap), unsorted.
std::vector<double> crossings(const TriangleTree& tree, const std::vector<int>& tri_solid,
                              const TriangleList& triangles, int solid, const Vec3& a,
                              const Vec3& b) {
  std::vector<TriangleTree::Intersection_and_primitive_id<Segment3>::Type> hits;
  tree.all_intersections(Segment3(detail::to_point(a), detail::to_point(b)),
                         std::back_inserter(hits));
  const Vec3 d = b - a;
  const double dd = d.squaredNorm();
  const auto param = [&](const Point3& p) {
    return std::clamp((Vec3(p.x(), p.y(), p.z()) - a).dot(d) / dd, 0.0, 1.0);
  };
  std::vector<double> t;
  for (const auto& h : hits) {
    const auto tri = static_cast<std::size_t>(std::distance(triangles.cbegin(), h.second));
    if (tri_solid[tri] != solid) continue;
    if (const Point3* p = boost::get<Point3>(&h.first)) {
      t.push_back(param(*p));
    } else if (const Segment3* s = boost::get<Segment3>(&h.first)) {
      t.push_back(param(s->source()));
      t.push_back(param(s->target()));
    }
  }
  return t;
}

/// Is x inside the closed solid? The sign of (x − m(x))·N at the closest point m(x) (N: face
/// normal or angle-weighted pseudo-normal) when m(x) is one feature; at a point with several
/// closest features (the medial axis, e.g. a torus's centre, where the averaged normal means
/// nothing) the parity of the crossings of a half-line in a fixed generic direction.
bool inside_solid(const TrueNormals& normals, const TriangleTree& tree,
                  const std::vector<int>& tri_solid, const TriangleList& triangles, int solid,
                  const Vec3& x, double* distance) {
  const TrueNormals::Query q = normals.query(solid, x);
  if (distance) *distance = q.distance;
  if (!(q.distance > 0)) return true;  // on the boundary (closed solid)
  if (q.ties <= 1) return (x - q.closest).dot(q.normal) < 0;
  const Vec3 dir =
      Vec3(0.5773502691896258, 0.4082482904638631, 0.7071067811865476) + Vec3(1e-3, -2e-3, 3e-3);
  std::vector<TriangleTree::Intersection_and_primitive_id<Ray3>::Type> hits;
  tree.all_intersections(Ray3(detail::to_point(x), detail::to_point(x + dir)),
                         std::back_inserter(hits));
  std::vector<double> t;
  for (const auto& h : hits) {
    const auto tri = static_cast<std::size_t>(std::distance(triangles.cbegin(), h.second));
    if (tri_solid[tri] != solid) continue;
    if (const Point3* p = boost::get<Point3>(&h.first))
      t.push_back((Vec3(p->x(), p->y(), p->z()) - x).dot(dir));
  }
  std::sort(t.begin(), t.end());
  std::size_t n = 0;
  for (std::size_t i = 0; i < t.size(); ++i)
    if (i == 0 || t[i] - t[i - 1] > 1e-12 * (1 + std::abs(t[i]))) ++n;
  return n % 2 == 1;
}

void require_solid(int solid, std::size_t n) {
  if (solid < 0 || static_cast<std::size_t>(solid) >= n)
    throw InvalidInput("mesh reference: no solid " + std::to_string(solid));
}

}  // namespace

std::optional<SolidHit> MeshReference::first_hit(const Vec3& a, const Vec3& b, int only) const {
  const Impl& m = *m_impl;
  const Vec3 d = b - a;
  require_ray(a, d, 1.0);
  if (only < 0) {
    const auto h = closest_hit(a, d, 1.0);
    if (!h) return std::nullopt;
    return SolidHit{h->t, h->solid};
  }
  require_solid(only, m.names.size());
  const std::vector<double> t = crossings(*m.tree, m.tri_solid, m.triangles, only, a, b);
  if (t.empty()) return std::nullopt;
  return SolidHit{*std::min_element(t.begin(), t.end()), only};
}

double MeshReference::distance_to_solid(int solid, const Vec3& x, double cap) const {
  const Impl& m = *m_impl;
  require_solid(solid, m.names.size());
  if (!x.allFinite()) throw InvalidInput("mesh reference: non-finite query point");
  double d = 0;
  if (inside_solid(*m.normals, *m.tree, m.tri_solid, m.triangles, solid, x, &d)) return 0.0;
  return std::min(cap, d);
}

double MeshReference::inside_length(int solid, const Vec3& a, const Vec3& b) const {
  const Impl& m = *m_impl;
  require_solid(solid, m.names.size());
  const Vec3 d = b - a;
  require_ray(a, d, 1.0);
  std::vector<double> t = crossings(*m.tree, m.tri_solid, m.triangles, solid, a, b);
  t.push_back(0.0);
  t.push_back(1.0);
  std::sort(t.begin(), t.end());
  t.erase(std::unique(t.begin(), t.end()), t.end());
  // Between consecutive crossings the segment is wholly inside or wholly outside (the closed
  // solid's boundary is the union of its triangles): classify each piece by its midpoint.
  double inside = 0;
  for (std::size_t i = 0; i + 1 < t.size(); ++i) {
    const Vec3 mid = a + (0.5 * (t[i] + t[i + 1])) * d;
    if (inside_solid(*m.normals, *m.tree, m.tri_solid, m.triangles, solid, mid, nullptr))
      inside += t[i + 1] - t[i];
  }
  return inside * d.norm();
}

double MeshReference::epsilon() const {
  return m_impl->eps;
}
Eigen::AlignedBox3d MeshReference::bounds() const {
  return m_impl->box;
}
std::size_t MeshReference::num_triangles() const {
  return m_impl->triangles.size();
}
const Eigen::MatrixXd& MeshReference::triangle_corners() const {
  return m_impl->corners;
}
const std::vector<int>& MeshReference::triangle_solid() const {
  return m_impl->tri_solid;
}

}  // namespace vox
