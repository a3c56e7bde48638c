// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// \file Result tables compared without their timings (the harness's suites: a rerun must equal
/// the committed or a fresh result in every other column).

#include <filesystem>
#include <string>
#include <vector>

#include "table.hpp"

namespace vox::test {

/// The table of `csv` without the columns whose name starts with "time".
inline harness::Table without_time(const std::filesystem::path& csv) {
  const harness::Table t = harness::read_csv(csv);
  harness::Table u;
  std::vector<std::size_t> keep;
  for (std::size_t i = 0; i < t.header.size(); ++i)
    if (t.header[i].rfind("time", 0) != 0) keep.push_back(i);
  for (auto i : keep) u.header.push_back(t.header[i]);
  for (const auto& r : t.rows) {
    std::vector<std::string> v;
    for (auto i : keep) v.push_back(r[i]);
    u.rows.push_back(v);
  }
  return u;
}

}  // namespace vox::test
