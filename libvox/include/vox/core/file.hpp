// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// \file Atomic file writes: every file libvox writes goes through here, so a failed run
/// never leaves a half-written file under the final name, and an interrupted one (SIGINT,
/// SIGTERM, once install_interrupt_cleanup() ran) leaves no temporary file either.

#include <cstddef>
#include <filesystem>
#include <string>
#include <string_view>

namespace vox {

/// Write `bytes` to `path` atomically: a temporary file `<path>.tmp-XXXXXX` in the same folder
/// (mode as a plain create would give), fsync, then rename over `path`. On any failure the
/// temporary file is removed and IoError names the path and the reason.
void write_file_atomic(const std::filesystem::path& path, std::string_view bytes);

/// The same, streamed: bytes are appended to the temporary file as they come (for outputs too
/// large to hold in memory); commit() fsyncs and renames it over the path. Destroyed without
/// commit() (an exception on the way), the temporary file is removed. While it lives, the
/// temporary file is in the registry that the interrupt handler empties. \throws IoError.
class AtomicFileWriter {
 public:
  explicit AtomicFileWriter(std::filesystem::path path);
  ~AtomicFileWriter();
  AtomicFileWriter(const AtomicFileWriter&) = delete;
  AtomicFileWriter& operator=(const AtomicFileWriter&) = delete;
  void append(std::string_view bytes);
  void commit();

 private:
  [[noreturn]] void abandon(const std::string& what);
  std::filesystem::path m_path;
  std::string m_tmp;
  int m_fd = -1;
  int m_slot = -1;  ///< registry slot of m_tmp (-1: not registered)
};

/// Install handlers for SIGINT and SIGTERM that remove every temporary file of a live
/// AtomicFileWriter (async-signal-safe: the paths are kept in a fixed registry), then restore
/// the default action and re-raise the signal, so the program ends as the signal demands (a
/// shell reports exit status 130 or 143). Call once, early in main; idempotent.
void install_interrupt_cleanup();

/// While an object of this type lives (in any thread), SIGINT and SIGTERM do not end the
/// program: the first one is recorded (interrupt_requested() returns it) so that a loop can
/// save its progress and then call finish_interrupt(); a second one ends the program at once
/// (temporary files removed). Needs install_interrupt_cleanup(). Nestable.
class DeferInterrupts {
 public:
  DeferInterrupts();
  ~DeferInterrupts();
  DeferInterrupts(const DeferInterrupts&) = delete;
  DeferInterrupts& operator=(const DeferInterrupts&) = delete;
};

/// The signal recorded while interrupts were deferred (SIGINT or SIGTERM), 0 when none.
int interrupt_requested();

/// End the program for the recorded signal as the handler would have: remove the live temporary
/// files, restore the default action and re-raise it. Returns (doing nothing) when no signal was
/// recorded.
void finish_interrupt();

/// Test-only fault injection for the end-to-end resume tests: when the environment variable
/// VOX_FAULT_RENAME=N (N >= 1) is set, the N-th commit of the process (AtomicFileWriter::commit
/// or write_file_atomic, counted from 1) kills the process with SIGKILL after the temporary file
/// is complete and before it is renamed into place: the state a crash or `kill -9` at that
/// point leaves. Returns the number of commits so far (for tests).
std::size_t commit_count();

}  // namespace vox
