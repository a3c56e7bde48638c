// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// \file What every sweep records and shows, shared by `vox run` (runner.cpp) and
/// `vox conjecture`: meta.json fields (date, git revision, machine, build stamp; the file
/// itself is sweep_dir.hpp's), files and shell helpers, and the progress line.

#include <cstddef>
#include <filesystem>
#include <string>

namespace vox::harness {

/// Current UTC time, ISO 8601 ("2026-01-31T12:00:00Z").
std::string utc_date();
/// `git rev-parse HEAD` of the source tree, or "unknown".
std::string git_revision();
/// `uname` of the machine: system, release, version, hardware ("unknown" on failure).
std::string machine_uname();
/// Identity of the running program (size and modification time of /proc/self/exe): changes
/// whenever the binary is rebuilt, so results computed by an older build are never resumed.
std::string build_stamp();
/// Whole file as a string. \throws IoError naming the file.
std::string slurp(const std::filesystem::path& p);
/// Standard output of a shell command, trailing newlines removed ("" on failure).
std::string command_output(const std::string& cmd);
/// The string in single quotes for /bin/sh.
std::string shell_quote(const std::string& s);

/// Progress on stderr: "[k/N] pct% ETA mm:ss label", rewritten in place on a terminal, one line
/// per call otherwise.
class Progress {
 public:
  Progress(std::size_t total, bool enabled);
  /// Before an item: `finished` items of the total are done (the one in flight is shown as
  /// finished + 1); `computed` of them were computed in `elapsed` seconds (the ETA's rate).
  void cell(std::size_t finished, const std::string& label, std::size_t computed, double elapsed);
  void done();

 private:
  std::size_t m_total;
  bool m_enabled, m_tty;
};

}  // namespace vox::harness
