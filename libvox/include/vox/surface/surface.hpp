// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// \file Surface extraction (S, I) and the named surface-topology checks of DESIGN.md.
/// Index space throughout. Z^3 − O is taken per object (another object's voxel is outside O).

#include <array>
#include <cstddef>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "vox/core/packed.hpp"
#include "vox/core/scene.hpp"

namespace vox {

/// How classify computes the labels (the same labels either way).
struct ClassifyOptions {
  /// false (default): parallel over slices (TBB); interior voxels read their neighbours at
  /// precomputed offsets, without bounds checks. true: the plain serial loop (the implementation
  /// the default replaced), kept as the reference that tests compare classify and classify_packed
  /// against.
  bool reference = false;
};

/// Classify every voxel of every object: Surface if (border6) 6-adjacent / (border26)
/// 26-adjacent to a voxel not in the same object (out-of-grid counts as empty), else Inside.
/// Linear in the voxels. \throws InvalidInput for a border other than 6/26.
ClassifiedScene classify(Scene scene, Border border = Border::Six,
                         const ClassifyOptions& options = {});

/// classify for a packed scene: the same labels (label(v) = classify(to_scene(scene)).labels[v])
/// in 2 bits per voxel. Word-parallel: a row's inside bits are the AND of the x-eroded rows of
/// its 6- (4 rows) or 26-neighbourhood (9 rows) within the object's box; 64 voxels per step.
/// Cost O(Σ box voxels / 64); memory: the LabelGrid2 (spec.size() / 4 bytes).
/// Parallel (TBB over the slices of each object's box), deterministic.
/// \throws InvalidInput for a border other than 6/26 or an object box outside the grid.
LabelGrid2 classify_packed(const PackedScene& scene, Border border = Border::Six);

/// The surface points of a classified scene in linear (x-fastest) order, with their objects.
/// This order is the order of every per-point array (normals, visibility results, PLY rows).
struct SurfacePoints {
  std::vector<Coord> points;
  std::vector<ObjectId> objects;
  std::size_t size() const { return points.size(); }
};
SurfacePoints surface_points(const ClassifiedScene& scene);

/// The surface points of a packed scene (labels from classify_packed), in linear order with
/// their objects: equal to surface_points of the dense classification. Parallel over slices.
/// Memory: 14 bytes per point (Coord + ObjectId). \throws InvalidInput if the label grid does
/// not match the scene grid or a surface voxel belongs to no object.
SurfacePoints surface_points(const PackedScene& scene, const LabelGrid2& labels);

/// Result of one named check on one object.
struct CheckResult {
  std::string name;  ///< e.g. "s26_touches_inside", "mr(26,6)"
  bool pass = true;
  std::size_t tested = 0;       ///< points (or configurations) examined
  std::size_t failed = 0;       ///< points (or configurations) that fail
  double fraction = 1.0;        ///< fraction that pass (tested − failed) / tested; 1 if tested=0
  std::vector<Coord> examples;  ///< up to max_examples failing voxels
  std::map<std::string, std::size_t> histogram;  ///< for class-style checks (mba_class)
  std::string detail;  ///< one short line, e.g. "Z^3-S has 3 6-components"
};

struct CheckOptions {
  int max_examples = 5;
  /// Evaluate the 3×3×3 predicates directly for every point, in one thread (the plain
  /// implementation, kept as the reference that tests compare the default against). The
  /// default memoizes them per thread (direct-mapped tables keyed by the 26-bit neighbourhood
  /// of S and of O) and runs in parallel; the results are identical.
  bool reference = false;
};

/// Every named check on one object, in this order: o6_connected, s26_touches_inside,
/// s6_touches_inside, separating(6), separating(26), mr(26,6), mr(6,26), mba_class(26,6),
/// mba_class(6,26), simple(26,6), simple(6,26), well_composed(O), well_composed(I), tunnels26,
/// separating_components(6), separating_components(26), i_tunnels26.
/// Deterministic; examples are the first failures in linear order.
///
/// O = voxels with id `object`, S/I = those labelled Surface/Inside; Z^3 − O is everything else,
/// including other objects and all of Z^3 beyond the grid. Per check (tested / failed):
/// - o6_connected: |O| / voxels outside the largest 6-component; pass iff one component.
/// - s26_touches_inside, s6_touches_inside: |S| / points with no 26- (6-) neighbour in I.
/// - separating(α): |S| / points α-adjacent to a number of α-components of Z^3 − S other than
///   two; pass iff Z^3 − S has exactly two α-components and no point fails.
/// - mr(m,n): |S| / points failing is_mr_surface_point on S.
/// - mba_class(κ,λ): |S| / points whose class from (T_κ(p,S), T_λ(p,Z^3−S)) is not "surface";
///   `histogram` counts every class.
/// - simple(κ,λ): |S| / points of S not simple for X = O. Informational: pass iff all simple.
/// - well_composed(O|I): 4 windows (three 2×2 squares, one 2×2×2 cube) per min corner in
///   [lo−1, hi]^3 (bbox of O) / critical configurations; examples are window min corners.
/// - tunnels26: 26- but not 6-adjacent pairs of Z^3 − O near O / pairs that no 6-path of
///   Z^3 − O joins inside their spanned box; examples are the pair's first voxel.
/// - separating_components(α): separation per S-component, so that objects with cavities can
///   qualify (a hollow shell's S has two components, each separating, while Z^3 − S has three
///   components and separating(α) fails). The S-components are the 26-components of S: coarser
///   than 6-components, so sheets that touch along an edge or corner count as one (e.g. the six
///   faces of a box-shaped cavity's border6 meet only diagonally). A component C passes iff
///   Z^3 − C (which holds I, the empty voxels, other objects and the other S-components) has
///   exactly two α-components and every point of C is α-adjacent to both. |S| / points of S in
///   a component whose Z^3 − C has other than two α-components, or not α-adjacent to both of
///   them; pass iff no point fails. `detail`: the number of S-components, how many fail, and
///   how many of those have other than two complement components. With one S-component and
///   Z^3 − S of two components this is separating(α) exactly.
/// - i_tunnels26: tunnels26 for I instead of O: 26- but not 6-adjacent pairs (a, b) of
///   Z^3 − I (surface points, empty voxels, other objects) in the bounding box of O grown by
///   one / pairs that no 6-path of Z^3 − I joins inside their spanned box (the 26-step crosses
///   I); pass iff none (I is 26-tunnel-free); examples are the pair's first voxel.
/// Cost: linear in the bounding box of O (grown by one), per-point work in parallel (TBB);
/// separating_components adds one union-find labelling of S and one DFS over the graph of
/// S-components and components of Z^3 − S (Tarjan's low points), so many components cost no
/// more. With `reference` it floods Z^3 − C over the box once per S-component instead.
/// Throws InvalidInput if the object has no voxels or the labels do not match the ids.
std::vector<CheckResult> check_object(const ClassifiedScene& scene, ObjectId object,
                                      const CheckOptions& options = {});

/// check_object for a packed scene (labels from classify_packed with the border of interest):
/// the same results as check_object on the dense form, i.e. on classify(to_scene(scene),
/// border), every field equal (names, pass, counts, fractions, the same first examples in
/// linear order, histograms, details). Only `object`'s voxels (its BoxBits, whose box may be
/// larger than the object) and their labels are read; other objects count as Z^3 − O.
///
/// Works on the bounding box of O grown by one (B voxels, nz slices of ny rows), never on the
/// whole grid:
/// - O and S as bit planes of that box (row-aligned 64-bit words: 2 bits per box voxel, the
///   only per-voxel structure; I = O ∧ ¬S and Z^3 − S = ¬S are formed word by word). The
///   3×3×3 predicates (touches-inside, mr, mba_class, simple) take each surface point's
///   neighbourhood bits from the words of its 9 rows and go through the dense form's per-thread
///   memo tables; well_composed and the tunnel checks test 64 voxels per word step.
/// - o6_connected, separating(α) and separating_components(α) use union-find on row runs (of O;
///   of Z^3 − S for both α; of S) instead of per-voxel labels. The graph of S-components and
///   complement components of separating_components is built from adjacent runs, and each
///   surface point finds its α-neighbours' components by walking the runs of its 9 rows.
/// Memory (bytes): B / 4 (planes) + 16 · rows + 20 · runs(Z^3 − S) + 16 · runs(S) + 8 · edges,
/// before that 8 · rows + 16 · runs(O) for o6_connected (freed), plus 192 KiB of memo per thread
/// and at most 17 · max_examples coordinates per slice. Runs are about rows + 2 · |S| / (mean
/// run length of S), so a 1024^3 box needs ~270 MiB of planes plus tens of MiB of runs.
/// Time: O(B / 64 + |S| + runs); per slice in parallel (TBB) but for the union-find and the
/// component-graph DFS; deterministic (per-slice results merged in slice order).
///
/// With `reference`, builds the dense ClassifiedScene of O's bounding box (3 bytes per box
/// voxel: ids and labels) and runs the dense check_object with `reference` on it (examples
/// mapped back to scene coordinates): the plain serial implementation, for tests; not for large
/// scenes.
/// \throws InvalidInput if the label grid does not match the scene grid, the object is 0, not
/// in the scene or has no voxels, lies outside the grid, or one of its voxels is labelled empty.
std::vector<CheckResult> check_object(const PackedScene& scene, const LabelGrid2& labels,
                                      ObjectId object, const CheckOptions& options = {});

/// Topological numbers on a 3×3×3 neighbourhood given as 27 booleans, index
/// (dx+1) + 3(dy+1) + 9(dz+1); the centre entry is ignored.
/// T26(x,X) = #26-components of X ∩ N*26(x); T6(x,X) = #6-components of X ∩ N*18(x)
/// 6-adjacent to x (Bertrand). x is (26,6)-simple iff T26(x,X)=1 and T6(x,X̄)=1;
/// (6,26)-simple iff T6(x,X)=1 and T26(x,X̄)=1.
int topological_number(const std::array<bool, 27>& X, Connectivity alpha);
bool is_simple(const std::array<bool, 27>& X, Connectivity kappa);

/// Morgenthaler–Rosenfeld simple surface point test for (m,n) ∈ {(26,6),(6,26)} on the full
/// 3×3×3 cube (DESIGN.md): S_nb = S ∩ N*26(p) given as 27 booleans. True iff S ∩ N*26(p) is
/// exactly one m-component and it is m-adjacent to p; exactly two n-components A, B of
/// (Z^3 − S) ∩ N*26(p) are n-adjacent to p (others are allowed; none occur for passing points);
/// every q ∈ S m-adjacent to p is n-adjacent to both A and B. Throws InvalidInput for m = 18.
bool is_mr_surface_point(const std::array<bool, 27>& S_nb, Connectivity m);

/// Malandain–Bertrand–Ayache class name from (C, C̄) = (T_κ(x,X), T_λ(x,X̄)).
std::string mba_class_name(int C, int Cbar);

}  // namespace vox
