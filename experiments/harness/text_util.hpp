// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// \file Timing shared by the harness and the `vox` program (JSON goes through nlohmann::json).

#include <string>

#include "vox/core/stopwatch.hpp"

namespace vox::cli {

using vox::Stopwatch;

}  // namespace vox::cli
