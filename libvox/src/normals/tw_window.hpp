// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// \file The fixed-point window terms of the `tw` estimator, shared by the dense
/// (normals.cpp) and packed (packed_normals.cpp) paths so that both sum exactly the same
/// int64 values: w(|o|)·o/|o| rounded to multiples of 2^-40 per offset o of the window.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <vector>

#include "vox/core/grid.hpp"
#include "vox/normals/normals.hpp"

namespace vox::detail {

inline constexpr double kFixedScale = 1099511627776.0;  // 2^40
using Fixed3 = std::array<std::int64_t, 3>;

inline std::int64_t to_fixed(double x) {
  return std::llround(x * kFixedScale);
}  // odd

inline double tw_weight(const NormalSpec& s, double d) {
  switch (s.weight) {
    case NormalSpec::Weight::One:
      return 1.0;
    case NormalSpec::Weight::InverseDistance:
      return 1.0 / d;
    case NormalSpec::Weight::Hat:
      return std::max(0.0, 1.0 - d / (s.radius + 1));
    case NormalSpec::Weight::Gauss: {
      const double sigma = s.radius / 2.0;
      return std::exp(-d * d / (2 * sigma * sigma));
    }
  }
  return 1.0;
}

inline bool in_window(const NormalSpec& s, Coord o) {
  const int d2 = o.i * o.i + o.j * o.j + o.k * o.k;
  return s.window == NormalSpec::Window::Cube || d2 <= s.radius * s.radius;
}

struct TwTerm {
  Coord offset;
  Fixed3 value;
};

/// The non-zero terms of the window minus its centre, k slowest, i fastest.
inline std::vector<TwTerm> tw_window_terms(const NormalSpec& s) {
  std::vector<TwTerm> terms;
  const int r = s.radius;
  for (int k = -r; k <= r; ++k)
    for (int j = -r; j <= r; ++j)
      for (int i = -r; i <= r; ++i) {
        const Coord o{i, j, k};
        if (o == Coord{} || !in_window(s, o)) continue;
        const double d = std::sqrt(static_cast<double>(i * i + j * j + k * k));
        const double c = tw_weight(s, d) / d;  // same bits for every permutation / mirror of o
        const Fixed3 v{to_fixed(c * i), to_fixed(c * j), to_fixed(c * k)};
        if (v != Fixed3{0, 0, 0}) terms.push_back({o, v});
      }
  return terms;
}

}  // namespace vox::detail
