// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// \file Atomic file writes: every file libvox writes goes through here, so a failed run
/// never leaves a half-written file under the final name.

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
/// commit() (an exception on the way), the temporary file is removed. \throws IoError.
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
};

}  // namespace vox
