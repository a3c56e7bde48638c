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

  /// \throws InvalidInput for a zero or non-finite direction.
  static Camera orthographic(const Vec3& direction, const Vec3& up_hint = Vec3::Zero());
  /// \throws InvalidInput for non-finite input, look_at == centre, fov outside (0, 180).
  /// up_hint zero: chosen automatically (world z, or y when the view is along z).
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

  /// Unit projection ray r̃_p from p toward the viewer (world space).
  Vec3 to_viewer(const Vec3& p_ws) const;
  /// Continuous projection (u, v, depth) of a world point; depth grows away from the viewer.
  Vec3 project(const Vec3& p_ws) const;
  /// N_p · r̃_p > 0 (the paper's cos δ > 0).
  bool is_front_facing(const Vec3& p_ws, const Vec3& normal) const {
    return normal.dot(to_viewer(p_ws)) > 0.0;
  }
  /// The `vox visible` option that recreates this camera, e.g. "--ortho 0,0,-1" or
  /// "--persp 0.5,0.5,3,0.5,0.5,0.5,0,1,0,40" (shortest round-trip decimal digits).
  std::string option_syntax() const;
  /// Parse the value of --ortho "DX,DY,DZ" or --persp "EX,EY,EZ[,LX,LY,LZ[,UX,UY,UZ[,FOV]]]"
  /// (look-at defaults to `default_look_at`). \throws InvalidInput naming the option.
  static Camera parse_ortho(const std::string& value);
  static Camera parse_persp(const std::string& value, const Vec3& default_look_at);

 private:
  Kind m_kind = Kind::Orthographic;
  Vec3 m_forward = Vec3(0, 0, -1), m_right = Vec3(1, 0, 0), m_up = Vec3(0, 1, 0);
  Vec3 m_centre = Vec3::Zero(), m_look_at = Vec3::Zero();
  double m_fov_deg = 40.0;
  double m_focal = 1.0;
};

}  // namespace vox
