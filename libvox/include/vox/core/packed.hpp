// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// \file Bit-packed voxel grids for large scenes: 1 bit per voxel (occupancy) and 2 bits per
/// voxel (Label). Same geometry and linear order as Grid3 (x-fastest, GridSpec::linear); the
/// words are 64-bit: 64 (occupancy) or 32 (labels) consecutive linear indices share a word.
/// Memory: 1024^3 = 128 MiB (BitGrid) / 256 MiB (LabelGrid2); 2048^3 = 1 / 2 GiB.
/// BoxBits / PackedScene: objects as bit boxes over their bounding boxes (voxelize_scene<PackedScene>).

#include <algorithm>
#include <array>
#include <bit>
#include <cstdint>
#include <vector>

#include "vox/core/grid.hpp"
#include "vox/core/scene.hpp"
#include "vox/core/words.hpp"

namespace vox {

/// One bit per voxel. Out-of-grid reads through `get` return false (Z^3 beyond is empty).
class BitGrid {
 public:
  BitGrid() = default;
  explicit BitGrid(const GridSpec& spec) : m_spec(spec), m_words((spec.size() + 63) / 64) {}

  const GridSpec& spec() const { return m_spec; }
  std::size_t size() const { return m_spec.size(); }
  bool test(std::size_t idx) const { return (m_words[idx >> 6] >> (idx & 63)) & 1u; }
  void set(std::size_t idx) { m_words[idx >> 6] |= std::uint64_t{1} << (idx & 63); }
  void reset(std::size_t idx) { m_words[idx >> 6] &= ~(std::uint64_t{1} << (idx & 63)); }
  bool at(Coord c) const { return test(m_spec.linear(c)); }
  bool get(Coord c) const { return m_spec.contains(c) && at(c); }
  Words& words() { return m_words; }
  const Words& words() const { return m_words; }
  bool operator==(const BitGrid&) const = default;
  /// Bits idx .. idx + 63 (bit b of the result = voxel idx + b; bits beyond size() are 0).
  std::uint64_t bits64(std::size_t idx) const {
    const std::size_t w = idx >> 6;
    const unsigned s = idx & 63;
    std::uint64_t v = w < m_words.size() ? m_words[w] >> s : 0;
    if (s && w + 1 < m_words.size()) v |= m_words[w + 1] << (64 - s);
    return v;
  }
  /// Number of set bits.
  std::size_t count() const {
    std::size_t n = 0;
    for (std::uint64_t w : m_words) n += static_cast<std::size_t>(std::popcount(w));
    return n;
  }

 private:
  GridSpec m_spec;
  Words m_words;
};

/// One bit per voxel of a box [lo, lo + dims) of a scene grid (scene index space), stored
/// row-aligned: row (j, k) of the box (local coordinates) starts at word
/// (j + dims[1]·k)·words_per_row, bit i of the row = voxel (lo.i + i, lo.j + j, lo.k + k).
/// Reads outside the box return false. Memory: words_per_row · 8 bytes per box row, i.e.
/// 1 bit per box voxel plus < 64 bits of padding per row.
class BoxBits {
 public:
  BoxBits() = default;
  BoxBits(Coord lo, std::array<int, 3> dims)
      : m_lo(lo),
        m_dims(dims),
        m_wpr((static_cast<std::size_t>(std::max(dims[0], 0)) + 63) / 64),
        m_words(m_wpr * static_cast<std::size_t>(std::max(dims[1], 0)) *
                static_cast<std::size_t>(std::max(dims[2], 0))) {}

  Coord lo() const { return m_lo; }
  /// One past the last voxel on each axis (scene coordinates).
  Coord hi() const { return {m_lo.i + m_dims[0], m_lo.j + m_dims[1], m_lo.k + m_dims[2]}; }
  const std::array<int, 3>& dims() const { return m_dims; }
  std::size_t words_per_row() const { return m_wpr; }
  bool contains(Coord c) const {
    return c.i >= m_lo.i && c.j >= m_lo.j && c.k >= m_lo.k && c.i < m_lo.i + m_dims[0] &&
           c.j < m_lo.j + m_dims[1] && c.k < m_lo.k + m_dims[2];
  }
  /// Word index of local row (j, k).
  std::size_t row_index(int j, int k) const {
    return (static_cast<std::size_t>(j) + static_cast<std::size_t>(m_dims[1]) * k) * m_wpr;
  }
  const std::uint64_t* row(int j, int k) const { return m_words.data() + row_index(j, k); }
  std::uint64_t* row(int j, int k) { return m_words.data() + row_index(j, k); }
  /// Local coordinates (in the box).
  bool test_local(int i, int j, int k) const { return (row(j, k)[i >> 6] >> (i & 63)) & 1u; }
  /// Scene coordinates; false outside the box.
  bool get(Coord c) const {
    return contains(c) && test_local(c.i - m_lo.i, c.j - m_lo.j, c.k - m_lo.k);
  }
  /// Scene coordinates. \pre contains(c).
  void set(Coord c) {
    const int i = c.i - m_lo.i;
    row(c.j - m_lo.j, c.k - m_lo.k)[i >> 6] |= std::uint64_t{1} << (i & 63);
  }
  /// Sets local bits [a, b) of local row (j, k).
  void fill_row(int j, int k, int a, int b) {
    std::uint64_t* r = row(j, k);
    for (int i = a; i < b;) {
      const int w = i >> 6, lo = i & 63, n = std::min(64 - lo, b - i);
      const std::uint64_t m = n == 64 ? ~std::uint64_t{0} : ((std::uint64_t{1} << n) - 1) << lo;
      r[w] |= m;
      i += n;
    }
  }
  Words& words() { return m_words; }
  const Words& words() const { return m_words; }
  std::size_t count() const {
    std::size_t n = 0;
    for (std::uint64_t w : m_words) n += static_cast<std::size_t>(std::popcount(w));
    return n;
  }
  bool operator==(const BoxBits&) const = default;

 private:
  Coord m_lo{};
  std::array<int, 3> m_dims{0, 0, 0};
  std::size_t m_wpr = 0;
  Words m_words;
};

/// One object of a packed scene: its info (id, name, voxel count) and its voxels on its
/// bounding box.
struct PackedObject {
  ObjectInfo info;
  BoxBits bits;
};

/// Objects on a grid without a dense id grid (large scenes): object n's voxels are
/// objects[n].bits; objects do not overlap; ids are distinct and non-zero. Memory: 1 bit per
/// voxel of each object's bounding box.
struct PackedScene {
  GridSpec spec;
  std::vector<PackedObject> objects;
  /// Index into `objects` of the object holding voxel c, or −1.
  int object_at(Coord c) const {
    for (std::size_t n = 0; n < objects.size(); ++n)
      if (objects[n].bits.get(c)) return static_cast<int>(n);
    return -1;
  }
};

/// Two bits per voxel holding a Label (Empty = 0, Surface = 1, Inside = 2). Out-of-grid reads
/// through `get` return Label::Empty.
class LabelGrid2 {
 public:
  LabelGrid2() = default;
  explicit LabelGrid2(const GridSpec& spec) : m_spec(spec), m_words((spec.size() + 31) / 32) {}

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
  Words& words() { return m_words; }
  const Words& words() const { return m_words; }
  bool operator==(const LabelGrid2&) const = default;

 private:
  GridSpec m_spec;
  Words m_words;
};

}  // namespace vox
