// SPDX-License-Identifier: GPL-3.0-or-later
// The `vox` program: one subcommand per capability. Errors are one line, exit code 1;
// usage errors exit code 2 (CLI11's convention is kept for --help).

#include <cstdio>
#include <iostream>
#include <map>

#include "common.hpp"
#include "visible.hpp"

namespace vox::cli {
Runner add_conjecture(CLI::App& app);  // cmd_conjecture.cpp
}

namespace vox::cli {
Runner add_view(CLI::App& app);  // cmd_view.cpp
}  // namespace vox::cli

int main(int argc, char** argv) {
  CLI::App app{"vox — visible points of discrete surfaces (Thürmer, Pousset, Braquelaire 2000)"};
  app.require_subcommand(1);
  std::map<const CLI::App*, vox::cli::Runner> runners;
  auto reg = [&](vox::cli::Runner r) { runners[app.get_subcommands({}).back()] = std::move(r); };
  reg(vox::cli::add_voxelize(app));
  reg(vox::cli::add_check(app));
  reg(vox::cli::add_visible(app));
  reg(vox::cli::add_compare(app));
  reg(vox::cli::add_render(app));
  reg(vox::cli::add_run(app));
  reg(vox::cli::add_merge(app));
  reg(vox::cli::add_convert(app));
  reg(vox::cli::add_export(app));
  reg(vox::cli::add_conjecture(app));
  reg(vox::cli::add_view(app));
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  try {
    for (auto* sub : app.get_subcommands())
      if (auto it = runners.find(sub); it != runners.end()) return it->second();
    return 2;
  } catch (const vox::Error& e) {
    std::fprintf(stderr, "vox: error: %s\n", e.what());
    return 1;
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr, "vox: error: out of memory (grid too large?)\n");
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "vox: error: %s\n", e.what());
    return 1;
  }
}
