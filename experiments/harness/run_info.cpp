// SPDX-License-Identifier: GPL-3.0-or-later
#include "run_info.hpp"

#include <sys/utsname.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <sstream>

#include "build_info.hpp"
#include "vox/core/error.hpp"

namespace vox::harness {

namespace fs = std::filesystem;

std::string command_output(const std::string& cmd) {
  std::string out;
  if (FILE* f = ::popen(cmd.c_str(), "r")) {
    char buf[256];
    while (std::fgets(buf, sizeof buf, f)) out += buf;
    ::pclose(f);
  }
  while (!out.empty() && (out.back() == '\n' || out.back() == '\r')) out.pop_back();
  return out;
}

std::string shell_quote(const std::string& s) {
  std::string o = "'";
  for (char c : s) o += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return o + "'";
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  if (!in) throw IoError(p.string() + ": cannot read");
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string utc_date() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char b[32];
  std::strftime(b, sizeof b, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return b;
}

std::string git_revision() {
  const std::string rev = command_output("git -C " + shell_quote(VOX_HARNESS_SOURCE_DIR) +
                                         " rev-parse HEAD 2>/dev/null");
  return rev.size() == 40 ? rev : "unknown";
}

std::string machine_uname() {
  utsname u{};
  if (::uname(&u) != 0) return "unknown";
  return std::string(u.sysname) + " " + u.release + " " + u.version + " " + u.machine;
}

std::string build_stamp() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (ec) return "unknown";
  const auto size = fs::file_size(exe, ec);
  if (ec) return "unknown";
  const auto mtime = fs::last_write_time(exe, ec);
  if (ec) return "unknown";
  return std::to_string(size) + "-" + std::to_string(mtime.time_since_epoch().count());
}

Progress::Progress(std::size_t total, bool enabled)
    : m_total(total), m_enabled(enabled), m_tty(::isatty(::fileno(stderr)) != 0) {}

void Progress::cell(std::size_t finished, const std::string& label, std::size_t computed,
                    double elapsed) {
  if (!m_enabled) return;
  const std::size_t left = m_total - finished;
  const double eta = computed ? elapsed / computed * static_cast<double>(left) : 0.0;
  const int e = static_cast<int>(std::lround(eta));
  const int pct = m_total ? static_cast<int>(100 * finished / m_total) : 100;
  const std::size_t shown = std::min(finished + 1, m_total);
  if (m_tty)
    std::fprintf(stderr, "\r\033[K[%zu/%zu] %3d%% ETA %02d:%02d %s", shown, m_total, pct, e / 60,
                 e % 60, label.c_str());
  else
    std::fprintf(stderr, "[%zu/%zu] %d%% ETA %02d:%02d %s\n", shown, m_total, pct, e / 60, e % 60,
                 label.c_str());
  std::fflush(stderr);
}

void Progress::done() {
  if (m_enabled && m_tty) std::fprintf(stderr, "\n");
}

}  // namespace vox::harness
