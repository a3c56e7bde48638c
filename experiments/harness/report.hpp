// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// \file What a run makes from its full table (after an unsharded run or a merge):
/// summary.md, the panel images and the plots.

#include <filesystem>
#include <string>
#include <vector>

#include "config.hpp"
#include "table.hpp"

namespace vox::harness {

/// Markdown tables of the rows (timing columns left out, so the file is deterministic).
std::string summary_md(const Config& config, const Table& table);

/// summary.md (with the ray_pairs section), images/<panel>.png and, when `plots`, the plots of
/// experiments/plot.py under `out`. What is skipped is appended to `notes`.
void finish_report(const Config& config, const Table& table, const std::filesystem::path& out,
                   bool plots, std::vector<std::string>& notes);

/// Runs `script` with the given arguments under the first python3 that has matplotlib
/// (VOX_PYTHON, then python3, /usr/bin/python3); `what` names the output in the notes.
/// Appends a note when there is no such python, the script is missing or it fails.
void run_plot_script(const std::filesystem::path& script, const std::vector<std::string>& args,
                     const std::string& what, std::vector<std::string>& notes);

}  // namespace vox::harness
