// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// \file The conjecture study's core (docs/conjecture.md): surface classes from the topology
/// checks, the 6- vs 26-ray comparison of one view, and the shrinker of counterexamples.
/// Index space unless a name says world.

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "vox/camera/camera.hpp"
#include "vox/core/scene.hpp"
#include "vox/normals/normals.hpp"
#include "vox/surface/surface.hpp"
#include "vox/visibility/visibility.hpp"

namespace vox::conjecture {

// --- classes --------------------------------------------------------------------------------

/// The checks a class rule reads, from check_object (object 1, border6).
struct Topology {
  bool o6_connected = false;
  bool s6_touches_inside = false;
  bool s26_touches_inside = false;
  bool separating6 = false, separating26 = false;
  double mr26_6 = 0, mr6_26 = 0;               ///< fraction of S passing mr(26,6) / mr(6,26)
  std::size_t critical_O = 0, critical_I = 0;  ///< well_composed(O), well_composed(I) failures
  std::size_t tunnels26 = 0;
  std::size_t surface = 0, inside = 0;
  bool well_composed() const { return critical_O == 0 && critical_I == 0; }
};
Topology topology(const ClassifiedScene& scene, ObjectId object = 1);

/// Named surface classes, first matching rule wins (documented in docs/conjecture.md):
///   thin      tunnels26 > 0 (a 26-step can cross O: the paper's Fig. 2(a))
///   dt-wc     dt(6,26) or dt(26,6) below, and well composed (no critical configuration of O, I)
///   dt(6,26)  o6_connected, separating(26), every point of S passes mr(6,26)
///   dt(26,6)  o6_connected, separating(6), every point of S passes mr(26,6)
///   closed    o6_connected and separating(6) or separating(26), some point fails the MR test
///   open      the rest (Z^3 − S not two components each adjacent to every point)
/// The conjecture is claimed for dt-wc, dt(6,26), dt(26,6). Depends on the voxel set only.
std::string surface_class(const Topology& t);
bool is_claimed(const std::string& surface_class);
/// All class names in table order.
const std::vector<std::string>& class_names();
/// "name=pass|fail" (or fractions) for every check the rules read, for witness.json.
std::vector<std::pair<std::string, std::string>> check_list(const Topology& t);

// --- one view -------------------------------------------------------------------------------

/// Kinds of 6/26 disagreement at a front-facing point (same normals, halfspace criterion).
enum class Kind {
  None,
  LeakInside,   ///< 26 visible, 6 occluded by an inside point (a leak through the object)
  LeakSurface,  ///< 26 visible, 6 occluded by a surface point
  Blocked26     ///< 26 occluded, 6 visible
};
const char* to_string(Kind k);
Kind disagreement(PointState s6, PointState s26);

/// The two visibility runs of one view.
struct ViewRuns {
  std::vector<PointVisibility> six, twentysix;
};
ViewRuns run_view(const ClassifiedScene& scene, const SurfacePoints& points,
                  const std::vector<Vec3>& normals, const Camera& camera,
                  const Criterion& criterion = {});

// --- shrinking ------------------------------------------------------------------------------

/// A disagreement to preserve: point p (grid coordinates of `scene`), its kind, under camera
/// and normals; the shape must keep `surface_class`.
struct Witness {
  Scene scene;  ///< one object, id 1
  Coord point;
  Kind kind = Kind::None;
  std::string surface_class;
};

struct ShrinkOptions {
  NormalSpec normals{};
  Criterion criterion{};
  double seconds = 2.0;  ///< time budget of the greedy removal
  int max_trials = 20000;
};

struct ShrinkReport {
  std::size_t voxels_before = 0, voxels_after = 0;
  int trials = 0;
  bool cropped = false;
  bool complete = false;  ///< a full pass removed nothing (1-minimal), within the budget
};

/// True iff, for `w.scene` (classified with border6), w.point is a surface point whose 6- and
/// 26-ray decisions under camera/normals differ by w.kind and the class is w.surface_class.
bool holds(const Witness& w, const Camera& camera, const ShrinkOptions& options);

/// Shrink a witness: crop to a box around the point and its two rays (smallest margin that
/// keeps the property), then greedily remove voxels (largest distance from p first; only the
/// 6-component of p is kept) while `holds` stays true. The result's grid is the bounding box of
/// the object grown by one empty voxel; its origin keeps world coordinates (the camera is
/// unchanged). \pre holds(w, camera, options).
Witness shrink(const Witness& w, const Camera& camera, const ShrinkOptions& options,
               ShrinkReport* report = nullptr);

/// The scene restricted to the box [lo, hi] (grid coordinates of `scene`), padded by one
/// empty voxel; world coordinates are kept (origin moved). Only the 6-component containing
/// `keep` (in the old coordinates) stays, when given.
Scene crop(const Scene& scene, Coord lo, Coord hi, std::optional<Coord> keep = std::nullopt);

/// The voxels of the discrete ray of p (index space) up to and including `blocker` (or to the
/// end when blocker is (−1,−1,−1)).
std::vector<Coord> ray_until(const GridSpec& spec, Coord p, const Camera& camera, RayModel model,
                             Coord blocker);

/// A PNG-ready picture of a witness: three axis projections (xy, xz, yz), object voxels grey
/// (surface light, inside dark, nearest shown), the 6-ray blue, the 26-ray red (both: purple),
/// p green, blockers outlined black; a caption per panel.
void write_ray_png(const std::filesystem::path& path, const ClassifiedScene& scene, Coord p,
                   const std::vector<Coord>& ray6, const std::vector<Coord>& ray26,
                   const std::string& title);

/// The 48 symmetries of the cube grid (24 rotations × mirror): the volume with axis
/// permutation `perm` and axes flipped where flip[a]; the grid dims permuted.
Scene transform(const Scene& scene, const std::array<int, 3>& perm,
                const std::array<bool, 3>& flip);

}  // namespace vox::conjecture
