// SPDX-License-Identifier: GPL-3.0-or-later
// Cube reference (DESIGN.md, Exact references): rays against the union of closed voxel cubes,
// by a 3D DDA whose cell entry/exit points name every cube the ray can touch.
#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "vox/core/error.hpp"
#include "vox/core/progress.hpp"
#include "vox/exact/exact.hpp"

namespace vox {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
/// Cubes within this distance (index units) of a walk point are candidates; each is then
/// decided by the slab test, so a generous value costs time only, never correctness.
constexpr double kCandidateTol = 1e-7;

/// Closed slab test: the smallest t ∈ [0, tmax] with o + t·d in [lo, hi]^3, or nullopt.
std::optional<double> slab(const Vec3& o, const Vec3& d, double tmax, const Vec3& lo,
                           const Vec3& hi) {
  double t0 = 0, t1 = tmax;
  for (int a = 0; a < 3; ++a) {
    if (d[a] == 0) {
      if (o[a] < lo[a] || o[a] > hi[a]) return std::nullopt;
      continue;
    }
    double ta = (lo[a] - o[a]) / d[a], tb = (hi[a] - o[a]) / d[a];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
  }
  if (t0 > t1) return std::nullopt;
  return t0;
}

std::optional<double> cube_slab(const Vec3& o, const Vec3& d, double tmax, Coord v) {
  const Vec3 c = v.vec();
  return slab(o, d, tmax, c.array() - 0.5, c.array() + 0.5);
}

/// Call visit(v) for every grid voxel whose closed cube is within `tol` of x (z-major order);
/// stops and returns true as soon as visit returns true.
template <class Visit>
bool cubes_at(const GridSpec& spec, const Vec3& x, double tol, Visit&& visit) {
  int lo[3], hi[3];
  for (int a = 0; a < 3; ++a) {
    lo[a] = std::max(0, static_cast<int>(std::ceil(x[a] - 0.5 - tol)));
    hi[a] = std::min(spec.dims[a] - 1, static_cast<int>(std::floor(x[a] + 0.5 + tol)));
  }
  for (int k = lo[2]; k <= hi[2]; ++k)
    for (int j = lo[1]; j <= hi[1]; ++j)
      for (int i = lo[0]; i <= hi[0]; ++i)
        if (visit(Coord{i, j, k})) return true;
  return false;
}

/// Walk o + t·d, t ∈ [0, tmax], clipped to the grid box, with a DDA; call at(x) at the start
/// point and at every cell exit point (the last one clamped to the end). Every closed cube that
/// meets the ray contains one of these points (a ray meets a closed cell's boundary only at its
/// entry and exit, or along a face, whose square it then shares with the cubes across it).
/// Stops when at returns true.
template <class At>
void walk(const GridSpec& spec, const Vec3& o, const Vec3& d, double tmax, At&& at) {
  Vec3 box_lo, box_hi;
  for (int a = 0; a < 3; ++a) {
    box_lo[a] = -0.5;
    box_hi[a] = spec.dims[a] - 0.5;
  }
  double t0 = 0, t1 = tmax;
  for (int a = 0; a < 3; ++a) {
    if (d[a] == 0) {
      if (o[a] < box_lo[a] || o[a] > box_hi[a]) return;
      continue;
    }
    double ta = (box_lo[a] - o[a]) / d[a], tb = (box_hi[a] - o[a]) / d[a];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
  }
  if (t0 > t1) return;
  const Vec3 x0 = o + t0 * d;
  if (at(x0)) return;
  int v[3], step[3];
  for (int a = 0; a < 3; ++a) {
    const double s = x0[a] + 0.5;
    v[a] = static_cast<int>(std::floor(s));
    step[a] = d[a] > 0 ? 1 : (d[a] < 0 ? -1 : 0);
    if (step[a] < 0 && s == std::floor(s)) --v[a];  // on a boundary, moving down
    v[a] = std::clamp(v[a], 0, spec.dims[a] - 1);
  }
  for (;;) {
    double te = kInf;
    int axis = -1;
    for (int a = 0; a < 3; ++a) {
      if (step[a] == 0) continue;
      const double tb = (v[a] + 0.5 * step[a] - o[a]) / d[a];
      if (tb < te) te = tb, axis = a;
    }
    if (axis < 0 || te >= t1) {
      if (std::isfinite(t1)) at(o + t1 * d);
      return;
    }
    if (at(o + te * d)) return;
    v[axis] += step[axis];
    if (v[axis] < 0 || v[axis] >= spec.dims[axis]) return;
  }
}

void require_dir(const Vec3& o, const Vec3& d, double tmax) {
  if (!o.allFinite() || !d.allFinite() || !(d.squaredNorm() > 0) || std::isnan(tmax))
    throw InvalidInput(
        "cube reference: bad ray (non-finite origin or direction, zero direction, "
        "or NaN tmax)");
}

}  // namespace

bool cube_any_hit(const Scene& scene, const Vec3& o_is, const Vec3& d_is, double tmax,
                  std::optional<Coord> skip) {
  require_dir(o_is, d_is, tmax);
  if (tmax < 0) return false;
  const GridSpec& spec = scene.spec();
  bool hit = false;
  walk(spec, o_is, d_is, tmax, [&](const Vec3& x) {
    return cubes_at(spec, x, kCandidateTol, [&](Coord c) {
      if (scene.ids.at(c) == 0 || (skip && *skip == c)) return false;
      hit = cube_slab(o_is, d_is, tmax, c).has_value();
      return hit;
    });
  });
  return hit;
}

namespace {

/// cube_closest_hit over the cubes of object `only` (0: every object).
std::optional<CubeHit> closest_cube(const Scene& scene, const Vec3& o_is, const Vec3& d_is,
                                    double tmax, ObjectId only) {
  const GridSpec& spec = scene.spec();
  std::optional<CubeHit> best;
  // The first walk point with an object cube candidate that the ray meets holds the closest
  // cube: a cube met earlier would contain an earlier walk point.
  walk(spec, o_is, d_is, tmax, [&](const Vec3& x) {
    cubes_at(spec, x, kCandidateTol, [&](Coord c) {
      const ObjectId id = scene.ids.at(c);
      if (id == 0 || (only != 0 && id != only)) return false;
      if (const auto t = cube_slab(o_is, d_is, tmax, c); t && (!best || *t < best->t))
        best = CubeHit{*t, c, id};
      return false;
    });
    return best.has_value();
  });
  return best;
}

}  // namespace

std::optional<CubeHit> cube_closest_hit(const Scene& scene, const Vec3& o_is, const Vec3& d_is,
                                        double tmax) {
  require_dir(o_is, d_is, tmax);
  if (tmax < 0) return std::nullopt;
  return closest_cube(scene, o_is, d_is, tmax, 0);
}

// --- CubeSolids -------------------------------------------------------------------------------

Eigen::AlignedBox3d CubeSolids::solids_bounds() const {
  const GridSpec& spec = m_scene.spec();
  Eigen::AlignedBox3d box;
  box.extend(spec.world(Vec3(-0.5, -0.5, -0.5)));
  box.extend(spec.world(Vec3(spec.dims[0] - 0.5, spec.dims[1] - 0.5, spec.dims[2] - 0.5)));
  return box;
}

namespace {

ObjectId cube_object(int solid) {
  if (solid <= 0 || solid > 65535)
    throw InvalidInput("cube reference: no solid " + std::to_string(solid));
  return static_cast<ObjectId>(solid);
}

}  // namespace

std::optional<SolidHit> CubeSolids::first_hit(const Vec3& a, const Vec3& b, int only) const {
  const GridSpec& spec = m_scene.spec();
  const Vec3 o = spec.index(a), d = spec.index(b) - o;
  require_dir(o, d, 1.0);
  const auto h = closest_cube(m_scene, o, d, 1.0, only < 0 ? ObjectId{0} : cube_object(only));
  if (!h) return std::nullopt;
  return SolidHit{h->t, static_cast<int>(h->object)};
}

double CubeSolids::inside_length(int solid, const Vec3& a, const Vec3& b) const {
  const ObjectId obj = cube_object(solid);
  const GridSpec& spec = m_scene.spec();
  const Vec3 o = spec.index(a), d = spec.index(b) - o;
  require_dir(o, d, 1.0);
  // Clip [0, 1] to the grid box, then walk the cells in order (Amanatides–Woo), each cell
  // owning the piece [t_in, t_out] of the segment.
  double t0 = 0, t1 = 1;
  for (int k = 0; k < 3; ++k) {
    const double lo = -0.5, hi = spec.dims[k] - 0.5;
    if (d[k] == 0) {
      if (o[k] < lo || o[k] > hi) return 0.0;
      continue;
    }
    double ta = (lo - o[k]) / d[k], tb = (hi - o[k]) / d[k];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
  }
  if (!(t0 < t1)) return 0.0;
  const Vec3 mid = o + (t0 + 1e-9 * (t1 - t0)) * d;  // just after the entry
  int v[3], step[3];
  for (int k = 0; k < 3; ++k) {
    v[k] = std::clamp(static_cast<int>(std::floor(mid[k] + 0.5)), 0, spec.dims[k] - 1);
    step[k] = d[k] > 0 ? 1 : (d[k] < 0 ? -1 : 0);
  }
  double inside = 0, t = t0;
  while (t < t1) {
    double te = t1;
    int axis = -1;
    for (int k = 0; k < 3; ++k) {
      if (step[k] == 0) continue;
      const double tb = (v[k] + 0.5 * step[k] - o[k]) / d[k];
      if (tb < te) te = tb, axis = k;
    }
    te = std::max(te, t);
    if (m_scene.ids.at(Coord{v[0], v[1], v[2]}) == obj) inside += te - t;
    t = te;
    if (axis < 0) break;
    v[axis] += step[axis];
    if (v[axis] < 0 || v[axis] >= spec.dims[axis]) break;
  }
  return inside * (b - a).norm();
}

double CubeSolids::distance_to_solid(int solid, const Vec3& x, double cap) const {
  const ObjectId obj = cube_object(solid);
  const GridSpec& spec = m_scene.spec();
  if (!x.allFinite() || std::isnan(cap))
    throw InvalidInput("cube reference: non-finite distance query");
  const Vec3 xi = spec.index(x);
  const double c = std::min(cap / spec.h, 1e6);  // index units
  int lo[3], hi[3];
  for (int k = 0; k < 3; ++k) {
    const double top = spec.dims[k];  // clamp before converting: x may be far away
    lo[k] = static_cast<int>(std::clamp(std::ceil(xi[k] - 0.5 - c), 0.0, top));
    hi[k] = static_cast<int>(std::clamp(std::floor(xi[k] + 0.5 + c), -1.0, top - 1));
  }
  double best2 = c * c;
  for (int k = lo[2]; k <= hi[2]; ++k)
    for (int j = lo[1]; j <= hi[1]; ++j)
      for (int i = lo[0]; i <= hi[0]; ++i) {
        if (m_scene.ids.at(Coord{i, j, k}) != obj) continue;
        const Vec3 q(i, j, k);
        double d2 = 0;
        for (int a = 0; a < 3; ++a) {
          const double e = std::max(0.0, std::abs(xi[a] - q[a]) - 0.5);
          d2 += e * e;
        }
        best2 = std::min(best2, d2);
      }
  return std::min(cap, std::sqrt(best2) * spec.h);
}

std::vector<std::uint8_t> cube_visible(const ClassifiedScene& scene, const SurfacePoints& points,
                                       const Camera& camera) {
  const GridSpec& spec = scene.spec();
  const Scene& sc = scene.scene;
  Vec3 c_is = Vec3::Zero();
  if (camera.is_perspective()) {
    c_is = spec.index(camera.centre());
    if (!c_is.allFinite()) throw InvalidInput("cube reference: non-finite perspective centre");
    cubes_at(spec, c_is, 0.0, [&](Coord c) {
      if (sc.ids.at(c) != 0)
        throw InvalidInput("cube reference: the perspective centre lies in the cube of voxel (" +
                           std::to_string(c.i) + "," + std::to_string(c.j) + "," +
                           std::to_string(c.k) + ") of object " + std::to_string(sc.ids.at(c)));
      return false;
    });
  }
  std::vector<std::uint8_t> out(points.size(), 0);
  ProgressScope progress("exact reference", points.size());
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, points.size(), 64),
                    [&](const tbb::blocked_range<std::size_t>& r) {
                      for (std::size_t n = r.begin(); n != r.end(); ++n) {
                        const Coord p = points.points[n];
                        for (int f = 0; f < 6; ++f) {
                          const int a = f / 2, s = (f % 2) ? -1 : 1;  // +x, −x, +y, −y, +z, −z
                          Coord q = p;
                          q[a] += s;
                          if (sc.ids.get(q) != 0) continue;  // not exposed
                          Vec3 centre = p.vec();
                          centre[a] += 0.5 * s;
                          Vec3 dir;
                          double tmax = kInf;
                          if (camera.is_perspective()) {
                            dir = c_is - centre;
                            tmax = dir.norm();
                            if (!(tmax > 0)) continue;
                            dir /= tmax;
                          } else {
                            dir = -camera.forward();
                          }
                          if (!(s * dir[a] > 0)) continue;  // back facing face
                          if (!cube_any_hit(sc, centre, dir, tmax, p)) {
                            out[n] = 1;
                            break;
                          }
                        }
                      }
                      progress.advance(r.size());
                    });
  return out;
}

}  // namespace vox
