// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// \file Shared pieces of the `vox` command-line program: scene loading from any source,
/// small output helpers.

#include <CLI/CLI.hpp>

#include <chrono>
#include <cstdio>
#include <string>
#include <vector>

#include "text_util.hpp"
#include "vox/scene/load.hpp"

namespace vox::cli {

/// A usage error: a bad option value, an impossible option combination or an unusable output
/// path, found before any work. `main` prints "vox: error: MESSAGE" and exits 2, as for
/// CLI11's own parse errors; every other vox::Error exits 1. The message names the option and
/// what it accepts ("--object 99: no such object (ids 1..2)").
class UsageError : public InvalidInput {
 public:
  using InvalidInput::InvalidInput;
};

/// Check an output path before any work is done: its extension (lower-cased, with the dot) is
/// one of `extensions` (empty: any), its folder exists, is a folder and is writable (a file can
/// be created in it: tried, and removed), and the path itself is not a folder.
/// \throws UsageError "OPTION PATH: PROBLEM".
void check_output_path(const std::string& option, const std::string& path,
                       const std::vector<std::string>& extensions);

/// The lower-cased extension of `path` with its dot (".vol"; "" when there is none).
std::string lower_extension(const std::string& path);

/// CLI11 checks with readable messages (CLI11's own print "Value -1 not in range 0.000000 to
/// 1797...": the largest double in full): an integer in lo..hi ("--res: 0 is not in 1..32768",
/// "--res: abc is not an integer (1..32768)"), a number in lo..hi, a number > 0, a number >= 0.
/// The help keeps CLI11's descriptions ("INT in [1 - 32768]", "POSITIVE", "NONNEGATIVE").
CLI::Validator int_range(long long lo, long long hi);
CLI::Validator number_range(double lo, double hi);
CLI::Validator positive_number();
CLI::Validator nonnegative_number();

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
  bool quiet = false;         ///< --quiet: no progress on stderr
  std::FILE* notes = stdout;  ///< notes and --stats lines go here (stderr under --json -)
  void add_to(CLI::App& app, bool many);
  LoadOptions options() const;
};

using vox::LoadedScene;

/// Load and classify through the scene layer, printing its notes ("note: ...") on
/// `args.notes` unless `print_notes` is false.
/// \throws vox::Error with a one-line message naming the file.
LoadedScene load_scene(const SceneArgs& args, bool print_notes = true);

/// With --stats: one line per stage (time, peak resident memory) and the total, on
/// `args.notes` (stdout; stderr under --json -).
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
Runner add_mesh(CLI::App& app);     // cmd_mesh.cpp

}  // namespace vox::cli
