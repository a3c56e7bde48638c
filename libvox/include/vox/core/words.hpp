// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// \file A fixed-size array of 64-bit words, zero on construction, for the bit-packed grids.
/// Why not std::vector: a vector value-initialises its elements with one single-threaded
/// memset, which for a 2048^3 grid (1 GiB of bits, 2 GiB of labels) costs more than the
/// voxelization itself. Large buffers (>= 4 MiB) come from the kernel instead (anonymous
/// mmap, asked for transparent huge pages): they are zero already, a page is zeroed only when
/// first written (by the thread that writes it, so in parallel), pages never written cost no
/// memory, and a 2 MiB page takes one fault instead of 512. Small buffers use calloc.
/// Contents, size and equality behave as those of a std::vector<std::uint64_t> of that size.

#include <cstddef>
#include <cstdint>

namespace vox {

class Words {
 public:
  Words() = default;
  /// n words, all zero. \throws std::bad_alloc.
  explicit Words(std::size_t n);
  Words(const Words& other);
  Words(Words&& other) noexcept : m_data(other.m_data), m_size(other.m_size) {
    other.m_data = nullptr;
    other.m_size = 0;
  }
  Words& operator=(const Words& other);
  Words& operator=(Words&& other) noexcept;
  ~Words() { release(); }

  std::size_t size() const { return m_size; }
  bool empty() const { return m_size == 0; }
  std::uint64_t* data() { return m_data; }
  const std::uint64_t* data() const { return m_data; }
  std::uint64_t& operator[](std::size_t i) { return m_data[i]; }
  const std::uint64_t& operator[](std::size_t i) const { return m_data[i]; }
  std::uint64_t& back() { return m_data[m_size - 1]; }
  const std::uint64_t& back() const { return m_data[m_size - 1]; }
  std::uint64_t* begin() { return m_data; }
  std::uint64_t* end() { return m_data + m_size; }
  const std::uint64_t* begin() const { return m_data; }
  const std::uint64_t* end() const { return m_data + m_size; }
  bool operator==(const Words& other) const;

 private:
  void release() noexcept;
  std::uint64_t* m_data = nullptr;
  std::size_t m_size = 0;
};

}  // namespace vox
