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
#include "vox/scene/load.hpp"
#include "vox/surface/surface.hpp"
#include "vox/visibility/visibility.hpp"

namespace vox::conjecture {

// --- predicates and hypotheses --------------------------------------------------------------

/// The predicates of one scene's objects, from check_object (border6), combined over the
/// objects of the scene (a shape has one object, an occluder scene two): booleans hold for
/// every object, counts are summed. Every field is a column of shapes.csv.
struct Topology {
  std::size_t objects = 0;
  bool o6_connected = true;
  bool s6_touches_inside = true;                 ///< every p in S is 6-adjacent to I (Sect. 3.2)
  bool s26_touches_inside = true;                ///< every p in S is 26-adjacent to I (Sect. 2)
  bool separating6 = true, separating26 = true;  ///< global: Z^3 − S has two α-components
  /// Per S-component (26-components of S): each separates Z^3 − C into two α-components with
  /// every point of C α-adjacent to both. Lets objects with cavities qualify.
  bool sep_components6 = true, sep_components26 = true;
  std::size_t mr26_6_failed = 0, mr6_26_failed = 0;  ///< points of S failing mr(26,6) / mr(6,26)
  std::size_t critical_O = 0, critical_I = 0;  ///< well_composed(O), well_composed(I) failures
  std::size_t tunnels26 = 0;                   ///< 26-tunnels of O (Fig. 2(a))
  std::size_t i_tunnels26 = 0;  ///< 26-tunnels of I (a 26-step of Z^3 − I crossing I)
  std::size_t surface = 0, inside = 0;
  bool well_composed() const { return critical_O == 0 && critical_I == 0; }
  double mr26_6() const;  ///< fraction of S passing mr(26,6)
  double mr6_26() const;
};
/// Predicates of every object of the scene (or only `object` when non-zero).
Topology topology(const ClassifiedScene& scene, ObjectId object = 0);

/// A hypothesis on the scene: a named conjunction of predicates. A shape belongs to every
/// hypothesis it satisfies (they overlap; there is no first-match class). `claimed`: the paper
/// claims (conjectures) that 26-rays suffice under it.
struct Hypothesis {
  std::string name;  ///< e.g. "paper", "dt(26,6)", "paper+I26free"
  std::string rule;  ///< the predicates, in the columns' names
  bool claimed = false;
  std::string why;  ///< one line: where the paper states it, or why it is tested
  bool (*holds)(const Topology&) = nullptr;
};
/// The hypotheses in table order (docs/conjecture.md): all, paper, dt(26,6), dt(6,26),
/// well-composed, I26free, O26free and their useful intersections.
const std::vector<Hypothesis>& hypotheses();
const Hypothesis& hypothesis(const std::string& name);  ///< \throws InvalidInput
/// Names of the hypotheses t satisfies, in table order, joined by ' ' (a shapes.csv cell).
std::string hypotheses_of(const Topology& t);
/// The space-separated words of a cell (hypothesis lists in the CSV files, "i j k" points).
std::vector<std::string> split_words(const std::string& s);
/// "name=value" for every predicate, for witness.json (and the CSV columns, same names).
std::vector<std::pair<std::string, std::string>> check_list(const Topology& t);

// --- one view -------------------------------------------------------------------------------

/// Kinds of 6/26 disagreement at a front-facing point p (same normals, same criterion):
///   FirstStep       26 visible, the 6-ray's deciding voxel lies in p's 3×3×3 block (a
///                   corner cut at the start: the 26-ray steps diagonally past it);
///   ThroughInside   26 visible, the 6-ray is stopped by an inside point beyond the block
///                   (a leak through I, the inside-point analogue of Fig. 2(a));
///   GrazingSurface  26 visible, the 6-ray is stopped by a surface point beyond the block
///                   (the half-space test rejects it, the 26-ray steps past it);
///   Blocked26       26 occluded (by anything), 6 visible.
enum class Kind { None, FirstStep, ThroughInside, GrazingSurface, Blocked26 };
constexpr int kKinds = 5;
const char* to_string(Kind k);
Kind parse_kind(const std::string& s);  ///< \throws InvalidInput
/// The kind of disagreement of p's two decisions (blocker6 = the 6-ray's deciding voxel).
Kind disagreement(const PointVisibility& six, const PointVisibility& twentysix, Coord p);
/// What made a kind possible at p (whatever the 26-ray did): FirstStep: the 6-ray is decided
/// in p's block; ThroughInside / GrazingSurface: the 6-ray is stopped by an inside / surface
/// point beyond it; Blocked26: the 6-ray reaches the end. None for back-facing points.
Kind opportunity(const PointVisibility& six, Coord p);

/// The two visibility runs of one view.
struct ViewRuns {
  std::vector<PointVisibility> six, twentysix;
};
ViewRuns run_view(const ClassifiedScene& scene, const SurfacePoints& points,
                  const std::vector<Vec3>& normals, const Camera& camera,
                  const Criterion& criterion = {});
/// The same on a loaded scene (its points; the visibility structure is built once and shared
/// by every view of the scene).
ViewRuns run_view(const LoadedScene& scene, const std::vector<Vec3>& normals, const Camera& camera,
                  const Criterion& criterion = {});

// --- shrinking ------------------------------------------------------------------------------

/// A disagreement to preserve: point p (grid coordinates of `scene`), its kind, under camera
/// and normals; the scene must keep satisfying every hypothesis in `hypotheses`.
struct Witness {
  Scene scene;  ///< one or more objects
  Coord point;
  Kind kind = Kind::None;
  std::vector<std::string> hypotheses;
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
/// 26-ray decisions under camera/normals differ by w.kind and the scene satisfies every
/// hypothesis of w.hypotheses.
bool holds(const Witness& w, const Camera& camera, const ShrinkOptions& options);

/// Shrink a witness: crop to a box around the point and its two rays (smallest margin that
/// keeps the property), then greedily remove voxels (largest distance from p first; of p's
/// object only the 6-component of p is kept, of every other object its largest 6-component)
/// while `holds` stays true. The result's grid is the bounding box of
/// the object grown by one empty voxel; its origin keeps world coordinates (the camera is
/// unchanged). \pre holds(w, camera, options).
Witness shrink(const Witness& w, const Camera& camera, const ShrinkOptions& options,
               ShrinkReport* report = nullptr);

/// The scene restricted to the box [lo, hi] (grid coordinates of `scene`), padded by one
/// empty voxel; world coordinates are kept (origin moved). When `keep` is given (old
/// coordinates), `normalize(…, keep)` is applied.
Scene crop(const Scene& scene, Coord lo, Coord hi, std::optional<Coord> keep = std::nullopt);

/// Keep of the object holding `keep` only the 6-component of `keep`, of every other object
/// its largest 6-component (ties: first in linear order); objects left empty are dropped.
/// Ids are kept.
Scene normalize(const Scene& scene, Coord keep);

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
