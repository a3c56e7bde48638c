// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// \file Exact references (DESIGN.md, Exact references and metrics): what a camera really sees
/// of the continuous solids (mesh reference, world space) or of the union of closed voxel cubes
/// (cube reference, index space), per surface point and as depth images.

#include <cstdint>
#include <limits>
#include <memory>
#include <optional>
#include <utility>
#include <vector>

#include "vox/camera/camera.hpp"
#include "vox/core/scene.hpp"
#include "vox/exact/backend.hpp"
#include "vox/surface/surface.hpp"
#include "vox/voxelize/voxelize.hpp"

namespace vox {

// ---------------------------------------------------------------------------------------------
// Exact solids along rays (the intrusion metric, vox/metrics/metrics.hpp)
// ---------------------------------------------------------------------------------------------

/// First point of a segment on a solid.
struct SolidHit {
  double t = 0;    ///< segment parameter: point = a + t·(b − a), t ∈ [0, 1]
  int solid = -1;  ///< the solid met (ExactSolids::solid_of numbering)
};

/// The exact solids of a scene as closed point sets, queried along segments (world space).
/// Two implementations: MeshReference (the meshed solids; one solid may hold several objects,
/// e.g. the 6-components of one mesh) and CubeSolids (one solid per object: the union of its
/// closed voxel cubes). Every const member may be called concurrently.
class ExactSolids {
 public:
  virtual ~ExactSolids() = default;
  /// The solid of object `id`, or −1 when it has none.
  virtual int solid_of(ObjectId id) const = 0;
  /// A box containing every solid (world).
  virtual Eigen::AlignedBox3d solids_bounds() const = 0;
  /// The first point (smallest t ∈ [0, 1]) of the closed segment a → b that lies on a solid's
  /// boundary (any solid, or only solid `only` when `only` ≥ 0). nullopt when none is met.
  virtual std::optional<SolidHit> first_hit(const Vec3& a, const Vec3& b, int only = -1) const = 0;
  /// Length (world) of the part of the segment [a, b] that lies inside solid `solid`.
  virtual double inside_length(int solid, const Vec3& a, const Vec3& b) const = 0;
  /// min(cap, Euclidean distance from x to the closed solid), 0 inside (world units).
  virtual double distance_to_solid(int solid, const Vec3& x, double cap) const = 0;
};

// ---------------------------------------------------------------------------------------------
// Mesh reference
// ---------------------------------------------------------------------------------------------

struct MeshReferenceOptions {
  /// Primitives are meshed with Primitive::mesh(primitive_detail) (icosphere level 6 = 81920
  /// faces: chord error ≈ 4e-5 r); occlusion and closest points use these meshes, never the
  /// analytic surface, so both tests see the same solid.
  int primitive_detail = 6;
  /// Offset of the shadow-ray start along the normal: ε = epsilon_rel × (diagonal of the
  /// bounding box of all scene triangles). Default 1e-6 (≈ 1e-4 voxel at 128^3).
  double epsilon_rel = 1e-6;
  /// Certified (default): own BVH + certified float predicates + CGAL exact fallback; Cgal:
  /// CGAL's AABB tree throughout (the oracle). Same answers (see MeshReference).
  ExactBackend backend = ExactBackend::Certified;
};

/// A ray hit on the scene's triangles (world space).
struct Hit {
  double t = 0;                ///< ray parameter: point = origin + t·dir (dir as passed)
  Vec3 point = Vec3::Zero();   ///< hit point
  Vec3 normal = Vec3::Zero();  ///< unit normal of the hit triangle (its orientation, outward)
  int solid = -1;              ///< index into SceneGeometry::solids
  ObjectId object = 0;         ///< lowest object id made from `solid` (0: none)
  std::size_t triangle = 0;    ///< index into the reference's triangle list (solid order)
};

/// What the mesh reference decided for one point.
struct ExactPointQuery {
  Vec3 closest = Vec3::Zero();   ///< m(p): closest point on the object's own mesh
  Vec3 normal = Vec3::Zero();    ///< true normal at m(p) (face normal or pseudo-normal)
  bool is_front_facing = false;  ///< normal · r̃(m(p)) > 0
  bool is_occluded = false;      ///< the shadow segment / half-line meets a triangle
  bool is_visible() const { return is_front_facing && !is_occluded; }
};

/// The mesh reference (total error). Built once in the constructor from the scene's solids:
/// every solid becomes a world-space triangle mesh (meshes as given, primitives through
/// Primitive::mesh(options.primitive_detail)); one acceleration structure holds ALL triangles
/// (any-hit and closest-hit queries), and per solid a TrueNormals closest-point structure
/// gives m(p) and the true normal at m(p) (face normal; on an edge or vertex the angle-weighted
/// pseudo-normal). Cost O(F log F).
///
/// Queries are exact in their predicates (CGAL Epick semantics): a segment or half-line that
/// touches a triangle, an edge or a vertex exactly counts as a hit (closed triangles).
///
/// Backends (MeshReferenceOptions::backend), with identical answers:
/// - Cgal: one CGAL AABB tree (do_intersect, first_intersection, all_intersections).
/// - Certified (default): libvox's BVH (libvox/src/exact/bvh.hpp: binned SAH, double
///   precision) whose traversal is conservative (node boxes padded per query by
///   δ = 2^-49·(L + M), L the distance from the ray's origin to the far side of the scene box,
///   M its largest |coordinate|: more than the slab test's rounding, so no triangle the exact
///   predicate accepts is skipped); each visited triangle is decided by Shewchuk-style
///   orient3d signs under a static error bound (libvox/src/exact/certified.hpp) when every sign
///   it needs is certain and non-zero, and otherwise by CGAL::do_intersect on the same
///   Triangle_3 and Segment_3 / Ray_3 the Cgal backend builds (same doubles). Closest hits:
///   every triangle the ray meets gets CGAL's own construction (CGAL::intersection, or directly
///   its line–plane step when the certified signs prove CGAL takes that branch) and CGAL's ray
///   distance; the smallest wins, exact ties the smallest triangle index (CGAL: its traversal
///   order, so on an exact tie `Hit::triangle` may differ, never t, point or solid; between
///   solids that touch, the solid may differ too). No pruning along the ray: a constructed
///   point may lie outside its triangle's box, so no box bound proves a farther node useless.
///   One CGAL 5.5 defect is not reproduced: intersection(Ray_3, Triangle_3) returns a segment
///   for a half-line collinear with an edge that starts beyond that edge, and
///   first_intersection calls it on leaf triangles without do_intersect, so the Cgal backend
///   may report a hit that the exact predicate denies; the Certified backend counts only
///   triangles that do_intersect accepts. certified_stats() counts the triangle decisions and
///   the exact fallbacks.
/// Thread safety: every const member may be called concurrently.
/// \throws InvalidInput for a solid that cannot be meshed (a half-space) or has no faces.
class MeshReference final : public ExactSolids {
 public:
  explicit MeshReference(const SceneGeometry& geometry, const MeshReferenceOptions& options = {});
  ~MeshReference() override;
  MeshReference(MeshReference&&) noexcept;
  MeshReference& operator=(MeshReference&&) noexcept;

  /// Any-hit: does the segment origin + t·dir, t ∈ [0, tmax] (tmax = ∞: the half-line) meet a
  /// triangle? dir need not be unit; tmax ≤ 0 returns false. World space.
  /// \throws InvalidInput for a non-finite origin or direction, a zero direction, NaN tmax.
  bool any_hit(const Vec3& origin, const Vec3& dir,
               double tmax = std::numeric_limits<double>::infinity()) const;
  /// Closest-hit: the hit with the smallest t ∈ [0, tmax] (a ray lying in a triangle's plane
  /// hits at the nearest point of the overlap). std::nullopt when nothing is hit.
  std::optional<Hit> closest_hit(const Vec3& origin, const Vec3& dir,
                                 double tmax = std::numeric_limits<double>::infinity()) const;

  /// Decide one point p_ws (world) of `object` (DESIGN.md): m(p), its true normal N, front
  /// facing iff N · r̃ > 0 with r̃ = camera.to_viewer(m(p)); then the segment from m(p) + ε·N
  /// to the centre c (perspective) or the half-line from m(p) + ε·N along r̃ (orthographic)
  /// must meet no triangle of the scene (own mesh included). Back-facing points are not traced.
  /// \throws InvalidInput if the object has no solid.
  ExactPointQuery query_point(ObjectId object, const Vec3& p_ws, const Camera& camera) const;

  /// query_point(...).is_visible() for every surface point (voxel centre in world space), in
  /// the order of `points`: 1 = exactly visible. Parallel (TBB), deterministic. It is
  /// exact_visible(closest_points(spec, points), camera).
  /// \throws InvalidInput naming the first object of `points` without a solid.
  std::vector<std::uint8_t> exact_visible(const GridSpec& spec, const SurfacePoints& points,
                                          const Camera& camera) const;
  /// The camera-independent half of exact_visible: m(p) and its true normal N for every point
  /// (at spec.world(point)), in the order of `points`. Parallel, deterministic. Views of one
  /// scene share it (ExactReference::visible computes it once). 48 bytes per point.
  /// \throws InvalidInput as exact_visible.
  struct ClosestPoints {
    std::vector<Vec3> closest, normal;
  };
  ClosestPoints closest_points(const GridSpec& spec, const SurfacePoints& points) const;
  /// The decisions of exact_visible from cp = closest_points(spec, points), without the nearest
  /// searches (query_point's decision on the same m(p) and N).
  std::vector<std::uint8_t> exact_visible(const ClosestPoints& cp, const Camera& camera) const;
  std::vector<std::uint8_t> exact_visible(const ClassifiedScene& scene, const SurfacePoints& points,
                                          const Camera& camera) const {
    return exact_visible(scene.spec(), points, camera);
  }

  double epsilon() const;              ///< ε in world units
  Eigen::AlignedBox3d bounds() const;  ///< bounding box of all triangles
  std::size_t num_triangles() const;
  /// The triangles (world space), solid after solid: triangle t is rows 3t..3t+2 of #3T×3.
  const Eigen::MatrixXd& triangle_corners() const;
  /// Solid of each triangle.
  const std::vector<int>& triangle_solid() const;

  /// Certified backend: triangle decisions made so far by all queries (`tests`) and how many
  /// of them needed CGAL's exact predicate (`fallbacks`). Zero for the Cgal backend.
  struct CertifiedStats {
    std::uint64_t tests = 0, fallbacks = 0;
  };
  CertifiedStats certified_stats() const;
  void reset_certified_stats() const;  ///< sets both counters to 0

  // ExactSolids (solid = index into SceneGeometry::solids). first_hit: CGAL first
  // intersection of the segment (closed triangles); only ≥ 0: every intersection of the
  // segment, the smallest t of that solid's triangles. inside_length: the segment is cut at
  // every intersection with the solid's triangles, and each piece's midpoint is classified by
  // the sign of (x − m(x))·N(m(x)) (closest point and its angle-weighted pseudo-normal, exact
  // for a closed oriented manifold mesh; Bærentzen & Aanæs 2005), or, where x has several
  // closest features (medial axis), by the parity of a half-line's crossings.
  // distance_to_solid: |x − m(x)|, 0 when that test says inside.
  int solid_of(ObjectId id) const override;
  Eigen::AlignedBox3d solids_bounds() const override { return bounds(); }
  std::optional<SolidHit> first_hit(const Vec3& a, const Vec3& b, int only = -1) const override;
  double inside_length(int solid, const Vec3& a, const Vec3& b) const override;
  double distance_to_solid(int solid, const Vec3& x, double cap) const override;

 private:
  /// query_point's decision once m(p) and its true normal are known.
  ExactPointQuery decide_point(const Vec3& closest, const Vec3& normal, const Camera& camera) const;
  void require_solids(const SurfacePoints& points) const;
  struct Impl;
  std::unique_ptr<Impl> m_impl;
};

// ---------------------------------------------------------------------------------------------
// Cube reference (index space; no mesh needed)
// ---------------------------------------------------------------------------------------------

/// The union of the closed unit cubes [v − ½, v + ½]^3 of all object voxels of `scene`.
///
/// Traversal: a 3D DDA (Amanatides–Woo) over the cells the ray crosses, from the start to the
/// end of the ray clipped to the grid's box [−½, dims − ½]^3; at the start point and at every
/// cell's exit point, all cubes containing that point (within 1e-7) are candidates, and each
/// candidate object cube is decided by a closed slab test in double. Every closed cube that
/// meets the ray contains the ray's start or a cell exit point, so no cube is missed.
///
/// Grazing rule (closed cubes, conservative): a ray that touches a cube only at an edge, a
/// corner, or runs along a face hits it. The decision is the floating-point slab test: exact
/// when the slab quotients (bound − o_a)/d_a are exact (e.g. half-integer bounds and
/// power-of-two direction ratios); otherwise a touch within rounding may go either way.

/// Any-hit over the cube union: does o + t·d, t ∈ [0, tmax], meet a closed object cube other
/// than `skip` (index space)? \pre d ≠ 0.
bool cube_any_hit(const Scene& scene, const Vec3& o_is, const Vec3& d_is,
                  double tmax = std::numeric_limits<double>::infinity(),
                  std::optional<Coord> skip = std::nullopt);

struct CubeHit {
  double t = 0;  ///< entry parameter (≥ 0) of the first cube met
  Coord voxel;
  ObjectId object = 0;
};
/// Closest-hit over the cube union: the cube with the smallest entry parameter in [0, tmax]
/// (ties: the first in candidate order, z-major then y then x). \pre d ≠ 0.
std::optional<CubeHit> cube_closest_hit(const Scene& scene, const Vec3& o_is, const Vec3& d_is,
                                        double tmax = std::numeric_limits<double>::infinity());

/// Cube reference (DESIGN.md): p is exactly visible iff some exposed face of p's cube (its
/// 6-neighbour across the face is no object voxel; out of grid counts as empty) is front
/// facing (outward face normal · r̃ > 0, r̃ = camera.to_viewer at the face centre) and the
/// half-line (orthographic) or segment to c (perspective) from the face centre meets no
/// object cube other than p's own (which it leaves at once: cubes are convex). No ε offset is
/// needed: the only cubes containing a face centre are p's and the empty neighbour's.
/// One flag per point, order of `points`. Parallel (TBB), deterministic.
/// \throws InvalidInput if the perspective centre lies in an object voxel's closed cube.
std::vector<std::uint8_t> cube_visible(const ClassifiedScene& scene, const SurfacePoints& points,
                                       const Camera& camera);

/// The cube reference's solids for ExactSolids: solid id = object id, solid = the union of the
/// object's closed voxel cubes (world space through the scene's GridSpec). first_hit:
/// cube_closest_hit (grazing rule above) restricted to object cubes (of `only`); inside_length:
/// a DDA over the cells the segment crosses, summing the pieces in the object's cells (a piece
/// running exactly along a face between an object cube and an empty one counts on the side
/// the DDA chose: a set of rays of measure zero); distance_to_solid: the distance to the nearest
/// object cube among the voxels within `cap` (closed boxes, exact in double).
/// Holds a reference to `scene`, which must outlive it.
class CubeSolids final : public ExactSolids {
 public:
  explicit CubeSolids(const Scene& scene) : m_scene(scene) {}
  int solid_of(ObjectId id) const override { return id == 0 ? -1 : static_cast<int>(id); }
  Eigen::AlignedBox3d solids_bounds() const override;
  std::optional<SolidHit> first_hit(const Vec3& a, const Vec3& b, int only = -1) const override;
  double inside_length(int solid, const Vec3& a, const Vec3& b) const override;
  double distance_to_solid(int solid, const Vec3& x, double cap) const override;

 private:
  const Scene& m_scene;
};

// ---------------------------------------------------------------------------------------------
// Exact depth images
// ---------------------------------------------------------------------------------------------

/// A pixel window of Camera::project's (u, v) plane. Pixel (x, y), x to the right (+u), y
/// downward (row 0 at the top, −v): its square is [u_min + x·s, u_min + (x+1)·s] ×
/// [v_max − (y+1)·s, v_max − y·s] with s = pixel; its centre ray samples the scene.
struct ImageFrame {
  int width = 0, height = 0;
  double u_min = 0, v_max = 0;
  double pixel = 1;  ///< side of a pixel in (u, v) units

  std::size_t size() const { return static_cast<std::size_t>(width) * height; }
  std::size_t index(int x, int y) const { return static_cast<std::size_t>(y) * width + x; }
  /// (u, v) of the centre of pixel (x, y).
  std::pair<double, double> centre(int x, int y) const {
    return {u_min + (x + 0.5) * pixel, v_max - (y + 0.5) * pixel};
  }
  /// Continuous pixel coordinates of (u, v): pixel (x, y) covers [x, x+1) × [y, y+1).
  std::pair<double, double> to_pixel(double u, double v) const {
    return {(u - u_min) / pixel, (v_max - v) / pixel};
  }
  /// The pixel containing (u, v), or nullopt outside the window.
  std::optional<std::pair<int, int>> pixel_of(double u, double v) const;
  /// The same window with k×k pixels per pixel (sub-pixel sampling).
  ImageFrame refined(int k) const;
};

/// Default frame: the projection of the grid's box [−½, dims − ½]^3 (index space, 8 corners)
/// with one pixel ≈ one voxel: orthographic s = h / pixels_per_voxel; perspective s = the
/// projected size of h at the look-at point. Pixel edges are snapped to the projected edges
/// of voxel (0,0,0) (its centre ± half a voxel): in an axis-aligned orthographic view each
/// voxel covers k×k pixels, and at k = 1 pixel centres are the projections of voxel centres.
/// If a corner is behind a perspective camera, the window is the field of view's [−1, 1]^2.
/// \throws InvalidInput when the image would exceed 16384 pixels on a side.
ImageFrame default_frame(const GridSpec& spec, const Camera& camera, double pixels_per_voxel = 1.0);

/// Depth image: per pixel, Camera::project's depth of the closest surface on the centre ray
/// (+∞ for background) and the object seen (0 = background). Row-major, ImageFrame::index.
struct DepthImage {
  ImageFrame frame;
  std::vector<float> depth;
  std::vector<ObjectId> object;
  int width() const { return frame.width; }
  int height() const { return frame.height; }
  bool is_background(std::size_t i) const { return object[i] == 0; }
};

/// World-space ray of a pixel centre: orthographic, along forward() from a point in front of
/// `front_box` (any box containing the scene); perspective, from the centre through the pixel.
/// Returns origin and unit direction.
std::pair<Vec3, Vec3> pixel_ray(const Camera& camera, const ImageFrame& frame, int x, int y,
                                const Eigen::AlignedBox3d& front_box);

/// Exact depth image of the mesh reference's triangles (closest hit per pixel centre).
/// Parallel (TBB), deterministic.
DepthImage render_depth_mesh(const MeshReference& reference, const Camera& camera,
                             const ImageFrame& frame);
/// Depth image of the union of closed object cubes (cube_closest_hit per pixel centre).
DepthImage render_depth_cubes(const Scene& scene, const Camera& camera, const ImageFrame& frame);

}  // namespace vox
