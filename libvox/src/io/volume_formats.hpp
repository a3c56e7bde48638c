// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// \file Private: one parser and one formatter per volume format, all on a plain value grid.

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "detail/reporter.hpp"
#include "vox/io/volume.hpp"

namespace vox::detail {

/// The voxel values of a volume file (x-fastest), before they become a Scene.
struct VoxelValues {
  GridSpec spec;
  std::vector<std::uint16_t> values;  ///< object ids, or classes (labels == Class)
  VolumeLabels labels = VolumeLabels::ObjectId;
  std::optional<std::vector<std::uint8_t>> classes;  ///< a second channel of classes (.vti)
  std::vector<std::string> notes;
};

VoxelValues parse_vol(std::string_view bytes, const Reporter& fail);
VoxelValues parse_binvox(std::string_view bytes, const Reporter& fail);
VoxelValues parse_nrrd(std::string_view bytes, const Reporter& fail);
VoxelValues parse_vti(std::string_view bytes, const Reporter& fail);
VoxelValues parse_raw(std::string_view data, std::string_view sidecar, const Reporter& fail);

std::string format_vol(const VoxelValues& v, bool compress, const Reporter& fail);
std::string format_binvox(const VoxelValues& v, std::vector<std::string>& notes,
                          const Reporter& fail);
std::string format_nrrd(const VoxelValues& v, bool compress, const Reporter& fail);
std::string format_vti(const VoxelValues& v, bool compress, const Reporter& fail);
/// Data bytes; `sidecar` receives the JSON header.
std::string format_raw(const VoxelValues& v, std::string& sidecar, const Reporter& fail);

/// "object-id" / "class".
const char* labels_name(VolumeLabels l);
bool parse_labels_name(std::string_view s, VolumeLabels& l);

/// Largest value in v.values.
std::uint16_t max_value(const VoxelValues& v);

}  // namespace vox::detail
