// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// \file Volume files. DGtal `.vol` (Version 2 raw, Version 3 zlib-compressed): one byte per
/// voxel, x fastest; libvox stores object ids (0 empty, 1..255) and records the meaning in a
/// `Vox-Labels: object-id` header line (DGtal's reader ignores extra header fields), plus
/// the grid origin and voxel size so that world coordinates survive a round trip.

#include <filesystem>

#include "vox/core/scene.hpp"

namespace vox {

struct VolWriteOptions {
  bool compress = false;  ///< Version 3 (zlib) instead of Version 2 (raw)
};

/// Write a scene's object ids (ids must be ≤ 255) atomically. \throws IoError, InvalidInput.
void write_vol(const std::filesystem::path& path, const Scene& scene,
               const VolWriteOptions& options = {});

/// Read a `.vol` (Version 2 or 3). Every non-zero value becomes an object id. Truncated,
/// malformed or inconsistent files throw IoError naming the file and the defect; the reader
/// never reads past the data it was given.
Scene read_vol(const std::filesystem::path& path);

}  // namespace vox
