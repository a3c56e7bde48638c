// SPDX-License-Identifier: GPL-3.0-or-later
#include "common.hpp"

#include <algorithm>
#include <filesystem>

#include "vox/io/volume.hpp"
#include "vox/mesh/mesh.hpp"
#include "vox/mesh/primitive.hpp"

namespace vox::cli {

namespace fs = std::filesystem;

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
      ->check(CLI::Range(1, 1 << 15));
  app.add_option("--voxel-size", voxel_size, "Voxel size h in world units (overrides --res)")
      ->check(CLI::PositiveNumber);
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
}

ComponentPolicy parse_components(const std::string& s) {
  if (s == "keep-all") return ComponentPolicy::KeepAll;
  if (s == "keep-largest") return ComponentPolicy::KeepLargest;
  if (s == "fail") return ComponentPolicy::Fail;
  throw InvalidInput("unknown component policy '" + s + "'");
}

bool is_builtin_scene(const std::string& name) {
  return name == "paper:two-spheres" || name == "paper:two-cuboids";
}

std::vector<SceneInput> builtin_scene(const std::string& name, int* default_resolution) {
  std::vector<Primitive> prims;
  if (name == "paper:two-spheres") {
    prims = paper_two_spheres();
    if (default_resolution) *default_resolution = 75;
  } else if (name == "paper:two-cuboids") {
    prims = paper_two_cuboids();
    if (default_resolution) *default_resolution = 50;
  } else {
    throw InvalidInput("unknown built-in scene '" + name + "'");
  }
  std::vector<SceneInput> in;
  for (auto& p : prims) in.push_back({p.name.empty() ? p.describe() : p.name, p});
  return in;
}

namespace {

std::string lower_ext(const fs::path& p) {
  std::string e = p.extension().string();
  std::transform(e.begin(), e.end(), e.begin(), [](unsigned char c) { return std::tolower(c); });
  return e;
}

bool is_mesh_ext(const std::string& e) {
  return e == ".off" || e == ".obj" || e == ".ply" || e == ".stl";
}

}  // namespace

bool is_volume_source(const std::string& src) {
  if (is_builtin_scene(src) || is_mesh_ext(lower_ext(src))) return false;
  return detect_volume_format(src).has_value();
}

LoadedScene load_scene(const SceneArgs& args) {
  LoadedScene out;
  const Border border = args.border == 26 ? Border::TwentySix : Border::Six;
  if (args.sources.size() == 1 && is_volume_source(args.sources[0])) {
    if (args.resolution || args.voxel_size > 0)
      out.notes.push_back("--res/--voxel-size ignored for a volume file");
    Volume vol = read_volume(args.sources[0]);
    for (const auto& n : vol.notes) out.notes.push_back(args.sources[0] + ": " + n);
    Scene s = std::move(vol.scene);
    if (s.objects.empty()) throw InvalidInput(args.sources[0] + ": the volume has no object voxel");
    out.description = args.sources[0];
    out.geometry.solid_of.assign(65536, -1);
    out.scene = classify(std::move(s), border);
    return out;
  }
  std::vector<SceneInput> inputs;
  int default_res = 64;
  for (const auto& src : args.sources) {
    if (is_builtin_scene(src)) {
      auto b = builtin_scene(src, &default_res);
      inputs.insert(inputs.end(), b.begin(), b.end());
      continue;
    }
    if (is_volume_source(src))
      throw InvalidInput(src + ": a volume file cannot be combined with other scene sources");
    TriangleMesh mesh = read_mesh(src);
    const MeshReport rep = validate(mesh);
    if (rep.degenerate_faces)
      out.notes.push_back(src + ": " + std::to_string(rep.degenerate_faces) +
                          " degenerate faces (they cross no column and are ignored)");
    const bool open =
        !rep.is_closed() || !rep.is_manifold() || !rep.is_oriented() || rep.duplicate_faces;
    if (open && !args.allow_open)
      throw InvalidInput(src + ": " + rep.defects() +
                         " (refused: pass --allow-open to voxelize it by winding number anyway)");
    if (open)
      out.notes.push_back(src + ": " + rep.defects() +
                          "; voxelized anyway (--allow-open): inside = non-zero winding number "
                          "of the column crossings, unreliable near the defects");
    if (rep.self_intersections && !args.allow_self_intersections)
      throw InvalidInput(src + ": " + std::to_string(rep.self_intersections) +
                         " self-intersecting face pairs (refused: pass "
                         "--allow-self-intersections to voxelize by winding number anyway)");
    if (rep.self_intersections)
      out.notes.push_back(src +
                          ": self-intersecting; voxelized anyway "
                          "(--allow-self-intersections): inside = non-zero winding number");
    inputs.push_back({src, std::move(mesh)});
  }
  FitOptions fit;
  fit.resolution = args.resolution ? args.resolution : default_res;
  fit.voxel_size = args.voxel_size;
  const GridSpec spec = fit_grid(bounds(inputs), fit);
  SceneOptions so;
  so.components = parse_components(args.components);
  Scene scene = voxelize_scene(inputs, spec, so, &out.report);
  out.geometry = SceneGeometry::from(inputs, out.report);
  out.description.clear();
  for (const auto& s : args.sources) out.description += (out.description.empty() ? "" : " ") + s;
  out.scene = classify(std::move(scene), border);
  return out;
}

}  // namespace vox::cli
