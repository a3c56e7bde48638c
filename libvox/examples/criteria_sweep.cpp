// SPDX-License-Identifier: GPL-3.0-or-later
// Example (b): a sweep over visibility criteria and ray models on one loaded scene. The scene,
// its normals, the visibility structure and the exact reference are built once; each row is
// one scene.visibility() call.
//   criteria_sweep [SOURCE]      (default paper:two-cuboids, the paper's Fig. 7 scene)

#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include "vox/metrics/metrics.hpp"
#include "vox/scene/load.hpp"
#include "vox/scene/reference.hpp"

int main(int argc, char** argv) try {
  const std::string source = argc > 1 ? argv[1] : "paper:two-cuboids";
  const vox::LoadedScene scene = vox::load_scene({source});

  // Normals from the source solids when there are any, else the tw estimator.
  bool solids = true;
  for (const vox::ObjectInfo& o : scene.objects()) solids &= scene.geometry().has_solid(o.id);
  const std::vector<vox::Vec3> normals =
      scene.normals(vox::NormalSpec::parse(solids ? "true" : "tw"));

  // An oblique orthographic view (Fig. 7's): rays are not axis-aligned, so 6- and 26-rays differ.
  const vox::Camera camera = vox::Camera::orthographic(vox::Vec3(0.3, 0.2, -1), vox::Vec3(0, 1, 0));
  const vox::ExactReference reference(
      scene, solids ? vox::ReferenceKind::Mesh : vox::ReferenceKind::Cubes);
  const std::vector<std::uint8_t> exact = reference.visible(camera);
  std::size_t exact_visible = 0;
  for (std::uint8_t e : exact) exact_visible += e;
  std::printf("scene %s: %zu surface points, %zu exactly visible (%s reference)\n",
              scene.description().c_str(), scene.points().size(), exact_visible,
              vox::to_string(reference.kind()));

  std::printf("%-10s %-5s %8s %9s %9s %5s %5s\n", "criterion", "rays", "visible", "occ_surf",
              "occ_insd", "fp", "fn");
  for (const char* criterion : {"strict", "tangent", "halfspace", "skip:1", "skip:2"}) {
    for (const char* rays : {"6", "26"}) {
      vox::VisibilityOptions options;
      options.criterion = vox::Criterion::parse(criterion);
      options.rays = vox::parse_ray_options(rays);
      const auto visibility = scene.visibility(normals, camera, options);
      std::size_t count[4] = {0, 0, 0, 0};  // per vox::PointState
      for (const vox::PointVisibility& v : visibility) ++count[static_cast<int>(v.state)];
      const vox::Confusion c = vox::confusion(scene.points(), visibility, exact).total;
      std::printf("%-10s %-5s %8zu %9zu %9zu %5zu %5zu\n", options.criterion.name().c_str(),
                  vox::to_string(options.rays).c_str(),
                  count[static_cast<int>(vox::PointState::Visible)],
                  count[static_cast<int>(vox::PointState::OccludedSurface)],
                  count[static_cast<int>(vox::PointState::OccludedInside)], c.fp, c.fn);
    }
  }
  return 0;
} catch (const std::exception& e) {
  std::fprintf(stderr, "criteria_sweep: %s\n", e.what());
  return 1;
}
