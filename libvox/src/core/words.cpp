// SPDX-License-Identifier: GPL-3.0-or-later
#include "vox/core/words.hpp"

#include <sys/mman.h>

#include <cstdlib>
#include <cstring>
#include <new>

namespace vox {
namespace {

constexpr std::size_t kMapBytes = std::size_t{4} << 20;  // mmap from 4 MiB on

bool mapped(std::size_t n) {
  return n * sizeof(std::uint64_t) >= kMapBytes;
}

std::uint64_t* allocate_zeroed(std::size_t n) {
  if (n == 0) return nullptr;
  if (n > SIZE_MAX / sizeof(std::uint64_t)) throw std::bad_alloc();
  const std::size_t bytes = n * sizeof(std::uint64_t);
  if (!mapped(n)) {
    void* p = std::calloc(n, sizeof(std::uint64_t));
    if (!p) throw std::bad_alloc();
    return static_cast<std::uint64_t*>(p);
  }
  void* p = ::mmap(nullptr, bytes, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
  if (p == MAP_FAILED) throw std::bad_alloc();
#ifdef MADV_HUGEPAGE
  (void)::madvise(p, bytes, MADV_HUGEPAGE);  // a hint: without THP the buffer still works
#endif
  return static_cast<std::uint64_t*>(p);
}

}  // namespace

Words::Words(std::size_t n) : m_data(allocate_zeroed(n)), m_size(n) {}

Words::Words(const Words& other) : m_data(allocate_zeroed(other.m_size)), m_size(other.m_size) {
  if (m_size) std::memcpy(m_data, other.m_data, m_size * sizeof(std::uint64_t));
}

Words& Words::operator=(const Words& other) {
  if (this != &other) *this = Words(other);
  return *this;
}

Words& Words::operator=(Words&& other) noexcept {
  if (this != &other) {
    release();
    m_data = other.m_data;
    m_size = other.m_size;
    other.m_data = nullptr;
    other.m_size = 0;
  }
  return *this;
}

void Words::release() noexcept {
  if (!m_data) return;
  if (mapped(m_size))
    ::munmap(m_data, m_size * sizeof(std::uint64_t));
  else
    std::free(m_data);
  m_data = nullptr;
  m_size = 0;
}

bool Words::operator==(const Words& other) const {
  return m_size == other.m_size &&
         (m_size == 0 || std::memcmp(m_data, other.m_data, m_size * sizeof(std::uint64_t)) == 0);
}

}  // namespace vox
