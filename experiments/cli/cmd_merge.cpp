// SPDX-License-Identifier: GPL-3.0-or-later
// `vox merge OUT DIR...`: join the shard folders of `vox run --shard I/N` into the files an
// unsharded run writes (cells in sweep order; summary, panels and plots made from them).

#include <cstdio>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "common.hpp"
#include "runner.hpp"

namespace vox::cli {

void merge_into(const std::string& option, const std::filesystem::path& out,
                const std::function<void()>& merge);  // cmd_run.cpp

Runner add_merge(CLI::App& app) {
  auto* sub = app.add_subcommand("merge", "Join shard folders of `vox run --shard` into OUT");
  auto out = std::make_shared<std::string>();
  auto dirs = std::make_shared<std::vector<std::string>>();
  auto no_plots = std::make_shared<bool>(false);
  sub->add_option("out", *out, "Output folder")->required();
  sub->add_option("dirs", *dirs, "Shard folders (each with meta.json and cells.csv)")->required();
  sub->add_flag("--no-plots", *no_plots, "Do not run experiments/plot.py");
  return [=]() {
    namespace fs = std::filesystem;
    std::vector<fs::path> d(dirs->begin(), dirs->end());
    merge_into("OUT", *out, [&] { harness::merge_shards(*out, d, !*no_plots); });
    std::printf("merged %zu shard folders -> %s\n", d.size(), out->c_str());
    return 0;
  };
}

}  // namespace vox::cli
