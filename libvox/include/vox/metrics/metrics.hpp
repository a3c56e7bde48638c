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
#include "vox/normals/normals.hpp"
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

struct MetricsOptions {
  /// τ: image radius (pixels of the frame; default frame: pixel ≈ voxel) within which a visible
  /// point's projection covers an FN point (uncovered_fn).
  double tau_image_px = 1.0;
  /// τ_depth in voxels (× h): the exact surface is "nearer" (intrusions) when nearer by more
  /// than this; a visible point "matches" a pixel's depth (gaps) within it.
  double tau_depth_voxels = 1.5;
};

/// All metrics of one cell. Definitions (p = voxel centre, (u, v, depth) = project(p),
/// "visible" = discrete state Visible, pixel of p = the frame pixel containing (u, v)):
/// - confusion: see ConfusionTable.
/// - uncovered_fn: FN points whose (u, v) lies farther than τ (tau_image_px × pixel) from the
///   (u, v) of every visible point.
/// - intrusions: visible points whose pixel is foreground and whose exact depth is smaller
///   than the point's depth − τ_depth (the exact surface there is nearer: Fig. 6 lower row).
/// - coverage: samples = centres of the foreground pixels of the coverage image (the depth
///   image itself, or a finer one over the same window, e.g. frame.refined(2)); for each, the
///   image distance in pixels of the main frame to the nearest visible point's (u, v).
///   `coverage_same_object` only lets visible points of the sample's object cover it.
/// - intrusions_other_object: the intrusions where the nearer exact surface belongs to another
///   object than the point's (the artefact of Fig. 6 lower row and Fig. 7, without the
///   sampling noise below).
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
/// (pixel centres are voxel-column centres), so `intrusions` and `gaps` measure artefacts
/// only; in oblique views steep parts of a single convex object also count. Compare criteria
/// under one view, or use the `_other_object` / `_within_tau` variants.
struct Metrics {
  MetricsOptions options;
  double pixel = 1;      ///< pixel side in (u, v) units
  double tau_depth = 0;  ///< τ_depth in depth units (tau_depth_voxels × h)
  ConfusionTable confusion;
  std::size_t visible = 0;  ///< discrete-visible points
  std::size_t exact_visible = 0;
  std::size_t uncovered_fn = 0;
  std::size_t intrusions = 0;
  std::size_t intrusions_other_object = 0;
  std::size_t foreground_pixels = 0;  ///< of the depth image
  std::size_t gaps = 0;
  std::size_t gaps_within_tau = 0;
  std::size_t outline = 0;
  DistanceStats coverage, coverage_same_object;

  /// "name value" lines, one metric each (per-object confusion as e.g. "tp.obj1 123").
  std::string to_lines() const;
  /// One JSON object, same names; non-finite numbers as null.
  std::string to_json() const;
};

/// Compute every metric. `image`: exact depth image (pixel ≈ voxel for the image metrics);
/// `coverage_image`: sampling image for coverage (nullptr: `image`), same (u, v) window.
/// Linear in points and pixels (2D buckets for nearest-neighbour queries).
/// \throws InvalidInput on size mismatches or bad tolerances.
Metrics compute_metrics(const ClassifiedScene& scene, const SurfacePoints& points,
                        const std::vector<PointVisibility>& discrete,
                        const std::vector<std::uint8_t>& exact, const DepthImage& image,
                        const Camera& camera, const MetricsOptions& options = {},
                        const DepthImage* coverage_image = nullptr);

}  // namespace vox
