// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// \file One cell's computation: normals, visibility, the exact reference and its metrics,
/// the ray-pair files and the cell's images, as one cells.csv row.

#include <filesystem>
#include <string>
#include <vector>

#include "config.hpp"
#include "scene_state.hpp"

namespace vox::harness {

/// What every cell of a run shares.
struct CellContext {
  const Config& cfg;
  const std::vector<std::string>& header;  ///< header_of(cfg)
  const std::filesystem::path& out;        ///< the sweep folder (images/, ray_pairs/)
};

/// Compute `cell` on `state` (its scene_key's state) and return its row (columns of
/// ctx.header). Writes the cell's images and ray-pair files under ctx.out.
std::vector<std::string> run_cell(const CellContext& ctx, SceneState& state, const Cell& cell);

}  // namespace vox::harness
