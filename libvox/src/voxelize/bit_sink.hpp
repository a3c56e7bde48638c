// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// \file Private: setting bits of a word array from several threads, each owning a contiguous
/// range of bit indices (a slab). Only the first and the last word of a range can hold bits of
/// another range, so only those two are written atomically; every other word belongs to one
/// thread. The array must hold zeros (or bits to keep) before: writes are ORs.

#include <atomic>
#include <cstddef>
#include <cstdint>

namespace vox::detail {

class SlabBitWriter {
 public:
  /// Bits [first_bit, end_bit) are this writer's; writes outside them are not allowed.
  SlabBitWriter(std::uint64_t* words, std::size_t first_bit, std::size_t end_bit)
      : m_words(words),
        m_first(first_bit >> 6),
        m_last(end_bit > first_bit ? (end_bit - 1) >> 6 : first_bit >> 6) {}

  void or_word(std::size_t w, std::uint64_t bits) {
    if (w == m_first || w == m_last)
      std::atomic_ref<std::uint64_t>(m_words[w]).fetch_or(bits, std::memory_order_relaxed);
    else
      m_words[w] |= bits;
  }
  void set(std::size_t bit) { or_word(bit >> 6, std::uint64_t{1} << (bit & 63)); }
  /// Sets bits [a, b).
  void fill(std::size_t a, std::size_t b) {
    if (a >= b) return;
    const std::size_t wa = a >> 6, wb = (b - 1) >> 6;
    const std::uint64_t ma = ~std::uint64_t{0} << (a & 63);
    const std::uint64_t mb = ~std::uint64_t{0} >> (63 - ((b - 1) & 63));
    if (wa == wb) {
      or_word(wa, ma & mb);
      return;
    }
    or_word(wa, ma);
    for (std::size_t w = wa + 1; w < wb; ++w) m_words[w] = ~std::uint64_t{0};  // wholly ours
    or_word(wb, mb);
  }

 private:
  std::uint64_t* m_words;
  std::size_t m_first, m_last;
};

}  // namespace vox::detail
