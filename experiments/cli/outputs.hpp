// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// \file Output files of the `vox` verbs, checked before any work: the volume writer dispatch
/// shared by `voxelize` and `convert` (format by extension, `--compress` only where the format
/// has a compressed form), `--json FILE|-`, and the exact reference a scene source allows.

#include <optional>
#include <string>
#include <vector>

#include "common.hpp"
#include "vox/io/volume.hpp"

namespace vox::cli {

/// The volume format `path` is written in: `format` (a to_string(VolumeFormat) name) when not
/// empty, else by the extension (one of volume_extensions()). Checks the path with
/// check_output_path (any extension when `format` is given) and refuses `compress` for a format
/// without a compressed form. \throws UsageError naming `option` (or "--compress").
VolumeFormat check_volume_output(const std::string& option, const std::string& path,
                                 const std::string& format, bool compress);

/// Write the scene's volume: object ids (`labels` ObjectId) or classes; .vti always adds the
/// class array. A .vol of object ids from packed storage is streamed from the bit boxes (no
/// dense id grid); everything else goes through write_volume on the dense form. Returns the
/// writer's notes.
std::vector<std::string> write_scene_volume(const std::string& path, const LoadedScene& ls,
                                            VolumeFormat format, VolumeLabels labels,
                                            bool compress);

/// `--json FILE|-`: "-" is stdout; a file must end in .json (check_output_path). Empty: no JSON.
void check_json_output(const std::string& option, const std::string& path);
/// Write `text` (one JSON document and a newline) to the file, or to stdout for "-".
void write_json_output(const std::string& path, const std::string& text);

/// The exact reference for `sources`: `given` ("mesh" or "cubes") when not empty, else "cubes"
/// for a volume file (it has no mesh) and "mesh" otherwise. An explicit "mesh" on a volume
/// \throws UsageError naming `option`.
std::string resolve_reference(const std::string& option, const std::string& given,
                              const std::vector<std::string>& sources);

}  // namespace vox::cli
