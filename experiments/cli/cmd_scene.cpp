// SPDX-License-Identifier: GPL-3.0-or-later
// `vox voxelize` and `vox check`.

#include <nlohmann/json.hpp>

#include <cstdio>
#include <iostream>
#include <memory>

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
    if (ls.storage() == Storage::Packed)  // streamed from the bit boxes, no dense id grid
      write_vol(*out, ls.packed(), {.compress = *compress});
    else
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
  nlohmann::ordered_json js;
  js["scene"] = ls.description();
  js["border"] = static_cast<int>(ls.border());
  js["dims"] = {ls.spec().dims[0], ls.spec().dims[1], ls.spec().dims[2]};
  js["objects"] = nlohmann::ordered_json::array();
  int failed = 0;
  for (const auto& obj : ls.objects()) {
    const auto checks = ls.check(obj.id, opt);
    if (!json)
      std::printf("object %d (%s): %zu voxels\n", int(obj.id), obj.name.c_str(), obj.voxels);
    nlohmann::ordered_json jo = {{"id", obj.id}, {"name", obj.name}, {"voxels", obj.voxels}};
    jo["checks"] = nlohmann::ordered_json::array();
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
      nlohmann::ordered_json jc = {{"name", c.name},         {"pass", c.pass},
                                   {"tested", c.tested},     {"failed", c.failed},
                                   {"fraction", c.fraction}, {"detail", c.detail}};
      jc["examples"] = nlohmann::ordered_json::array();
      for (const auto& e : c.examples) jc["examples"].push_back({e.i, e.j, e.k});
      jc["histogram"] = nlohmann::ordered_json::object();
      for (const auto& [k, v] : c.histogram) jc["histogram"][k] = v;
      jo["checks"].push_back(std::move(jc));
    }
    js["objects"].push_back(std::move(jo));
  }
  if (json)
    std::printf("%s\n", js.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace).c_str());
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
