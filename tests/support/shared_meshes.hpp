// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// \file The shared test meshes (VOX_SHARED_MESHES, ../shared/meshes): the closed ones and the
/// broken-on-purpose bad_* ones, each list sorted by name. Suites skip when the folder is absent.

#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

namespace vox::test {

/// True when the shared mesh folder exists.
inline bool have_shared_meshes() {
  return std::filesystem::is_directory(VOX_SHARED_MESHES);
}

namespace detail {
inline std::vector<std::filesystem::path> shared_meshes(bool bad) {
  std::vector<std::filesystem::path> files;
  if (!have_shared_meshes()) return files;
  for (const auto& e : std::filesystem::directory_iterator(VOX_SHARED_MESHES)) {
    const std::string name = e.path().filename().string(), ext = e.path().extension().string();
    const bool is_bad = name.rfind("bad_", 0) == 0;
    const bool is_mesh = ext == ".obj" || ext == ".off" || ext == ".stl" || ext == ".ply";
    if (bad ? is_bad : (!is_bad && is_mesh)) files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  return files;
}
}  // namespace detail

/// Every .obj, .off, .stl and .ply mesh not named bad_* (closed, watertight meshes).
inline std::vector<std::filesystem::path> closed_shared_meshes() {
  return detail::shared_meshes(false);
}

/// Every file named bad_* (broken on purpose: readers or validation must reject them).
inline std::vector<std::filesystem::path> bad_shared_meshes() {
  return detail::shared_meshes(true);
}

}  // namespace vox::test
