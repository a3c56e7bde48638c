// SPDX-License-Identifier: GPL-3.0-or-later
// Text form of Border.
#include "vox/core/error.hpp"
#include "vox/core/scene.hpp"

namespace vox {

const char* to_string(Border border) {
  return border == Border::TwentySix ? "26" : "6";
}

Border parse_border(const std::string& text) {
  if (text == "6") return Border::Six;
  if (text == "26") return Border::TwentySix;
  throw InvalidInput("unknown border '" + text + "' (expected 6 or 26)");
}

}  // namespace vox
