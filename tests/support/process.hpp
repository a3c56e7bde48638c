// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// \file Test helpers shared by the end-to-end suites: run a shell command capturing its exit
/// status, stdout and stderr, or start a program in the background (to signal it); and, from
/// files.hpp, read a file and a temporary folder.

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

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

/// A program started in the background by spawn(): its pid, and where its output goes.
struct Spawned {
  pid_t pid = -1;
  std::filesystem::path out, err;
};

/// Start `argv[0]` with the arguments `argv` (no shell) and the extra environment `env`
/// ("NAME=VALUE"), stdout and stderr to files in `scratch`. The caller waits with wait_raw().
inline Spawned spawn(const std::vector<std::string>& argv, const std::filesystem::path& scratch,
                     const std::vector<std::string>& env = {}) {
  static std::atomic<int> n{0};
  const int k = n++;
  Spawned s;
  s.out = scratch / ("spawn_out" + std::to_string(k));
  s.err = scratch / ("spawn_err" + std::to_string(k));
  // Everything the child needs is built before fork (only async-signal-safe calls after it).
  std::vector<std::string> envs(env);
  for (char** e = environ; *e; ++e) envs.emplace_back(*e);
  std::vector<char*> args, envp;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  for (const auto& e : envs) envp.push_back(const_cast<char*>(e.c_str()));
  envp.push_back(nullptr);
  const std::string out = s.out.string(), err = s.err.string();
  s.pid = ::fork();
  if (s.pid == 0) {
    const int o = ::open(out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int e = ::open(err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (o < 0 || e < 0) ::_exit(126);
    ::dup2(o, 1);
    ::dup2(e, 2);
    // A child of a test gets the default signal actions (gtest may have changed them).
    ::signal(SIGINT, SIG_DFL);
    ::signal(SIGTERM, SIG_DFL);
    ::execve(args[0], args.data(), envp.data());
    ::_exit(127);
  }
  return s;
}

#ifdef VOX_CLI
/// Run the `vox` program (VOX_CLI, set for every test target) with `args`, shell-quoted by the
/// caller; stdout and stderr are captured in `scratch`, so output folders hold only what vox
/// wrote.
inline RunResult run_vox(const std::string& args, const std::filesystem::path& scratch) {
  return run_shell(std::string(VOX_CLI) + " " + args, scratch);
}
#endif

/// The number of lines of `s` (its newlines).
inline int line_count(const std::string& s) {
  int n = 0;
  for (char c : s) n += c == '\n';
  return n;
}

/// Wait for a spawned program; returns the raw wait status (WIFSIGNALED, WTERMSIG, ...).
inline int wait_raw(pid_t pid) {
  int st = 0;
  while (::waitpid(pid, &st, 0) < 0)
    if (errno != EINTR) return -1;
  return st;
}

}  // namespace vox::test
