// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// \file A labelled voxel scene: objects O_1..O_K with distinct ids on one grid, and the
/// per-voxel classification empty / surface / inside (DESIGN.md, Definitions).

#include <cstdint>
#include <string>
#include <vector>

#include "vox/core/grid.hpp"

namespace vox {

/// Per-voxel class after surface extraction.
enum class Label : std::uint8_t { Empty = 0, Surface = 1, Inside = 2 };

struct ObjectInfo {
  ObjectId id = 0;
  std::string name;  ///< e.g. the mesh file and component number
  std::size_t voxels = 0;
};

/// Objects on a grid. Invariant: ids[v] ∈ {0} ∪ {objects[n].id}; ids are distinct.
struct Scene {
  IdGrid ids;
  std::vector<ObjectInfo> objects;

  const GridSpec& spec() const { return ids.spec(); }
  /// Recount ObjectInfo::voxels from the grid (adds ObjectInfo entries for unknown ids).
  void recount();
};

/// Which points of an object count as its surface S.
enum class Border : int {
  Six = 6,        ///< border6: points of O 6-adjacent to Z^3 − O (the paper's S)
  TwentySix = 26  ///< border26: points of O 26-adjacent to Z^3 − O
};
/// "6", "26" (config files and command lines).
const char* to_string(Border border);
/// Inverse of to_string. \throws InvalidInput naming the valid values.
Border parse_border(const std::string& text);

/// Scene ids plus labels. Z^3 − O is taken per object: a voxel of object A next to a voxel of
/// object B is on A's surface (B is not A), so every object has its own closed surface.
struct ClassifiedScene {
  Scene scene;
  Grid3<Label> labels;
  Border border = Border::Six;
  const GridSpec& spec() const { return scene.spec(); }
};

}  // namespace vox
