// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// \file Wall-clock stage timing (the scene layer's stage statistics, the harness's time_*
/// columns).

#include <chrono>

namespace vox {

/// Seconds since construction (steady clock).
class Stopwatch {
 public:
  double seconds() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - m_start).count();
  }

 private:
  std::chrono::steady_clock::time_point m_start = std::chrono::steady_clock::now();
};

}  // namespace vox
