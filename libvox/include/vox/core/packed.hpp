// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// \file Bit-packed voxel grids for large scenes: 1 bit per voxel (occupancy) and 2 bits per
/// voxel (Label). Same geometry and linear order as Grid3 (x-fastest, GridSpec::linear); the
/// words are 64-bit: 64 (occupancy) or 32 (labels) consecutive linear indices share a word.
/// Memory: 1024^3 = 128 MiB (BitGrid) / 256 MiB (LabelGrid2); 2048^3 = 1 / 2 GiB.

#include <cstdint>
#include <vector>

#include "vox/core/grid.hpp"
#include "vox/core/scene.hpp"

namespace vox {

/// One bit per voxel. Out-of-grid reads through `get` return false (Z^3 beyond is empty).
class BitGrid {
 public:
  BitGrid() = default;
  explicit BitGrid(const GridSpec& spec) : m_spec(spec), m_words((spec.size() + 63) / 64, 0) {}

  const GridSpec& spec() const { return m_spec; }
  std::size_t size() const { return m_spec.size(); }
  bool test(std::size_t idx) const { return (m_words[idx >> 6] >> (idx & 63)) & 1u; }
  void set(std::size_t idx) { m_words[idx >> 6] |= std::uint64_t{1} << (idx & 63); }
  void reset(std::size_t idx) { m_words[idx >> 6] &= ~(std::uint64_t{1} << (idx & 63)); }
  bool at(Coord c) const { return test(m_spec.linear(c)); }
  bool get(Coord c) const { return m_spec.contains(c) && at(c); }
  std::vector<std::uint64_t>& words() { return m_words; }
  const std::vector<std::uint64_t>& words() const { return m_words; }
  bool operator==(const BitGrid&) const = default;

 private:
  GridSpec m_spec;
  std::vector<std::uint64_t> m_words;
};

/// Two bits per voxel holding a Label (Empty = 0, Surface = 1, Inside = 2). Out-of-grid reads
/// through `get` return Label::Empty.
class LabelGrid2 {
 public:
  LabelGrid2() = default;
  explicit LabelGrid2(const GridSpec& spec) : m_spec(spec), m_words((spec.size() + 31) / 32, 0) {}

  const GridSpec& spec() const { return m_spec; }
  std::size_t size() const { return m_spec.size(); }
  Label label(std::size_t idx) const {
    return static_cast<Label>((m_words[idx >> 5] >> (2 * (idx & 31))) & 3u);
  }
  void set(std::size_t idx, Label l) {
    const unsigned shift = 2 * (idx & 31);
    std::uint64_t& w = m_words[idx >> 5];
    w = (w & ~(std::uint64_t{3} << shift)) | (std::uint64_t(static_cast<std::uint8_t>(l)) << shift);
  }
  Label at(Coord c) const { return label(m_spec.linear(c)); }
  Label get(Coord c) const { return m_spec.contains(c) ? at(c) : Label::Empty; }
  std::vector<std::uint64_t>& words() { return m_words; }
  const std::vector<std::uint64_t>& words() const { return m_words; }
  bool operator==(const LabelGrid2&) const = default;

 private:
  GridSpec m_spec;
  std::vector<std::uint64_t> m_words;
};

}  // namespace vox
