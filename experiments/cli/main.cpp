// SPDX-License-Identifier: GPL-3.0-or-later
// The `vox` program: one subcommand per capability. Every error is one line on stderr,
// "vox: error: MESSAGE". Exit codes: 0 success (also --help, --version); 1 an input or I/O
// error (a broken mesh, an unreadable file, a failed check under --strict); 2 a usage error
// (an unknown option, a bad option value or combination, an unusable output path), found
// before any work.

#include <cstdio>
#include <iostream>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "build_info.hpp"

#include "common.hpp"
#include "progress_sink.hpp"
#include "visible.hpp"
#include "vox/core/file.hpp"

namespace vox::cli {
Runner add_conjecture(CLI::App& app);  // cmd_conjecture.cpp
}

namespace vox::cli {
Runner add_view(CLI::App& app);  // cmd_view.cpp
}  // namespace vox::cli

namespace {

/// `vox --version`: the program's version and the libraries it was built with.
std::string version_text() {
  const std::vector<std::pair<std::string, std::string>> versions = {VOX_HARNESS_VERSIONS};
  std::string s = "vox ";
  std::string rest;
  for (const auto& [name, ver] : versions) {
    if (name == "libvox") {
      s += ver;
      continue;
    }
    rest += (rest.empty() ? "" : ", ") + name + " " + ver;
  }
  return s + " (" + rest + ")";
}

}  // namespace

int main(int argc, char** argv) {
  vox::install_interrupt_cleanup();  // SIGINT/SIGTERM remove temporary files (vox/core/file.hpp)
  CLI::App app{"vox — visible points of discrete surfaces (Thürmer, Pousset, Braquelaire 2000)"};
  app.require_subcommand(1);
  app.set_version_flag("--version", version_text(), "Print the version and exit");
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
  reg(vox::cli::add_mesh(app));
  reg(vox::cli::add_conjecture(app));
  reg(vox::cli::add_view(app));
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    // CLI11 would exit with its own codes (105, 106, ...): every usage error exits 2, with one
    // line (as every other error; CLI11's "Run with --help" hint is left out).
    std::fprintf(stderr, "vox: error: %s\n", e.what());
    return 2;
  }
  try {
    for (auto* sub : app.get_subcommands())
      if (auto it = runners.find(sub); it != runners.end())
        return vox::cli::install_progress(*sub), it->second();  // progress_sink.hpp
    return 2;
  } catch (const vox::cli::UsageError& e) {
    std::fprintf(stderr, "vox: error: %s\n", e.what());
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
