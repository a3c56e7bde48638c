// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// \file Progress of long stages (voxelization, classification, checks, normals, visibility,
/// exact references, volume reading and writing): a process-wide sink the program installs
/// (the `vox` program's terminal line); without one, the default, the library reports nothing
/// and a stage's hooks cost one branch per row, slab or chunk.

#include <atomic>
#include <cstdint>
#include <mutex>
#include <string_view>

namespace vox {

/// Receives the progress of the stages. Calls for one stage come as begin, advance with a
/// non-decreasing `done` (at most about 256 of them, the last one with done == total), end;
/// stages may nest (a check inside a load) and may run in several threads at once, so the
/// stage name comes with every call and a sink must be thread-safe. A sink must not throw.
class ProgressSink {
 public:
  virtual ~ProgressSink() = default;
  /// A stage starts with `total` units of work (rows, slabs, slices, points, objects).
  virtual void begin(std::string_view stage, std::uint64_t total) = 0;
  /// `done` of the stage's `total` units are finished.
  virtual void advance(std::string_view stage, std::uint64_t done, std::uint64_t total) = 0;
  /// The stage is over (finished, or left by an exception).
  virtual void end(std::string_view stage) = 0;
};

/// Install the process-wide sink (nullptr: none). The sink must outlive every stage that
/// starts while it is installed; stages already running keep the sink they started with.
void set_progress_sink(ProgressSink* sink);

/// The installed sink, or nullptr.
ProgressSink* progress_sink();

/// One stage's progress, RAII: begin at construction, end at destruction, both only when a
/// sink is installed. advance() is thread-safe and cheap (an atomic add; the sink is called
/// only when the count crosses one of about 256 steps); call it per row, slab or chunk, not
/// per voxel.
class ProgressScope {
 public:
  /// `stage` must outlive the scope (a string literal).
  ProgressScope(std::string_view stage, std::uint64_t total);
  ~ProgressScope();
  ProgressScope(const ProgressScope&) = delete;
  ProgressScope& operator=(const ProgressScope&) = delete;

  /// `n` more units are finished (the count is clamped to the total).
  void advance(std::uint64_t n = 1) {
    if (m_sink != nullptr) add(n);
  }

 private:
  void add(std::uint64_t n);
  ProgressSink* m_sink;
  std::string_view m_stage;
  std::uint64_t m_total;
  std::uint64_t m_step;  ///< the sink hears of every m_step units
  std::atomic<std::uint64_t> m_done{0};
  std::mutex m_report;           ///< orders the sink calls (done is non-decreasing)
  std::uint64_t m_reported = 0;  ///< the last done the sink heard of
};

}  // namespace vox
