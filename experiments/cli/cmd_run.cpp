// SPDX-License-Identifier: GPL-3.0-or-later
// `vox run`: the main job. Until the experiment harness lands, it voxelizes the paper's
// two-sphere scene (Fig. 6), prints its topology report and the visibility summary of the
// paper's method for an orthographic and a perspective view.

#include <cstdio>
#include <memory>

#include "common.hpp"
#include "visible.hpp"

namespace vox::cli {

Runner add_run(CLI::App& app) {
  auto* sub = app.add_subcommand("run", "Run the main job (default: the paper's two-sphere scene)");
  auto config = std::make_shared<std::string>();
  sub->add_option("config", *config, "Experiment config (not yet supported: default job only)");
  return [=]() {
    if (!config->empty())
      throw InvalidInput(*config + ": experiment configs are not supported yet");
    SceneArgs args;
    args.sources = {"paper:two-spheres"};
    Stopwatch sw;
    LoadedScene ls = load_scene(args);
    std::printf("== paper:two-spheres (Fig. 6), %d^3, border6 ==\n", ls.scene.spec().dims[0]);
    print_topology(ls, false, 3);
    for (const char* cam : {"ortho", "persp"}) {
      ViewArgs v;
      if (std::string(cam) == "ortho") v.ortho = "0,0,-1";
      else v.persp = "0.5,0.5,3";
      v.normals = "true";
      for (const char* crit : {"halfspace", "strict", "tangent"}) {
        v.criterion = crit;
        std::printf("\n");
        print_view_summary(compute_view(ls, v));
      }
    }
    std::printf("\ndone in %.2f s\n", sw.seconds());
    return 0;
  };
}

}  // namespace vox::cli
