// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// \file Metrics of a discrete visible set against an exact reference (DESIGN.md, Exact
/// references and metrics). Points are voxel centres (world space) projected with
/// Camera::project; image distances are in pixels of the depth image's frame, depths in
/// Camera::project's depth units (world), tolerances are given in voxels and converted with h.

#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "vox/camera/camera.hpp"
#include "vox/core/scene.hpp"
#include "vox/exact/exact.hpp"
#include "vox/surface/surface.hpp"
#include "vox/visibility/visibility.hpp"

namespace vox {

/// Discrete visible (state == Visible) versus exact (flag ≠ 0).
struct Confusion {
  std::size_t tp = 0, fp = 0, fn = 0, tn = 0;
  std::size_t total() const { return tp + fp + fn + tn; }
  /// tp / (tp + fp); 1 when nothing is discrete-visible (no false claim).
  double precision() const { return tp + fp ? double(tp) / double(tp + fp) : 1.0; }
  /// tp / (tp + fn); 1 when nothing is exactly visible.
  double recall() const { return tp + fn ? double(tp) / double(tp + fn) : 1.0; }
  Confusion& operator+=(const Confusion& o);
};

/// Per object (in increasing id order) and in total. \throws InvalidInput on size mismatch.
struct ConfusionTable {
  std::vector<ObjectId> objects;
  std::vector<Confusion> per_object;  ///< aligned with `objects`
  Confusion total;
};
ConfusionTable confusion(const SurfacePoints& points, const std::vector<PointVisibility>& discrete,
                         const std::vector<std::uint8_t>& exact);

/// Distribution of image-plane distances (pixels). Percentiles by nearest rank on the sorted
/// values (p-quantile = value at rank ⌈p·n⌉). +∞ when no visible point exists; all 0 when
/// there is no sample.
struct DistanceStats {
  std::size_t samples = 0;
  double median = 0, p99 = 0, max = 0;
  double beyond_0_5 = 0, beyond_0_75 = 0, beyond_1 = 0;  ///< fraction with distance > x px
};

/// √3/2: half the diagonal of a unit voxel, the farthest a point of a voxel's cube lies from
/// its centre.
inline constexpr double kHalfVoxelDiagonal = 0.86602540378443864676;

struct MetricsOptions {
  /// τ: image radius (pixels of the frame; default frame: pixel ≈ voxel) within which a visible
  /// point's projection covers an FN point (uncovered_fn).
  double tau_image_px = 1.0;
  /// τ_depth in voxels (× h): a visible point "matches" a pixel's depth (gaps) within it, and a
  /// point whose exact ray meets a surface nearer than this, without being an intrusion, is a
  /// depth_band_exceedance.
  double tau_depth_voxels = 1.5;
  /// τ_x in voxels: a cross-object intrusion's first exact hit is nearer than p by more than
  /// this, measured along the ray (the inside test below already implies ≥ min_inside).
  double tau_cross_voxels = 1.0;
  /// A cross-object intrusion's ray runs at least this long (voxels) inside the other solid.
  double min_inside_voxels = kHalfVoxelDiagonal;
  /// Radius (voxels) of the dilation of p's own solid that the way back to p must leave for a
  /// hidden-sheet intrusion.
  double sheet_band_voxels = kHalfVoxelDiagonal;
  /// Resolution (voxels) of the hidden-sheet test (see classify_intrusions): a segment whose
  /// distance to the solid exceeds the band by less than half of this may go uncounted.
  double sheet_step_voxels = 1.0 / 64;
};

/// Per-point verdict of the intrusion test (classify_intrusions).
enum class IntrusionKind : std::uint8_t {
  None,         ///< not visible, or its exact ray reaches p within τ_depth of the first hit
  CrossObject,  ///< intrusions_cross_object
  HiddenSheet,  ///< intrusions_hidden_sheet
  DepthBand,    ///< depth_band_exceedances
};

/// The intrusion test of every point (None for points that are not discrete-visible).
///
/// For a visible point p (voxel centre P, world) of object o, with own solid S = solid_of(o),
/// the exact ray through P comes from the camera: the segment from A to P, A = the centre c
/// (perspective) or P − T·d in front of solids_bounds() (orthographic, d = forward). Let H be
/// its first point on any solid (first_hit) and δ = |P − H|.
///  - CrossObject: H lies on another solid S' ≠ S, δ > τ_x (tau_cross_voxels·h) and the
///    segment [A, P] runs at least min_inside_voxels·h inside S' (inside_length): p is shown
///    through the interior of an occluder (Fig. 6 lower row, Fig. 7 left).
///  - HiddenSheet: otherwise, with H_S the first point of [A, P] on S (H itself when S is met
///    first): some point of the segment [H_S, P] lies farther than r = sheet_band_voxels·h from
///    S, i.e. the way from where the ray enters p's own solid back to p leaves the solid's
///    r-dilation (a fold or a back sheet of the own object declared visible). When at most r
///    of [H_S, P] lies outside S (inside_length), every outside piece is shorter than r with
///    an end on S's boundary, so the way stays in the band (exact shortcut). Otherwise decided by
///    branch and bound on f(x) = distance_to_solid(S, x), which is 1-Lipschitz: a piece [x0, x1]
///    of length ℓ satisfies max f ≤ (f(x0) + f(x1) + ℓ)/2, so a piece with that bound ≤ r stays
///    in the band; a sample with f > r proves the exit; other pieces are halved down to
///    sheet_step_voxels·h (then counted as staying: the test never counts a segment that stays
///    in the band, and misses only segments that leave it by less than half a step; at most
///    2^14 samples per point, also counted as staying).
///  - DepthBand: neither, but δ > τ_depth: the exact surface is clearly nearer along p's own
///    ray, yet the ray runs from it to p inside p's solid's band (or through another solid by
///    less than min_inside): the discretization band — at grazing incidence a voxel centre up
///    to √3/2·h inside the solid lies up to √3/2·h / cos θ behind the surface along the ray.
///  - None: otherwise (no hit before P, or δ ≤ τ_depth).
///
/// Why no pixel test: the former `intrusions` compared p's depth with the exact depth at the
/// centre of the pixel containing p's projection (τ_depth = 1.5 voxels). That centre is up to
/// ~0.7 px beside p's own ray, so on a face at angle θ to the view the depths differ by up to
/// ~0.7·h·tan θ plus √3/2·h / cos θ — unbounded at grazing incidence — and no fixed τ separates
/// that band from errors; a slope-aware tolerance would need the exact normal at the pixel,
/// i.e. the same exact ray. The test above casts that ray through p itself (no lateral
/// offset) and replaces the depth threshold by the two geometric conditions, so the pixel
/// test is dropped.
/// \throws InvalidInput on size mismatches, bad tolerances or a visible point whose object
/// has no solid.
/// `spec`: the grid of `points` (only its geometry is read).
std::vector<IntrusionKind> classify_intrusions(const GridSpec& spec, const SurfacePoints& points,
                                               const std::vector<PointVisibility>& discrete,
                                               const ExactSolids& solids, const Camera& camera,
                                               const MetricsOptions& options = {});
inline std::vector<IntrusionKind> classify_intrusions(const ClassifiedScene& scene,
                                                      const SurfacePoints& points,
                                                      const std::vector<PointVisibility>& discrete,
                                                      const ExactSolids& solids,
                                                      const Camera& camera,
                                                      const MetricsOptions& options = {}) {
  return classify_intrusions(scene.spec(), points, discrete, solids, camera, options);
}

/// All metrics of one cell. Definitions (p = voxel centre, (u, v, depth) = project(p),
/// "visible" = discrete state Visible, pixel of p = the frame pixel containing (u, v)):
/// - confusion: see ConfusionTable.
/// - uncovered_fn: FN points whose (u, v) lies farther than τ (tau_image_px × pixel) from the
///   (u, v) of every visible point.
/// - intrusions_cross_object, intrusions_hidden_sheet, depth_band_exceedances: the visible
///   points of each IntrusionKind (classify_intrusions, against the exact solids of the
///   cell's reference); intrusions = intrusions_cross_object + intrusions_hidden_sheet (the
///   occlusion errors; band exceedances are never intrusions).
/// - coverage: samples = centres of the foreground pixels of the coverage image (the depth
///   image itself, or a finer one over the same window, e.g. frame.refined(2)); for each, the
///   image distance in pixels of the main frame to the nearest visible point's (u, v).
///   `coverage_same_object` only lets visible points of the sample's object cover it.
/// - gaps: foreground pixels of the depth image in which no visible point lands whose depth
///   is within τ_depth of the pixel's exact depth (a point covers exactly its own pixel).
/// - gaps_within_tau: foreground pixels whose centre is farther than τ (image) from every
///   visible point whose depth is within τ_depth of the pixel's exact depth.
/// - outline: visible points whose pixel is background or outside the frame.
///
/// Sampling noise (read before comparing views): a visible voxel centre lies up to ~1 voxel
/// inside its solid, i.e. up to 1/cos θ voxels behind the surface along the view (θ = angle of
/// the normal to the view), and its pixel centre is up to 0.7 px from its projection. In an
/// axis-aligned orthographic view both effects vanish for the front-most voxel of a column
/// (pixel centres are voxel-column centres), so `gaps` measures artefacts only; in oblique
/// views steep parts of a single convex object also count. Compare criteria under one view,
/// or use the `_within_tau` variant. The intrusion counts are free of the pixel offset, and the
/// depth part of this noise lands in depth_band_exceedances.
struct Metrics {
  MetricsOptions options;
  double pixel = 1;      ///< pixel side in (u, v) units
  double tau_depth = 0;  ///< τ_depth in depth units (tau_depth_voxels × h)
  ConfusionTable confusion;
  std::size_t visible = 0;  ///< discrete-visible points
  std::size_t exact_visible = 0;
  std::size_t uncovered_fn = 0;
  std::size_t intrusions = 0;  ///< intrusions_cross_object + intrusions_hidden_sheet
  std::size_t intrusions_cross_object = 0;
  std::size_t intrusions_hidden_sheet = 0;
  std::size_t depth_band_exceedances = 0;
  std::size_t foreground_pixels = 0;  ///< of the depth image
  std::size_t gaps = 0;
  std::size_t gaps_within_tau = 0;
  std::size_t outline = 0;
  DistanceStats coverage, coverage_same_object;

  /// "name value" lines, one metric each: every metric_fields() entry, then the per-object
  /// confusion (e.g. "objects.1.tp 123").
  std::string to_lines() const;
  /// One JSON object, same names, nested at the dots; non-finite numbers as null.
  std::string to_json() const;
};

/// One metric of Metrics: its name, what it means, and its value formatted for output.
/// `name` may contain dots (JSON nesting in to_json, e.g. "coverage.median"); the CSV column
/// is the name with dots replaced by '_' (column()).
struct MetricField {
  std::string name;
  std::string description;
  bool integer = false;                       ///< a count (exact in double below 2^53)
  double (*value)(const Metrics&) = nullptr;  ///< the metric's value
  std::string column() const;
  /// The value as to_lines / to_json write it: a count in decimal, other numbers as the
  /// shortest round-trip form, non-finite as null.
  std::string format(const Metrics& m) const;
};

/// THE list of metric fields, in output order: tolerances used, counts, coverage statistics.
/// Metrics::to_lines / to_json, `vox compare --json` and the harness's cells.csv columns are
/// all built from it (per-object confusion, whose names depend on the scene's objects, is
/// added by to_lines / to_json only).
const std::vector<MetricField>& metric_fields();

/// Compute every metric. `image`: exact depth image (pixel ≈ voxel for the image metrics);
/// `solids`: the exact solids of the same reference (MeshReference or CubeSolids) for the
/// intrusion test; `coverage_image`: sampling image for coverage (nullptr: `image`), same
/// (u, v) window. Linear in points and pixels (2D buckets for nearest-neighbour queries) plus
/// one exact ray per visible point.
/// \throws InvalidInput on size mismatches or bad tolerances.
/// `spec`: the grid of `points` (only its geometry is read).
Metrics compute_metrics(const GridSpec& spec, const SurfacePoints& points,
                        const std::vector<PointVisibility>& discrete,
                        const std::vector<std::uint8_t>& exact, const DepthImage& image,
                        const ExactSolids& solids, const Camera& camera,
                        const MetricsOptions& options = {},
                        const DepthImage* coverage_image = nullptr);
inline Metrics compute_metrics(const ClassifiedScene& scene, const SurfacePoints& points,
                               const std::vector<PointVisibility>& discrete,
                               const std::vector<std::uint8_t>& exact, const DepthImage& image,
                               const ExactSolids& solids, const Camera& camera,
                               const MetricsOptions& options = {},
                               const DepthImage* coverage_image = nullptr) {
  return compute_metrics(scene.spec(), points, discrete, exact, image, solids, camera, options,
                         coverage_image);
}

}  // namespace vox
