// SPDX-License-Identifier: GPL-3.0-or-later
// `vox voxelize` and `vox check`.

#include <cstdio>
#include <iostream>
#include <memory>
#include <sstream>

#include "common.hpp"
#include "vox/io/points.hpp"
#include "vox/io/volume.hpp"

namespace vox::cli {

namespace {

void print_scene_summary(const LoadedScene& ls) {
  const GridSpec& g = ls.spec();
  std::printf("grid %d x %d x %d, voxel size %.6g, origin (%.6g, %.6g, %.6g)\n", g.dims[0],
              g.dims[1], g.dims[2], g.h, g.origin.x(), g.origin.y(), g.origin.z());
  if (!ls.report().inputs.empty()) std::printf("%s", ls.report().summary().c_str());
  std::printf("objects %zu, surface points %zu, inside points %zu (border%d)\n",
              ls.objects().size(), ls.points().size(), ls.inside_count(),
              static_cast<int>(ls.border()));
}

std::string coord_str(Coord c) {
  return "(" + std::to_string(c.i) + "," + std::to_string(c.j) + "," + std::to_string(c.k) + ")";
}

}  // namespace

Runner add_voxelize(CLI::App& app) {
  auto* sub = app.add_subcommand("voxelize", "Voxelize closed meshes into a labelled .vol scene");
  auto args = std::make_shared<SceneArgs>();
  auto out = std::make_shared<std::string>();
  auto compress = std::make_shared<bool>(false);
  args->add_to(*sub, true);
  sub->add_option("-o,--output", *out, "Output volume (.vol)")->required();
  sub->add_flag("--compress", *compress, "Write a zlib-compressed Version 3 .vol");
  return [=]() {
    Stopwatch sw;
    LoadedScene ls = load_scene(*args);
    print_scene_summary(ls);
    write_vol(*out, ls.dense().scene, {.compress = *compress});
    std::printf("wrote %s (%.2f s)\n", out->c_str(), sw.seconds());
    print_stats(*args, ls);
    return 0;
  };
}

/// Print the topology report of every object; returns the number of failed checks.
int print_topology(const LoadedScene& ls, bool json, int examples) {
  CheckOptions opt;
  opt.max_examples = examples;
  std::ostringstream js;
  js << "{\"scene\":" << json_str(ls.description())
     << ",\"border\":" << static_cast<int>(ls.border()) << ",\"dims\":[" << ls.spec().dims[0] << ","
     << ls.spec().dims[1] << "," << ls.spec().dims[2] << "],\"objects\":[";
  int failed = 0;
  bool first_obj = true;
  for (const auto& obj : ls.objects()) {
    const auto checks = ls.check(obj.id, opt);
    if (!json)
      std::printf("object %d (%s): %zu voxels\n", int(obj.id), obj.name.c_str(), obj.voxels);
    js << (first_obj ? "" : ",") << "{\"id\":" << obj.id << ",\"name\":" << json_str(obj.name)
       << ",\"voxels\":" << obj.voxels << ",\"checks\":[";
    first_obj = false;
    bool first = true;
    for (const auto& c : checks) {
      failed += !c.pass;
      if (!json) {
        std::string ex;
        for (const auto& e : c.examples) ex += " " + coord_str(e);
        std::string hist;
        for (const auto& [k, v] : c.histogram) hist += " " + k + "=" + std::to_string(v);
        std::printf("  %-20s %s  tested %zu  failed %zu  pass-fraction %.4f%s%s%s%s\n",
                    c.name.c_str(), c.pass ? "PASS" : "FAIL", c.tested, c.failed, c.fraction,
                    c.detail.empty() ? "" : ("  " + c.detail).c_str(),
                    hist.empty() ? "" : ("  [" + hist.substr(1) + "]").c_str(),
                    ex.empty() ? "" : "  e.g.", ex.c_str());
      }
      js << (first ? "" : ",") << "{\"name\":" << json_str(c.name)
         << ",\"pass\":" << (c.pass ? "true" : "false") << ",\"tested\":" << c.tested
         << ",\"failed\":" << c.failed << ",\"fraction\":" << c.fraction
         << ",\"detail\":" << json_str(c.detail) << ",\"examples\":[";
      for (std::size_t n = 0; n < c.examples.size(); ++n)
        js << (n ? "," : "") << "[" << c.examples[n].i << "," << c.examples[n].j << ","
           << c.examples[n].k << "]";
      js << "],\"histogram\":{";
      bool fh = true;
      for (const auto& [k, v] : c.histogram) {
        js << (fh ? "" : ",") << json_str(k) << ":" << v;
        fh = false;
      }
      js << "}}";
      first = false;
    }
    js << "]}";
  }
  js << "]}";
  if (json) std::printf("%s\n", js.str().c_str());
  return failed;
}

Runner add_check(CLI::App& app) {
  auto* sub = app.add_subcommand("check", "Surface and topology report of a scene");
  auto args = std::make_shared<SceneArgs>();
  auto json = std::make_shared<bool>(false);
  auto examples = std::make_shared<int>(5);
  args->add_to(*sub, false);
  sub->add_flag("--json", *json, "Print the report as JSON");
  sub->add_option("--examples", *examples, "Failing voxels listed per check")
      ->check(CLI::Range(0, 1000));
  return [=]() {
    LoadedScene ls = load_scene(*args, !*json);
    if (!*json) print_scene_summary(ls);
    print_topology(ls, *json, *examples);
    if (!*json) print_stats(*args, ls);
    return 0;
  };
}

}  // namespace vox::cli
