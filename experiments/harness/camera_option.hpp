// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// \file The command-line form of a camera, `vox visible --ortho V` / `--persp V`: the text the
/// front ends print, record in result files (conjecture cases, witnesses, PLY comments) and
/// read back. Built on the library's text form (vox::to_string(Camera), vox::parse_camera):
/// "--ortho V" is the library's "ortho:V", "--persp V" its "persp:V".

#include <string>

#include "vox/camera/camera.hpp"
#include "vox/core/error.hpp"

namespace vox {

/// "--ortho DX,DY,DZ[,UX,UY,UZ]" or "--persp EX,EY,EZ,LX,LY,LZ,UX,UY,UZ,FOV": the option that
/// recreates `camera` (shortest round-trip digits; parse_camera_option gives an equal Camera).
inline std::string camera_option(const Camera& camera) {
  std::string text = to_string(camera);  // "ortho:..." / "persp:..."
  text[text.find(':')] = ' ';
  return std::string("--").append(text);
}

/// The camera of `option` ("--ortho" or "--persp") with `value`, e.g. ("--persp", "1,2,30");
/// a short --persp looks at `default_look_at`. \throws InvalidInput as vox::parse_camera, or
/// for another option.
inline Camera parse_camera_option(const std::string& option, const std::string& value,
                                  const Vec3& default_look_at = Vec3::Zero()) {
  if (option != "--ortho" && option != "--persp")
    throw InvalidInput("unknown camera option '" + option + "' (expected --ortho or --persp)");
  return parse_camera(option.substr(2).append(":").append(value), default_look_at);
}

}  // namespace vox
