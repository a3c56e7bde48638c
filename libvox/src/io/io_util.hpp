// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// \file Private helpers shared by the volume readers and writers: whole-file reads, strict
/// number parsing, zlib/gzip streams with exact sizes, and the checks every reader applies
/// before allocating (dimension limits, the most voxels a payload can decode to).

#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "detail/reporter.hpp"
#include "vox/core/grid.hpp"

namespace vox::detail {

/// Largest grid any reader accepts (fit_grid's bound): 2^31 voxels.
inline constexpr std::uint64_t kMaxVolumeVoxels = std::uint64_t{1} << 31;
/// deflate expands at most ~1032:1; a compressed payload of n bytes decodes to at most this.
inline std::uint64_t max_inflated(std::uint64_t n) {
  return 1032 * n + 1024;
}

/// "'text'" with control bytes as '?', at most 40 characters (for error messages).
std::string printable(std::string_view t);
std::string trim(std::string_view s);
std::vector<std::string_view> split_ws(std::string_view s);
bool parse_int(std::string_view t, std::int64_t& x);
bool parse_double(std::string_view t, double& x);
void append_double(std::string& out, double x);  ///< shortest exact representation

/// Validate dims (each in 1..2^31−1, product ≤ kMaxVolumeVoxels) and return the product.
std::uint64_t check_dims(const std::array<std::int64_t, 3>& dims, const Reporter& fail);

/// A double t with t + add == target exactly (searching a few ulps around target − add), so
/// that a reader adding `add` gets `target` back bit for bit; `exact` false if none was found.
double solve_sum(double target, double add, bool& exact);

enum class ZFormat { Zlib, Gzip };
/// Inflate one stream into exactly `out.size()` bytes; the stream must end there and be
/// followed by nothing. IoError for corrupt, short or long data.
void inflate_exact(std::string_view in, unsigned char* out, std::size_t out_size, ZFormat fmt,
                   const Reporter& fail);
std::string deflate_bytes(std::string_view in, ZFormat fmt, const Reporter& fail);

/// Little-endian integer helpers.
template <class T>
void put_le(std::string& s, T v) {
  for (std::size_t b = 0; b < sizeof(T); ++b)
    s.push_back(static_cast<char>((static_cast<std::uint64_t>(v) >> (8 * b)) & 0xff));
}
inline std::uint64_t get_uint(const unsigned char* p, std::size_t bytes, bool big_endian) {
  std::uint64_t v = 0;
  for (std::size_t b = 0; b < bytes; ++b) {
    const std::size_t at = big_endian ? b : bytes - 1 - b;
    v = (v << 8) | p[at];
  }
  return v;
}

}  // namespace vox::detail
