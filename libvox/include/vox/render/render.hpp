// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// \file Images of visible sets in the style of the paper's Fig. 6 and 7: visible points
/// splatted at their continuous projection (nearest wins per pixel), coloured by object and
/// shaded by normal; the exact reference image of the same view; an error overlay.

#include <cstdint>
#include <vector>

#include "vox/camera/camera.hpp"
#include "vox/exact/exact.hpp"
#include "vox/render/image.hpp"
#include "vox/visibility/visibility.hpp"

namespace vox {

/// Colour of object `id` (a fixed palette; id 0 = background white).
Rgb object_colour(ObjectId id);

struct SplatOptions {
  /// Side of the square splat in pixels, centred at the projection; a pixel is covered when
  /// its centre lies inside. 1 = one pixel per point (shows every gap), larger closes holes.
  double splat_px = 1.0;
  Rgb background{255, 255, 255};
};

/// Render the points with state Visible (world position = voxel centre, projected by
/// Camera::project into `frame`), z-buffered on the continuous depth, colour = object colour
/// × (0.3 + 0.7·max(0, N·r̃)).
RgbImage render_visible_points(const GridSpec& spec, const SurfacePoints& points,
                               const std::vector<Vec3>& normals,
                               const std::vector<PointVisibility>& visibility, const Camera& camera,
                               const ImageFrame& frame, const SplatOptions& options = {});

/// The exact depth image, coloured by object and shaded by the normal of the depth field
/// (central differences of the depth map).
RgbImage render_depth_image(const DepthImage& image, const Camera& camera);

/// Colours of the error overlay's marks.
inline constexpr Rgb kFalsePositiveColour{220, 30, 30};  ///< decided visible, not exactly visible
inline constexpr Rgb kFalseNegativeColour{40, 70, 230};  ///< exactly visible, decided not
inline constexpr Rgb kIntrusionColour{230, 0, 230};      ///< cross-object or hidden-sheet intrusion

/// Error overlay: the exact image faded to grey, then per point a square mark of side `mark_px`
/// pixels centred at its projection (the pixels whose centre it covers, as SplatOptions; at
/// least the pixel containing the projection): false positives red, false negatives blue,
/// intrusions magenta (drawn last; `intrusion` per point, may be empty).
RgbImage render_error_overlay(const DepthImage& image, const Camera& camera, const GridSpec& spec,
                              const SurfacePoints& points,
                              const std::vector<PointVisibility>& visibility,
                              const std::vector<std::uint8_t>& exact,
                              const std::vector<std::uint8_t>& intrusion, double mark_px = 1.0);

/// The legend of render_error_overlay (for add_legend): FP, FN, intrusion, and the grey of the
/// exact image where the decision agrees or no point projects.
std::vector<LegendEntry> error_overlay_legend();

}  // namespace vox
