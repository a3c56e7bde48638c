// SPDX-License-Identifier: GPL-3.0-or-later
// Mesh reference (DESIGN.md, Exact references): one BVH (bvh.hpp) over every triangle of the
// scene for occlusion, with certified floating-point predicates (certified.hpp) and CGAL's exact
// predicates and constructions wherever a float sign is not certain, or (backend Cgal) one CGAL
// AABB tree; TrueNormals over the same meshes for m(p) and its true normal. The only CGAL
// translation unit of the exact module.
#include <algorithm>
#include <atomic>
#include <cmath>
#include <exception>
#include <iterator>
#include <string>
#include <utility>
#include <vector>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>
#include <tbb/task_group.h>

#include "detail/cgal_types.hpp"
#include "exact/bvh.hpp"
#include "exact/certified.hpp"
#include "vox/core/error.hpp"
#include "vox/core/progress.hpp"
#include "vox/exact/exact.hpp"
#include "vox/mesh/primitive.hpp"
#include "vox/normals/normals.hpp"

namespace vox {

using detail::K;
using detail::Point3;
using detail::Ray3;
using detail::Segment3;
using detail::TriangleList;
using detail::TriangleTree;
using detail::Vector3;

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
  ExactBackend backend = ExactBackend::Certified;
  std::unique_ptr<TriangleTree> tree;  ///< backend Cgal
  detail::Bvh bvh;                     ///< backend Certified
  bool float_range = false;  ///< every corner within ±certified::kMaxCoordinate (float filter)
  /// Certified-backend counters, one cache line per worker thread (no contention).
  struct alignas(64) Slot {
    std::atomic<std::uint64_t> tests{0}, fallbacks{0};
  };
  static constexpr int kSlots = 64;
  mutable Slot slots[kSlots];
  void count(std::uint64_t tests, std::uint64_t fallbacks) const {
    const int i = std::max(0, tbb::this_task_arena::current_thread_index()) % kSlots;
    slots[i].tests.fetch_add(tests, std::memory_order_relaxed);
    if (fallbacks) slots[i].fallbacks.fetch_add(fallbacks, std::memory_order_relaxed);
  }
};

namespace {
template <class Impl>
void build_occluders(Impl& m, const SceneGeometry& meshed, const MeshReferenceOptions& options);
}  // namespace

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
  m.backend = options.backend;
  // TrueNormals (its per-solid structures) and the occlusion structure are built at the same
  // time; errors are reported in the sequential order (TrueNormals' first).
  std::exception_ptr normals_error;
  tbb::task_group normals_task;
  normals_task.run([&] {
    try {
      m.normals = std::make_unique<TrueNormals>(meshed, false, options.backend);
    } catch (...) {
      normals_error = std::current_exception();
    }
  });
  try {
    build_occluders(m, meshed, options);
  } catch (...) {
    normals_task.wait();
    if (normals_error) std::rethrow_exception(normals_error);
    throw;
  }
  normals_task.wait();
  if (normals_error) std::rethrow_exception(normals_error);
}

namespace {

/// The triangles of every solid (non-degenerate faces, solid after solid) and their
/// acceleration structure.
template <class Impl>
void build_occluders(Impl& m, const SceneGeometry& meshed, const MeshReferenceOptions& options) {
  m.solid_of = meshed.solid_of;
  m.object_of.assign(meshed.solids.size(), 0);
  for (std::size_t id = 1; id < meshed.solid_of.size(); ++id) {
    const int s = meshed.solid_of[id];
    if (s >= 0 && s < static_cast<int>(m.object_of.size()) && m.object_of[s] == 0)
      m.object_of[s] = static_cast<ObjectId>(id);
  }

  std::vector<Vec3> corners;
  std::vector<detail::Bvh::Corners> bvh_corners;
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
      if (m.backend == ExactBackend::Certified) bvh_corners.push_back({a, b, c});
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
  if (m.backend == ExactBackend::Cgal) {
    m.tree = std::make_unique<TriangleTree>(m.triangles.begin(), m.triangles.end());
    m.tree->build();  // now, so that concurrent const queries never trigger the lazy build
  } else {
    m.bvh = detail::Bvh(bvh_corners);
    m.float_range =
        detail::certified::in_range(m.box.min()) && detail::certified::in_range(m.box.max());
  }
}

}  // namespace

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

/// Certified backend: does triangle `tri` (corners c) meet the CGAL object `query` (Segment3
/// or Ray3 from p through q, the same doubles)? The float filter decides when it can; else
/// CGAL's exact predicate on the very same Triangle_3 and query (`fallbacks` counts those).
template <class Query>
bool decide(const TriangleList& triangles, std::size_t tri, const detail::Bvh::Corners& c,
            const Vec3& p, const Vec3& q, const Query& query, bool use_float, std::uint64_t& tests,
            std::uint64_t& fallbacks) {
  constexpr bool ray = std::is_same_v<Query, Ray3>;
  ++tests;
  const auto ans = use_float ? detail::certified::line_triangle(p, q, ray, c[0], c[1], c[2])
                             : detail::certified::Answer::Unknown;
  switch (ans) {
    case detail::certified::Answer::Hit:
      return true;
    case detail::certified::Answer::Miss:
      return false;
    case detail::certified::Answer::Unknown:
      break;
  }
  ++fallbacks;
  return CGAL::do_intersect(triangles[tri], query);
}

/// Every (intersection, triangle) of `query` (Segment3 or Ray3 from p through q) with the
/// triangles of solid `only` (all solids when only < 0), in no particular order: CGAL's
/// all_intersections (backend Cgal), or the BVH's conservative traversal, the certified
/// decision and CGAL's own construction CGAL::intersection(query, triangle) (the AABB tree's
/// Intersection functor calls the same), so both backends list the same objects.
template <class Impl, class Query, class F>
void for_each_intersection(const Impl& m, const Query& query, const Vec3& p, const Vec3& q,
                           int only, F&& f) {
  if (m.backend == ExactBackend::Cgal) {
    std::vector<typename TriangleTree::template Intersection_and_primitive_id<Query>::Type> hits;
    m.tree->all_intersections(query, std::back_inserter(hits));
    for (const auto& h : hits) {
      const auto tri = static_cast<std::size_t>(std::distance(m.triangles.cbegin(), h.second));
      if (only >= 0 && m.tri_solid[tri] != only) continue;
      f(h.first, tri);
    }
    return;
  }
  constexpr bool ray = std::is_same_v<Query, Ray3>;
  std::uint64_t tests = 0, fallbacks = 0;
  const Vec3 v = q - p;  // CGAL's ray.to_vector(), the same doubles
  const bool use_float = m.float_range && detail::certified::in_range(p) &&
                         detail::certified::in_range(q) && detail::certified::in_range(v);
  m.bvh.traverse_line(p, q, ray, [&](std::uint32_t tri, const detail::Bvh::Corners& c) {
    if (only >= 0 && m.tri_solid[tri] != only) return false;
    if constexpr (ray) {
      // CGAL::intersection(ray, triangle) (CGAL 5.5, Ray_3_Triangle_3_intersection.h) decides
      // with orientation(a,b,c,p) and orientation(a,b,c,d), d = a + ray.to_vector() (a rounded
      // point), then the three edge orientations, and in the straddling case returns
      // t3r3_intersection_aux (supporting line ∩ supporting plane). When the float filter
      // certifies a transversal hit (p strictly off the plane, the line through the open
      // triangle) and the signs of orient3d(a,b,c,p), orient3d(a,b,c,d) are certain and
      // opposite, CGAL takes that branch: call the construction directly (same function, same
      // doubles); every other case goes through the whole of CGAL::intersection.
      ++tests;
      const auto ans = use_float ? detail::certified::line_triangle(p, q, true, c[0], c[1], c[2])
                                 : detail::certified::Answer::Unknown;
      if (ans == detail::certified::Answer::Miss) return false;
      if (ans == detail::certified::Answer::Hit) {
        double det, perm;
        const int sp = detail::certified::orient3d(c[0], c[1], c[2], p, det, perm);
        const Vec3 d = c[0] + v;
        const int sd = detail::certified::orient3d(c[0], c[1], c[2], d, det, perm);
        if (sp != 0 && sd != 0 && sp != sd && detail::certified::in_range(d)) {
          const auto pt =
              CGAL::Intersections::internal::t3r3_intersection_aux(m.triangles[tri], query, K());
          if (pt)
            f(typename std::decay_t<decltype(*CGAL::intersection(query, m.triangles[tri]))>(*pt),
              static_cast<std::size_t>(tri));
          return false;
        }
      } else {
        ++fallbacks;
        if (!CGAL::do_intersect(m.triangles[tri], query)) return false;
      }
    } else if (!decide(m.triangles, tri, c, p, q, query, use_float, tests, fallbacks)) {
      return false;
    }
    const auto res = CGAL::intersection(query, m.triangles[tri]);
    if (res) f(*res, static_cast<std::size_t>(tri));
    return false;
  });
  m.count(tests, fallbacks);
}

}  // namespace

bool MeshReference::any_hit(const Vec3& origin, const Vec3& dir, double tmax) const {
  require_ray(origin, dir, tmax);
  if (!(tmax > 0)) return false;
  const Impl& m = *m_impl;
  const Point3 o = detail::to_point(origin);
  const bool ray = std::isinf(tmax);
  const Vec3 q = ray ? Vec3(origin + dir) : Vec3(origin + tmax * dir);
  if (m.backend == ExactBackend::Cgal) {
    if (ray) return m.tree->do_intersect(Ray3(o, detail::to_point(q)));
    return m.tree->do_intersect(Segment3(o, detail::to_point(q)));
  }
  std::uint64_t tests = 0, fallbacks = 0;
  bool hit = false;
  const bool use_float =
      m.float_range && detail::certified::in_range(origin) && detail::certified::in_range(q);
  if (ray) {
    const Ray3 query(o, detail::to_point(q));
    hit = m.bvh.traverse_line(origin, q, true, [&](std::uint32_t tri, const auto& c) {
      return decide(m.triangles, tri, c, origin, q, query, use_float, tests, fallbacks);
    });
  } else {
    const Segment3 query(o, detail::to_point(q));
    hit = m.bvh.traverse_line(origin, q, false, [&](std::uint32_t tri, const auto& c) {
      return decide(m.triangles, tri, c, origin, q, query, use_float, tests, fallbacks);
    });
  }
  m.count(tests, fallbacks);
  return hit;
}

std::optional<Hit> MeshReference::closest_hit(const Vec3& origin, const Vec3& dir,
                                              double tmax) const {
  require_ray(origin, dir, tmax);
  if (tmax < 0) return std::nullopt;
  const Impl& m = *m_impl;
  const Vec3 q = origin + dir;
  const Ray3 ray(detail::to_point(origin), detail::to_point(q));
  using Object = TriangleTree::Intersection_and_primitive_id<Ray3>::Type::first_type;
  std::optional<Object> first;
  std::size_t first_tri = 0;
  if (m.backend == ExactBackend::Cgal) {
    const auto res = m.tree->first_intersection(ray);
    if (!res) return std::nullopt;
    first = res->first;
    first_tri = static_cast<std::size_t>(std::distance(m.triangles.cbegin(), res->second));
  } else {
    // CGAL's first_intersection keeps the intersection object (CGAL's construction) with the
    // smallest ray distance x[i]/v[i] (x = point − source, v = ray.to_vector(), i the axis of
    // v's largest |component|; a segment: the smaller of its two ends), in its traversal order
    // on exact ties. Here: the same objects and the same distance over every triangle the ray
    // meets (no pruning: a constructed point may lie slightly outside its triangle's box, so a
    // box bound proves nothing about it); exact ties go to the smallest triangle index.
    const Vector3 v = ray.to_vector();
    int max_i = 0;
    for (int i = 1; i < 3; ++i)
      if (CGAL::abs(v[i]) > CGAL::abs(v[max_i])) max_i = i;
    const auto param = [&](const Point3& x) { return Vector3(ray.source(), x)[max_i] / v[max_i]; };
    double best = std::numeric_limits<double>::infinity();
    for_each_intersection(m, ray, origin, q, -1, [&](const Object& obj, std::size_t tri) {
      double r = 0;
      if (const Point3* p = boost::get<Point3>(&obj))
        r = param(*p);
      else if (const Segment3* s = boost::get<Segment3>(&obj))
        r = std::min(param(s->source()), param(s->target()));
      else
        return;
      if (!first || r < best || (r == best && tri < first_tri)) {
        best = r;
        first = obj;
        first_tri = tri;
      }
    });
    if (!first) return std::nullopt;
  }
  const double dd = dir.squaredNorm();
  auto param = [&](const Point3& p) { return (Vec3(p.x(), p.y(), p.z()) - origin).dot(dir) / dd; };
  double t = 0;
  if (const Point3* p = boost::get<Point3>(&*first)) {
    t = param(*p);
  } else if (const Segment3* s = boost::get<Segment3>(&*first)) {
    t = std::min(param(s->source()), param(s->target()));
  } else {
    return std::nullopt;
  }
  t = std::max(t, 0.0);
  if (t > tmax) return std::nullopt;
  Hit h;
  h.t = t;
  h.point = origin + t * dir;
  h.triangle = first_tri;
  h.solid = m.tri_solid[h.triangle];
  h.object = m.object_of[h.solid];
  h.normal = m.tri_normal[h.triangle];
  return h;
}

MeshReference::CertifiedStats MeshReference::certified_stats() const {
  CertifiedStats s;
  for (const auto& slot : m_impl->slots) {
    s.tests += slot.tests.load(std::memory_order_relaxed);
    s.fallbacks += slot.fallbacks.load(std::memory_order_relaxed);
  }
  return s;
}

void MeshReference::reset_certified_stats() const {
  for (auto& slot : m_impl->slots) {
    slot.tests.store(0, std::memory_order_relaxed);
    slot.fallbacks.store(0, std::memory_order_relaxed);
  }
}

ExactPointQuery MeshReference::query_point(ObjectId object, const Vec3& p_ws,
                                           const Camera& camera) const {
  const Impl& m = *m_impl;
  if (object >= m.solid_of.size() || m.solid_of[object] < 0 ||
      m.solid_of[object] >= static_cast<int>(m.names.size()))
    throw InvalidInput("exact reference 'mesh' needs the source mesh or primitive of object " +
                       std::to_string(object));
  const TrueNormals::Query q = m.normals->query(m.solid_of[object], p_ws);
  return decide_point(q.closest, q.normal, camera);
}

ExactPointQuery MeshReference::decide_point(const Vec3& closest, const Vec3& normal,
                                            const Camera& camera) const {
  const Impl& m = *m_impl;
  ExactPointQuery out;
  out.closest = closest;
  out.normal = normal;
  const Vec3 r = camera.to_viewer(closest);
  out.is_front_facing = normal.dot(r) > 0.0;
  if (!out.is_front_facing) return out;
  const Vec3 start = closest + m.eps * normal;
  if (camera.is_perspective())
    out.is_occluded = any_hit(start, camera.centre() - start, 1.0);
  else
    out.is_occluded = any_hit(start, r);
  return out;
}

void MeshReference::require_solids(const SurfacePoints& points) const {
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
}

MeshReference::ClosestPoints MeshReference::closest_points(const GridSpec& spec,
                                                           const SurfacePoints& points) const {
  require_solids(points);
  ClosestPoints cp;
  cp.closest.resize(points.size());
  cp.normal.resize(points.size());
  ProgressScope progress("closest points", points.size());
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, points.size(), 64),
                    [&](const tbb::blocked_range<std::size_t>& r) {
                      for (std::size_t n = r.begin(); n != r.end(); ++n) {
                        const TrueNormals::Query q = m_impl->normals->query(
                            m_impl->solid_of[points.objects[n]], spec.world(points.points[n]));
                        cp.closest[n] = q.closest;
                        cp.normal[n] = q.normal;
                      }
                      progress.advance(r.size());
                    });
  return cp;
}

std::vector<std::uint8_t> MeshReference::exact_visible(const ClosestPoints& cp,
                                                       const Camera& camera) const {
  if (cp.closest.size() != cp.normal.size())
    throw InvalidInput("exact reference 'mesh': " + std::to_string(cp.closest.size()) +
                       " closest points but " + std::to_string(cp.normal.size()) + " normals");
  std::vector<std::uint8_t> out(cp.closest.size(), 0);
  ProgressScope progress("exact reference", cp.closest.size());
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, cp.closest.size(), 64),
                    [&](const tbb::blocked_range<std::size_t>& r) {
                      for (std::size_t n = r.begin(); n != r.end(); ++n)
                        out[n] = decide_point(cp.closest[n], cp.normal[n], camera).is_visible();
                      progress.advance(r.size());
                    });
  return out;
}

std::vector<std::uint8_t> MeshReference::exact_visible(const GridSpec& spec,
                                                       const SurfacePoints& points,
                                                       const Camera& camera) const {
  return exact_visible(closest_points(spec, points), camera);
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
template <class Impl>
std::vector<double> crossings(const Impl& m, int solid, const Vec3& a, const Vec3& b) {
  const Vec3 d = b - a;
  const double dd = d.squaredNorm();
  const auto param = [&](const Point3& p) {
    return std::clamp((Vec3(p.x(), p.y(), p.z()) - a).dot(d) / dd, 0.0, 1.0);
  };
  std::vector<double> t;
  const Segment3 seg(detail::to_point(a), detail::to_point(b));
  for_each_intersection(m, seg, a, b, solid, [&](const auto& obj, std::size_t) {
    if (const Point3* p = boost::get<Point3>(&obj)) {
      t.push_back(param(*p));
    } else if (const Segment3* s = boost::get<Segment3>(&obj)) {
      t.push_back(param(s->source()));
      t.push_back(param(s->target()));
    }
  });
  return t;
}

/// Is x inside the closed solid? The sign of (x − m(x))·N at the closest point m(x) (N: face
/// normal or angle-weighted pseudo-normal) when m(x) is one feature; at a point with several
/// closest features (the medial axis, e.g. a torus's centre, where the averaged normal means
/// nothing) the parity of the crossings of a half-line in a fixed generic direction.
template <class Impl>
bool inside_solid(const Impl& m, int solid, const Vec3& x, double* distance) {
  const TrueNormals::Query q = m.normals->query(solid, x);
  if (distance) *distance = q.distance;
  if (!(q.distance > 0)) return true;  // on the boundary (closed solid)
  if (q.ties <= 1) return (x - q.closest).dot(q.normal) < 0;
  const Vec3 dir =
      Vec3(0.5773502691896258, 0.4082482904638631, 0.7071067811865476) + Vec3(1e-3, -2e-3, 3e-3);
  const Vec3 through = x + dir;
  std::vector<double> t;
  const Ray3 ray(detail::to_point(x), detail::to_point(through));
  for_each_intersection(m, ray, x, through, solid, [&](const auto& obj, std::size_t) {
    if (const Point3* p = boost::get<Point3>(&obj))
      t.push_back((Vec3(p->x(), p->y(), p->z()) - x).dot(dir));
  });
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
  const std::vector<double> t = crossings(m, only, a, b);
  if (t.empty()) return std::nullopt;
  return SolidHit{*std::min_element(t.begin(), t.end()), only};
}

double MeshReference::distance_to_solid(int solid, const Vec3& x, double cap) const {
  const Impl& m = *m_impl;
  require_solid(solid, m.names.size());
  if (!x.allFinite()) throw InvalidInput("mesh reference: non-finite query point");
  double d = 0;
  if (inside_solid(m, solid, x, &d)) return 0.0;
  return std::min(cap, d);
}

double MeshReference::inside_length(int solid, const Vec3& a, const Vec3& b) const {
  const Impl& m = *m_impl;
  require_solid(solid, m.names.size());
  const Vec3 d = b - a;
  require_ray(a, d, 1.0);
  std::vector<double> t = crossings(m, solid, a, b);
  t.push_back(0.0);
  t.push_back(1.0);
  std::sort(t.begin(), t.end());
  t.erase(std::unique(t.begin(), t.end()), t.end());
  // Between consecutive crossings the segment is wholly inside or wholly outside (the closed
  // solid's boundary is the union of its triangles): classify each piece by its midpoint.
  double inside = 0;
  for (std::size_t i = 0; i + 1 < t.size(); ++i) {
    const Vec3 mid = a + (0.5 * (t[i] + t[i + 1])) * d;
    if (inside_solid(m, solid, mid, nullptr)) inside += t[i + 1] - t[i];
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
