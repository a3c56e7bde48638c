// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// \file Normal estimators (DESIGN.md, Normals): one outward unit vector per surface point.
/// Estimators work in index space (the grid is isotropic, so index-space and world-space
/// directions coincide); `true` normals come from the world-space solids.

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "vox/core/packed.hpp"
#include "vox/core/scene.hpp"
#include "vox/surface/surface.hpp"
#include "vox/voxelize/voxelize.hpp"

namespace vox {

/// Which estimator, with its parameters. Text form (CLI, configs, result tables):
///   "true" | "true:phong" | "zh" | "tw" | "tw:r=3,win=ball,w=gauss" | "pca:r=3" | "cd" ...
/// true:phong is Kind::True with `phong` set (TrueNormals below): wherever the code asks for
/// the source geometry of `true`, it asks for it for true:phong too.
/// tw parameters: r (radius in voxels, default 2), win ∈ {cube, ball} (default cube),
/// w ∈ {one, inv, hat, gauss} (default one; hat = max(0, 1 − d/(r+1)); gauss = exp(−d²/(2σ²))
/// with σ = r/2). zh ≡ tw:r=1,win=cube,w=one.
struct NormalSpec {
  enum class Kind { True, ThurmerWuthrich, Pca, CentralDifference };
  enum class Window { Cube, Ball };
  enum class Weight { One, InverseDistance, Hat, Gauss };
  Kind kind = Kind::ThurmerWuthrich;
  int radius = 2;
  Window window = Window::Cube;
  Weight weight = Weight::One;
  bool phong = false;  ///< Kind::True only: "true:phong" (smooth corner normals interpolated)
  /// Canonical name with every parameter, e.g. "tw:r=2,win=cube,w=one", "zh", "true",
  /// "true:phong".
  std::string name() const;
  /// \throws InvalidInput naming the bad part.
  static NormalSpec parse(const std::string& text);
};

/// Estimate normals for `points` (usually surface_points(scene)). `tw` sums over empty
/// points q (not in p's object) of the window: N = normalize(Σ w(|q−p|)(q−p)/|q−p|); a zero
/// sum falls back to the nearest-empty 6-neighbour direction (documented; never NaN).
/// `true` requires geometry (InvalidInput otherwise). Parallel (TBB), deterministic.
///
/// Details (index space; "empty for p" = not a voxel of p's object, out-of-grid included):
/// - tw/zh: each window term w·(q−p)/|q−p| is rounded to a multiple of 2^-40 and summed in
///   64-bit integers, so the sum is exact, independent of order and thread count, exactly
///   symmetric in symmetric configurations, and "zero" is an exact test.
/// - Fallback (tw, zh, cd, pca orientation) when that sum is exactly zero, in this order:
///   the sum of the unit directions to the empty 6-neighbours; if that is zero too (e.g. a
///   one-voxel-thick plate), the first empty 6-neighbour direction in the order +z, −z, +y,
///   −y, +x, −x; if p has no empty 6-neighbour, (0, 0, 1). Counted in NormalStats::fallbacks.
/// - pca:r: object points of p's object (p included) in the ball |q−p| ≤ r; the eigenvector of
///   the smallest eigenvalue of their covariance (moments summed exactly in integers), oriented
///   by the sign of its dot product with the tw vector of the same ball (w=one), or with the
///   fallback direction when that product is zero. When the smallest eigenvalue is not simple
///   (λ1 − λ0 ≤ 1e-12·Σ|λ|, e.g. a lone voxel) the plane is undetermined: the tw vector of that
///   ball is used instead (a fallback).
/// - cd:r: central differences (χ(p−e_a) − χ(p+e_a)) of p's object's indicator χ smoothed by a
///   Gaussian (σ = r/2, truncated to the cube of radius r, normalized).
/// - true: TrueNormals below, world position of each voxel centre; true:phong: the same with
///   TrueNormals(geometry, true) (on primitives identical to true).
std::vector<Vec3> estimate_normals(const ClassifiedScene& scene, const SurfacePoints& points,
                                   const NormalSpec& spec, const SceneGeometry* geometry = nullptr);

/// What estimate_normals did besides the vectors.
struct NormalStats {
  std::size_t points = 0;
  std::size_t fallbacks = 0;  ///< points whose estimator sum was exactly zero (see above)
};
/// estimate_normals, also filling `stats` (may be null).
std::vector<Vec3> estimate_normals(const ClassifiedScene& scene, const SurfacePoints& points,
                                   const NormalSpec& spec, const SceneGeometry* geometry,
                                   NormalStats* stats);

/// The unnormalized `tw` sum Σ w(|q−p|)(q−p)/|q−p| over empty points q of the window (the
/// fast path's exact fixed-point sum, converted to double). \pre spec.kind is tw.
Vec3 tw_sum(const ClassifiedScene& scene, Coord p, const NormalSpec& spec);

/// The same `tw` vector summed the other way: −Σ w(|q−p|)(q−p)/|q−p| over object points q
/// in the window (equal in a symmetric window; a unit test). Slow path, for tests: plain
/// double arithmetic, no precomputed table, so it is an independent oracle of tw_sum.
Vec3 tw_object_sum(const ClassifiedScene& scene, Coord p, const NormalSpec& spec);

/// `true` normals (DESIGN.md, Normals) of a scene's solids, world space. The constructor
/// copies the solids and, per mesh solid, builds a CGAL AABB tree (with accelerated distance
/// queries) and the unit face normals and angle-weighted pseudo-normals (Bærentzen–Aanæs):
/// vertex = normalize(Σ_f angle_f(v)·n_f) over incident faces, edge = normalize(Σ n_f) over
/// the (two) incident faces. Cost O(F log F) per mesh.
///
/// Query: the closest point on the mesh; if it lies within ε = 1e-9 × (mesh bounding-box
/// diagonal) of an edge line of its face it is on that edge (of two edges: on their vertex),
/// and the edge's (vertex's) pseudo-normal is used, else the face normal. Several closest
/// features (distances within 1e-10 × diagonal of the minimum, closest points at least
/// 1e-4 × diagonal apart; e.g. a point inside a box on the bisector of an edge) are averaged:
/// normalize(Σ of their distinct normals), as Primitive::normal does for a box. Primitives use
/// Primitive::normal. Thread safety: every const member is safe to call concurrently.
///
/// `phong` (estimator "true:phong"): the smooth surface a tessellation stands for. Each mesh
/// also gets its corner normals (vox::corner_normals, vox/mesh/remesh.hpp: angle-weighted
/// vertex normals of the fan around each vertex, not smoothed across creases of more than
/// kCreaseAngleDegrees, walked on OpenMesh's half-edge structure), and the normal of a closest
/// feature is interpolated from them instead: a face, barycentrically, normalize(Σ l_i·c_i)
/// over its corners; an edge, normalize(Σ over its faces of that interpolation at the closest
/// point); a vertex, normalize(Σ over its faces of angle·corner normal). On flat-faced meshes
/// (every edge a crease or flat) this is exactly the `true` normal up to rounding; on a
/// tessellated sphere it is close to the sphere's normal. Primitives are exact geometry: their
/// normal is Primitive::normal either way. \throws InvalidInput (constructor) for a mesh that
/// is non-manifold, inconsistently oriented or has duplicate faces ("normals 'true:phong':
/// mesh 'NAME': <defects> ..."): use `true` for those.
class TrueNormals {
 public:
  explicit TrueNormals(const SceneGeometry& geometry, bool phong = false);
  ~TrueNormals();
  TrueNormals(TrueNormals&&) noexcept;
  TrueNormals& operator=(TrueNormals&&) noexcept;

  bool phong() const;  ///< constructed for "true:phong"
  enum class Feature { Analytic, Face, Edge, Vertex };
  struct Query {
    Vec3 normal = Vec3::Zero();           ///< outward unit normal
    Vec3 closest = Vec3::Zero();          ///< closest mesh point (Analytic: the query point itself)
    double distance = 0.0;                ///< |closest − p| (Analytic: 0)
    Feature feature = Feature::Analytic;  ///< of the nearest feature (first in face order)
    int ties = 1;                         ///< distinct closest features averaged
  };
  /// Normal of solid `solid` (an index into geometry.solids) at world point p_ws.
  Query query(int solid, const Vec3& p_ws) const;
  Vec3 normal(int solid, const Vec3& p_ws) const { return query(solid, p_ws).normal; }
  /// One normal per point at the world position of its voxel centre, spec.world(point)
  /// (parallel, deterministic). Needs no voxel of the scene: only the grid and the points'
  /// object ids, so dense and packed scenes get the same vectors.
  /// \throws InvalidInput "normals 'true' need the source mesh or primitive of object N".
  std::vector<Vec3> normals(const GridSpec& spec, const SurfacePoints& points) const;
  /// normals(scene.spec(), points).
  std::vector<Vec3> normals(const ClassifiedScene& scene, const SurfacePoints& points) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> m_impl;
};

// ---------------------------------------------------------------------------------------------
// Packed scenes (large grids; libvox/src/normals/packed_normals.cpp)

/// estimate_normals for a packed scene: bit-for-bit the vectors (and stats) estimate_normals
/// returns on the dense form of the scene. `tw` / `zh`: the same fixed-point window sum over
/// points empty for p's object and the same fallback, read from the object's bit box. `true`
/// and `true:phong`: TrueNormals(*geometry, spec.phong).normals(scene.spec, points). Parallel
/// (TBB), deterministic.
/// \throws InvalidInput for `pca` and `cd` ("normals 'pca:r=3' need the dense scene"), a
/// radius outside 1..16, `true` without geometry, points outside the grid or whose object is not
/// in the scene.
std::vector<Vec3> estimate_normals(const PackedScene& scene, const SurfacePoints& points,
                                   const NormalSpec& spec, const SceneGeometry* geometry = nullptr,
                                   NormalStats* stats = nullptr);

/// Angular error statistics in degrees.
struct AngularError {
  double mean = 0, rms = 0, p95 = 0, max = 0;
  std::size_t count = 0;
};
AngularError angular_error(const std::vector<Vec3>& estimate, const std::vector<Vec3>& truth);

}  // namespace vox
