// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// \file Test helpers shared by the end-to-end suites: run a shell command capturing its exit
/// status, stdout and stderr (and, from files.hpp, read a file and a temporary folder).

#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "support/files.hpp"

namespace vox::test {

struct RunResult {
  int status = -1;  ///< exit code, −1 when the command did not exit normally
  std::string out, err;
};

/// Run `cmd` with /bin/sh; stdout and stderr go to files in `scratch` and are read back.
inline RunResult run_shell(const std::string& cmd, const std::filesystem::path& scratch) {
  static std::atomic<int> n{0};
  const int k = n++;
  const auto o = scratch / ("out" + std::to_string(k)), e = scratch / ("err" + std::to_string(k));
  const int raw = std::system((cmd + " >" + o.string() + " 2>" + e.string()).c_str());
  RunResult r;
  r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  r.out = slurp(o);
  r.err = slurp(e);
  return r;
}

}  // namespace vox::test
