// SPDX-License-Identifier: GPL-3.0-or-later
// `vox merge OUT DIR...`: join the shard folders of `vox run --shard I/N` into the files an
// unsharded run writes (cells in sweep order; summary, panels and plots made from them).

#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "common.hpp"
#include "runner.hpp"

namespace vox::cli {

void prepare_out_folder(const std::string& option, const std::filesystem::path& path);  // cmd_run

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
    // A refused merge (a missing shard, two configs, a cell twice) leaves no OUT behind: an OUT
    // this call creates is removed again with what the merge put in it (images are copied
    // before every check is done). An OUT that was there before is left as it is.
    std::vector<fs::path> created;
    for (fs::path p = fs::absolute(*out).lexically_normal(); !p.empty() && !fs::exists(p);
         p = p.parent_path())
      created.push_back(p);
    prepare_out_folder("OUT", *out);
    try {
      harness::merge_shards(*out, d, !*no_plots);
    } catch (...) {
      std::error_code ec;
      if (!created.empty()) fs::remove_all(created.back(), ec);  // the outermost one created
      throw;
    }
    std::printf("merged %zu shard folders -> %s\n", d.size(), out->c_str());
    return 0;
  };
}

}  // namespace vox::cli
