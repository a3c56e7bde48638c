// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// \file Atomic file writes: every file libvox writes goes through here, so a failed run
/// never leaves a half-written file under the final name.

#include <filesystem>
#include <string_view>

namespace vox {

/// Write `bytes` to `path` atomically: a temporary file `<path>.tmp-XXXXXX` in the same folder
/// (mode as a plain create would give), fsync, then rename over `path`. On any failure the
/// temporary file is removed and IoError names the path and the reason.
void write_file_atomic(const std::filesystem::path& path, std::string_view bytes);

}  // namespace vox
