// SPDX-License-Identifier: GPL-3.0-or-later
#include "progress_sink.hpp"

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <iterator>
#include <mutex>
#include <string>
#include <string_view>
#include <vector>

#include "vox/core/progress.hpp"
#include "vox/core/stopwatch.hpp"

namespace vox::cli {
namespace {

/// One line on stderr, redrawn at most every 0.1 s, for the innermost running stage.
class TerminalProgress : public ProgressSink {
 public:
  void begin(std::string_view stage, std::uint64_t total) override {
    const std::lock_guard lock(m_mutex);
    m_stages.push_back({stage, total, 0, Stopwatch()});
    draw(m_stages.back());
  }

  void advance(std::string_view stage, std::uint64_t done, std::uint64_t total) override {
    const std::lock_guard lock(m_mutex);
    Stage* s = find(stage);
    if (s == nullptr) return;
    s->done = done;
    s->total = total;
    if (s == &m_stages.back() && m_since_draw.seconds() >= 0.1) draw(*s);
  }

  void end(std::string_view stage) override {
    const std::lock_guard lock(m_mutex);
    for (auto it = m_stages.rbegin(); it != m_stages.rend(); ++it)
      if (it->name == stage) {
        m_stages.erase(std::next(it).base());
        break;
      }
    clear();
  }

 private:
  struct Stage {
    std::string_view name;
    std::uint64_t total, done;
    Stopwatch clock;
  };

  Stage* find(std::string_view stage) {
    for (auto it = m_stages.rbegin(); it != m_stages.rend(); ++it)
      if (it->name == stage) return &*it;
    return nullptr;
  }

  void draw(const Stage& s) {
    char buf[160];
    int n = 0;
    const int name = static_cast<int>(std::min<std::size_t>(s.name.size(), 60));
    if (s.total > 0)
      n = std::snprintf(buf, sizeof buf, "\r%-12.*s %3d%% %6.1f s", name, s.name.data(),
                        static_cast<int>(100 * s.done / s.total), s.clock.seconds());
    else
      n = std::snprintf(buf, sizeof buf, "\r%-12.*s %6.1f s", name, s.name.data(),
                        s.clock.seconds());
    if (n <= 0) return;
    std::string line(buf, static_cast<std::size_t>(std::min<int>(n, sizeof buf - 1)));
    const std::size_t width = line.size() - 1;               // without the \r
    if (width < m_width) line.append(m_width - width, ' ');  // over a longer previous line
    m_width = width;
    std::fwrite(line.data(), 1, line.size(), stderr);
    std::fflush(stderr);
    m_since_draw = Stopwatch();
  }

  void clear() {
    if (m_width == 0) return;
    std::string line = "\r";
    line.append(m_width, ' ');
    line += '\r';
    std::fwrite(line.data(), 1, line.size(), stderr);
    std::fflush(stderr);
    m_width = 0;
  }

  std::mutex m_mutex;
  std::vector<Stage> m_stages;
  std::size_t m_width = 0;  ///< characters on the line now (0: clear)
  Stopwatch m_since_draw;
};

}  // namespace

bool progress_wanted(bool quiet) {
  if (quiet) return false;
  if (const char* env = std::getenv("VOX_PROGRESS")) {
    if (std::string_view(env) == "1") return true;
    if (std::string_view(env) == "0") return false;
  }
  return ::isatty(STDERR_FILENO) == 1;
}

void install_progress(const CLI::App& subcommand) {
  const std::string& name = subcommand.get_name();
  if (name == "run" || name == "conjecture") return;
  const CLI::Option* quiet = subcommand.get_option_no_throw("--quiet");
  if (!progress_wanted(quiet != nullptr && quiet->count() > 0)) return;
  static TerminalProgress sink;  // lives until exit, after every stage
  set_progress_sink(&sink);
}

}  // namespace vox::cli
