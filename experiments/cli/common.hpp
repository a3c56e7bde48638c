// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// \file Shared pieces of the `vox` command-line program: scene loading from any source,
/// small output helpers.

#include <CLI/CLI.hpp>

#include <chrono>
#include <string>
#include <vector>

#include "text_util.hpp"
#include "vox/scene/load.hpp"

namespace vox::cli {

/// Options every scene-taking command shares (the scene layer's LoadOptions on the command line).
struct SceneArgs {
  std::vector<std::string> sources;  ///< mesh files, one volume file, or a built-in scene name
  int resolution = 0;                ///< 0: the source's default (64 for meshes)
  double voxel_size = 0.0;
  std::string components = "keep-all";
  bool allow_open = false;
  bool allow_self_intersections = false;
  int border = 6;
  std::string storage = "auto";
  bool stats = false;
  void add_to(CLI::App& app, bool many);
  LoadOptions options() const;
};

using vox::LoadedScene;

/// Load and classify through the scene layer, printing its notes ("note: ...").
/// \throws vox::Error with a one-line message naming the file.
LoadedScene load_scene(const SceneArgs& args, bool print_notes = true);

/// With --stats: one line per stage (time, peak resident memory) and the total.
void print_stats(const SceneArgs& args, const LoadedScene& ls);

// Subcommands: each registers itself on the app and returns the function that runs it.
using Runner = std::function<int()>;
Runner add_voxelize(CLI::App& app);
Runner add_check(CLI::App& app);
Runner add_visible(CLI::App& app);
Runner add_run(CLI::App& app);
Runner add_merge(CLI::App& app);
Runner add_convert(CLI::App& app);  // cmd_convert.cpp
Runner add_export(CLI::App& app);   // cmd_convert.cpp

}  // namespace vox::cli
