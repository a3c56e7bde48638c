// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// \file Shared pieces of the `vox` command-line program: scene loading from any source,
/// small output helpers.

#include <CLI/CLI.hpp>

#include <chrono>
#include <string>
#include <vector>

#include "text_util.hpp"
#include "vox/normals/normals.hpp"
#include "vox/surface/surface.hpp"
#include "vox/voxelize/voxelize.hpp"

namespace vox::cli {

/// Options every scene-taking command shares.
struct SceneArgs {
  std::vector<std::string> sources;  ///< mesh files, one volume file, or a built-in scene name
  int resolution = 0;                ///< 0: the source's default (64 for meshes)
  double voxel_size = 0.0;
  std::string components = "keep-all";
  bool allow_open = false;
  bool allow_self_intersections = false;
  int border = 6;
  void add_to(CLI::App& app, bool many);
};

struct LoadedScene {
  ClassifiedScene scene;
  SceneGeometry geometry;
  VoxelizeReport report;
  std::vector<std::string> notes;  ///< what loading did (e.g. "mesh is open; --allow-open")
  std::string description;
};

/// Built-in scenes: "paper:two-spheres" (Fig. 6, default 75^3), "paper:two-cuboids"
/// (Fig. 7, default 50^3).
bool is_builtin_scene(const std::string& name);
std::vector<SceneInput> builtin_scene(const std::string& name, int* default_resolution);

/// True if `src` is a volume file: a known volume extension, or (for other extensions that are
/// not meshes) an existing file whose first bytes are a volume magic.
bool is_volume_source(const std::string& src);

/// Load and classify. \throws vox::Error with a one-line message naming the file.
LoadedScene load_scene(const SceneArgs& args);

ComponentPolicy parse_components(const std::string& s);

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
