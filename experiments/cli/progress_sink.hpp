// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// \file The `vox` program's progress line: the library's stages (vox/core/progress.hpp) shown
/// as one updating line on stderr ("voxelize  43%  12.1 s"), cleared when the stage ends.

#include <CLI/CLI.hpp>

namespace vox::cli {

/// Whether the progress line is shown: never with `quiet`; else VOX_PROGRESS=1 forces it on
/// (tests), VOX_PROGRESS=0 off; unset (or anything else), only when stderr is a terminal.
bool progress_wanted(bool quiet);

/// Install the terminal progress sink for the subcommand about to run, if progress_wanted()
/// with its -q/--quiet flag. `run` and `conjecture` print their own progress lines and get none.
void install_progress(const CLI::App& subcommand);

}  // namespace vox::cli
