// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// \file Errors that name the file: every reader and writer reports "<path>: <defect>".

#include <filesystem>
#include <string>

#include "vox/core/error.hpp"

namespace vox::detail {

struct Reporter {
  const std::filesystem::path& path;
  [[noreturn]] void io(const std::string& what) const {
    throw IoError(path.string() + ": " + what);
  }
  [[noreturn]] void input(const std::string& what) const {
    throw InvalidInput(path.string() + ": " + what);
  }
};

/// The whole file; IoError for a missing file, a directory, read errors (src/io/io_util.cpp).
std::string read_file_bytes(const std::filesystem::path& path, const Reporter& fail);

}  // namespace vox::detail
