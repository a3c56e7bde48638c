// SPDX-License-Identifier: GPL-3.0-or-later
// Example (c): is a mesh fit to voxelize, and is its discrete surface a surface in the sense
// of discrete topology? The mesh report (closed, manifold, oriented, self-intersections), then
// every named topology check of every object of the voxelized scene.
//   mesh_topology [SOURCE...]      (default paper:two-cuboids; meshes at 64 voxels)

#include <cstdio>
#include <string>
#include <vector>

#include "vox/mesh/mesh.hpp"
#include "vox/scene/load.hpp"

int main(int argc, char** argv) try {
  std::vector<std::string> sources(argv + 1, argv + argc);
  if (sources.empty()) sources = {"paper:two-cuboids"};

  // The mesh module on its own: read (strict parser) and validate (exact topology, CGAL
  // self-intersection test). load_scene below applies the same validation and refuses a mesh
  // with a defect unless LoadOptions::mesh allows it.
  for (const std::string& s : sources) {
    if (!vox::mesh_format_from_extension(s)) continue;  // a built-in scene or a volume
    const vox::MeshReport r = vox::validate(vox::read_mesh(s));
    std::printf("mesh %s: %zu vertices, %zu faces, %zu components, volume %.6g: %s\n", s.c_str(),
                r.vertices, r.faces, r.components, r.signed_volume, r.defects().c_str());
  }

  const vox::LoadedScene scene = vox::load_scene(sources);
  for (const std::string& note : scene.notes()) std::printf("note: %s\n", note.c_str());

  // check() runs every check of vox/surface/surface.hpp (check_object) on one object:
  // connectivity of O, S against I, separation, Morgenthaler-Rosenfeld, simple points, ...
  int failed_objects = 0;
  for (const vox::ObjectInfo& o : scene.objects()) {
    const std::vector<vox::CheckResult> checks = scene.check(o.id);
    std::size_t passed = 0;
    std::printf("object %d (%s, %zu voxels)\n", int(o.id), o.name.c_str(), o.voxels);
    for (const vox::CheckResult& c : checks) {
      passed += c.pass;
      std::printf("  %-26s %-4s %s\n", c.name.c_str(), c.pass ? "pass" : "FAIL", c.detail.c_str());
    }
    std::printf("object %d: %zu of %zu checks pass\n", int(o.id), passed, checks.size());
    failed_objects += passed != checks.size();
  }
  std::printf("%d of %zu objects fail a check\n", failed_objects, scene.objects().size());
  return 0;  // a failed check is a finding, not an error
} catch (const std::exception& e) {
  std::fprintf(stderr, "mesh_topology: %s\n", e.what());
  return 1;
}
