// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// \file Cameras (DESIGN.md, Camera). World space unless a name says `_is` (index space).

#include <string>

#include "vox/core/grid.hpp"

namespace vox {

/// Orthographic: unit viewing direction d (from the viewer into the scene); every projection
/// ray is r̃ = −d. Perspective: centre of projection c, look-at point, up vector and vertical
/// field of view (degrees); r̃_p = (c − p)/|c − p|.
/// Image plane basis (right, up, forward = viewing direction at the image centre): right =
/// normalize(forward × up_hint), up = right × forward. u = right·p, v = up·p and depth =
/// forward·(p − c) (perspective: u, v are divided by depth and scaled so that the field of
/// view spans [−1, 1] vertically; orthographic: u, v in world units). Immutable after
/// construction; thread-safe.
class Camera {
 public:
  enum class Kind { Orthographic, Perspective };

  /// up_hint zero: chosen automatically (world z, or y when the view is within 1e-6 rad of
  /// ±z). \throws InvalidInput for a zero or non-finite direction, a non-finite up_hint or
  /// one parallel to the direction.
  static Camera orthographic(const Vec3& direction, const Vec3& up_hint = Vec3::Zero());
  /// \throws InvalidInput for non-finite input, look_at == centre, fov outside (0, 180), an
  /// up_hint parallel to the view. up_hint zero: chosen automatically (world z, or y when the
  /// view is along z).
  static Camera perspective(const Vec3& centre, const Vec3& look_at,
                            const Vec3& up_hint = Vec3::Zero(), double fov_deg = 40.0);

  Kind kind() const { return m_kind; }
  bool is_perspective() const { return m_kind == Kind::Perspective; }
  /// Orthographic viewing direction d; perspective: unit vector from c to look_at.
  const Vec3& forward() const { return m_forward; }
  const Vec3& right() const { return m_right; }
  const Vec3& up() const { return m_up; }
  const Vec3& centre() const { return m_centre; }  ///< perspective only
  const Vec3& look_at() const { return m_look_at; }
  double fov_deg() const { return m_fov_deg; }

  /// Unit projection ray r̃_p from p toward the viewer (world space). Perspective:
  /// \pre p_ws != centre() (not checked: hot path; the result would be NaN).
  Vec3 to_viewer(const Vec3& p_ws) const;
  /// Continuous projection (u, v, depth) of a world point; depth grows away from the viewer.
  /// Orthographic: (right·p, up·p, forward·p). Perspective: depth = forward·(p − c),
  /// (u, v) = focal·(right·(p − c), up·(p − c))/depth with focal = 1/tan(fov/2), so the
  /// look-at projects to (0, 0, |look_at − c|); \pre depth > 0 (u, v meaningless otherwise).
  Vec3 project(const Vec3& p_ws) const;
  /// N_p · r̃_p > 0 (the paper's cos δ > 0).
  bool is_front_facing(const Vec3& p_ws, const Vec3& normal) const {
    return normal.dot(to_viewer(p_ws)) > 0.0;
  }
  /// Same kind and same construction arguments (hence same basis).
  bool operator==(const Camera&) const = default;

 private:
  Kind m_kind = Kind::Orthographic;
  Vec3 m_forward = Vec3(0, 0, -1), m_right = Vec3(1, 0, 0), m_up = Vec3(0, 1, 0);
  Vec3 m_centre = Vec3::Zero(), m_look_at = Vec3::Zero();
  double m_fov_deg = 40.0;
  double m_focal = 1.0;
  Vec3 m_direction_arg = Vec3(0, 0, -1), m_up_arg = Vec3::Zero();  // as given (to_string)
  friend std::string to_string(const Camera& camera);
};

/// Text form of a camera: "ortho:DX,DY,DZ" (",UX,UY,UZ" appended for a non-zero up hint) or
/// "persp:EX,EY,EZ,LX,LY,LZ,UX,UY,UZ,FOV" (centre, look-at, up hint, field of view), the values
/// given at construction in shortest round-trip decimal digits: parse_camera(to_string(c)) == c.
/// E.g. "ortho:0,0,-1", "persp:0.5,0.5,3,0.5,0.5,0.5,0,1,0,40".
std::string to_string(const Camera& camera);

/// Parse to_string's form. "persp:" also takes 3, 6 or 9 numbers: the look-at defaults to
/// `default_look_at`, the up hint to automatic, the field of view to 40. Spaces around the
/// numbers are allowed. \throws InvalidInput "camera 'TEXT': what", e.g. "camera 'ortho:1,2':
/// expected 3 or 6 comma-separated numbers".
Camera parse_camera(const std::string& text, const Vec3& default_look_at = Vec3::Zero());

}  // namespace vox
