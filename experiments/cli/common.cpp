// SPDX-License-Identifier: GPL-3.0-or-later
#include "common.hpp"

#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>

namespace vox::cli {

void SceneArgs::add_to(CLI::App& app, bool many) {
  if (many)
    app.add_option("scene", sources,
                   "Mesh files (OFF/OBJ/PLY/STL), one volume (.vol, .binvox, .nrrd, .vti, "
                   ".raw), or a built-in scene (paper:two-spheres, paper:two-cuboids)")
        ->required();
  else
    app.add_option("scene", sources,
                   "A mesh file (OFF/OBJ/PLY/STL), a volume (.vol, .binvox, .nrrd, .vti, "
                   ".raw), or a built-in scene (paper:two-spheres, paper:two-cuboids)")
        ->required()
        ->expected(1);
  app.add_option("--res", resolution, "Voxels along the longest axis (meshes: default 64)")
      ->check(int_range(1, kMaxResolution));
  app.add_option("--voxel-size", voxel_size, "Voxel size h in world units (overrides --res)")
      ->check(positive_number());
  app.add_option("--components", components,
                 "6-component policy: keep-all (default), keep-largest, fail")
      ->check(CLI::IsMember({"keep-all", "keep-largest", "fail"}));
  app.add_flag("--allow-open", allow_open,
               "Voxelize an open or non-manifold mesh anyway (by the winding number of the "
               "crossings; the report says so)");
  app.add_flag("--allow-self-intersections", allow_self_intersections,
               "Voxelize a self-intersecting mesh anyway (winding number != 0 is inside)");
  app.add_option("--border", border, "Surface definition: 6 (the paper's S) or 26")
      ->check(CLI::IsMember({6, 26}));
  app.add_option("--storage", storage,
                 "auto (default: the scene layer picks bit-packed storage unless a stage needs "
                 "the dense one), dense or packed: for checking one against the other")
      ->check(CLI::IsMember({"auto", "dense", "packed"}));
  app.add_flag("--stats", stats, "Print the time and peak memory of every stage");
  app.add_flag("-q,--quiet", quiet, "No progress lines on stderr (shown only on a terminal)");
}

namespace {

std::string number_text(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

/// `input` read whole as T (no trailing characters), as CLI11 converts it.
template <typename T>
bool read_whole(const std::string& input, T& value) {
  return CLI::detail::lexical_cast(input, value);
}

}  // namespace

CLI::Validator int_range(long long lo, long long hi) {
  const std::string range = std::to_string(lo) + ".." + std::to_string(hi);
  CLI::Validator v(
      [lo, hi, range](std::string& input) -> std::string {
        long long value = 0;
        if (!read_whole(input, value)) return input + " is not an integer (" + range + ")";
        if (value < lo || value > hi) return input + " is not in " + range;
        return {};
      },
      "INT in [" + std::to_string(lo) + " - " + std::to_string(hi) + "]");
  return v;
}

CLI::Validator number_range(double lo, double hi) {
  const std::string range = number_text(lo) + ".." + number_text(hi);
  return CLI::Validator(
      [lo, hi, range](std::string& input) -> std::string {
        double value = 0;
        if (!read_whole(input, value) || std::isnan(value))
          return input + " is not a number (" + range + ")";
        if (value < lo || value > hi) return input + " is not in " + range;
        return {};
      },
      "FLOAT in [" + number_text(lo) + " - " + number_text(hi) + "]");
}

CLI::Validator positive_number() {
  return CLI::Validator(
      [](std::string& input) -> std::string {
        double value = 0;
        if (!read_whole(input, value) || !std::isfinite(value))
          return input + " is not a number (a number > 0)";
        if (!(value > 0)) return input + " is not > 0";
        return {};
      },
      "POSITIVE");
}

CLI::Validator nonnegative_number() {
  return CLI::Validator(
      [](std::string& input) -> std::string {
        double value = 0;
        if (!read_whole(input, value) || !std::isfinite(value))
          return input + " is not a number (a number >= 0)";
        if (value < 0) return input + " is not >= 0";
        return {};
      },
      "NONNEGATIVE");
}

std::string lower_extension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

void check_output_path(const std::string& option, const std::string& path,
                       const std::vector<std::string>& extensions) {
  namespace fs = std::filesystem;
  auto fail = [&](const std::string& problem) {
    throw UsageError(option + " " + path + ": " + problem);
  };
  if (path.empty()) fail("empty path");
  if (!extensions.empty()) {
    const std::string ext = lower_extension(path);
    if (std::find(extensions.begin(), extensions.end(), ext) == extensions.end()) {
      std::string list;
      for (const auto& e : extensions) list += (list.empty() ? "" : ", ") + e;
      fail((ext.empty() ? std::string("no extension") : "unsupported extension " + ext) +
           " (expected " + list + ")");
    }
  }
  std::error_code ec;
  if (fs::is_directory(path, ec)) fail("is a folder");
  fs::path dir = fs::path(path).parent_path();
  if (dir.empty()) dir = ".";
  if (!fs::exists(dir, ec)) fail("folder " + dir.string() + " does not exist");
  if (!fs::is_directory(dir, ec)) fail(dir.string() + " is not a folder");
  if (::access(dir.c_str(), W_OK) != 0) fail("folder " + dir.string() + " is not writable");
  // access() says yes to root everywhere (/proc, a read-only mount): create and remove a file.
  std::string probe = (dir / ".vox-probe-XXXXXX").string();
  const int fd = ::mkstemp(probe.data());
  if (fd < 0) fail("folder " + dir.string() + " is not writable");
  ::close(fd);
  ::unlink(probe.c_str());
}

LoadOptions SceneArgs::options() const {
  LoadOptions o;
  o.resolution = resolution;
  o.voxel_size = voxel_size;
  o.components = parse_component_policy(components);
  o.mesh.allow_open = allow_open;
  o.mesh.allow_self_intersections = allow_self_intersections;
  o.border = parse_border(std::to_string(border));
  o.storage = parse_storage(storage);
  return o;
}

namespace {

std::string ls_sources(const SceneArgs& args) {
  std::string s;
  for (const auto& src : args.sources) s.append(s.empty() ? "" : ", ").append(src);
  return s;
}

}  // namespace

LoadedScene load_scene(const SceneArgs& args, bool print_notes) {
  // "paper:foo" is a misspelt built-in scene, not a mesh file without an extension.
  for (const auto& src : args.sources)
    if (src.rfind("paper:", 0) == 0 && !is_builtin_scene(src) && !std::filesystem::exists(src)) {
      std::string known;
      for (const auto& n : builtin_scene_names()) known.append(known.empty() ? "" : ", ").append(n);
      throw UsageError(src + ": no such built-in scene (" + known + ")");
    }
  LoadedScene ls = [&] {
    try {
      return vox::load_scene(args.sources, args.options());
    } catch (const InvalidInput& e) {
      // The grid fitter's refusals ("fit_grid: 92023 voxels along axis 0 (more than 65536):
      // ...") come from --res / --voxel-size: name the option instead of the function.
      const std::string m = e.what();
      const std::string prefix = "fit_grid: ";
      if (m.rfind(prefix, 0) != 0 ||
          m.find("lower the resolution or raise the voxel size") == std::string::npos)
        throw;  // not a size refusal (empty bounds, ...): as it is
      std::string option;
      if (args.voxel_size > 0) {
        char buf[48];
        std::snprintf(buf, sizeof buf, "--voxel-size %g", args.voxel_size);
        option = buf;
      } else if (args.resolution > 0) {
        option = "--res " + std::to_string(args.resolution);
      } else {
        throw;
      }
      throw UsageError(option + ": " + ls_sources(args) + ": " + m.substr(prefix.size()));
    }
  }();
  if (print_notes)
    for (const auto& n : ls.notes()) std::fprintf(args.notes, "note: %s\n", n.c_str());
  return ls;
}

void print_stats(const SceneArgs& args, const LoadedScene& ls) {
  if (!args.stats) return;
  double total = 0;
  for (const auto& s : ls.stats()) {
    std::fprintf(args.notes, "stats: %-12s %8.3f s   peak RSS %8.1f MiB\n", s.stage.c_str(),
                 s.seconds, s.peak_rss_mib);
    total += s.seconds;
  }
  std::fprintf(args.notes, "stats: %-12s %8.3f s   peak RSS %8.1f MiB (%s storage)\n", "total",
               total, peak_rss_mib(), to_string(ls.storage()));
}

}  // namespace vox::cli
