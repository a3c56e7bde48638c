// SPDX-License-Identifier: GPL-3.0-or-later
#include "vox/core/progress.hpp"

#include <algorithm>

namespace vox {

namespace {
std::atomic<ProgressSink*> g_sink{nullptr};
constexpr std::uint64_t kSteps = 256;  ///< sink calls per stage, at most (plus the last one)
}  // namespace

void set_progress_sink(ProgressSink* sink) {
  g_sink.store(sink, std::memory_order_release);
}

ProgressSink* progress_sink() {
  return g_sink.load(std::memory_order_acquire);
}

ProgressScope::ProgressScope(std::string_view stage, std::uint64_t total)
    : m_sink(progress_sink()),
      m_stage(stage),
      m_total(total),
      m_step(std::max<std::uint64_t>(1, total / kSteps)) {
  if (m_sink != nullptr) m_sink->begin(m_stage, m_total);
}

ProgressScope::~ProgressScope() {
  if (m_sink != nullptr) m_sink->end(m_stage);
}

void ProgressScope::add(std::uint64_t n) {
  if (n == 0) return;
  const std::uint64_t before = m_done.fetch_add(n, std::memory_order_relaxed);
  const std::uint64_t after = before + n;
  // Report when a step boundary is crossed or the total is reached; otherwise nothing.
  if (before / m_step == after / m_step && after < m_total) return;
  const std::lock_guard lock(m_report);
  const std::uint64_t done = std::min(m_done.load(std::memory_order_relaxed), m_total);
  if (done <= m_reported) return;
  m_reported = done;
  m_sink->advance(m_stage, done, m_total);
}

}  // namespace vox
