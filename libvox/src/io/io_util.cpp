// SPDX-License-Identifier: GPL-3.0-or-later
#include "io/io_util.hpp"

#include <zlib.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>

namespace vox::detail {

namespace fs = std::filesystem;

std::string read_file_bytes(const fs::path& path, const Reporter& fail) {
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  if (!fs::exists(st)) fail.io("no such file");
  if (fs::is_directory(st)) fail.io("is a directory, not a file");
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) fail.io(std::string("cannot open: ") + std::strerror(errno));
  const std::streamoff file_size = in.tellg();
  if (file_size < 0) fail.io("cannot determine the file size");
  std::string data(static_cast<std::size_t>(file_size), '\0');
  in.seekg(0);
  if (file_size > 0 && !in.read(data.data(), file_size)) fail.io("read error");
  return data;
}

std::string printable(std::string_view t) {
  std::string s(t.substr(0, 40));
  for (char& c : s)
    if (static_cast<unsigned char>(c) < 32 || static_cast<unsigned char>(c) > 126) c = '?';
  return "'" + s + (t.size() > 40 ? "...'" : "'");
}

std::string trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r'))
    s.remove_suffix(1);
  return std::string(s);
}

std::vector<std::string_view> split_ws(std::string_view s) {
  std::vector<std::string_view> out;
  std::size_t p = 0;
  while (p < s.size()) {
    while (p < s.size() && (s[p] == ' ' || s[p] == '\t' || s[p] == '\r' || s[p] == '\n')) ++p;
    const std::size_t b = p;
    while (p < s.size() && !(s[p] == ' ' || s[p] == '\t' || s[p] == '\r' || s[p] == '\n')) ++p;
    if (p > b) out.push_back(s.substr(b, p - b));
  }
  return out;
}

bool parse_int(std::string_view t, std::int64_t& x) {
  if (!t.empty() && t.front() == '+') t.remove_prefix(1);
  const auto [p, ec] = std::from_chars(t.data(), t.data() + t.size(), x);
  return ec == std::errc() && p == t.data() + t.size() && !t.empty();
}

bool parse_double(std::string_view t, double& x) {
  if (!t.empty() && t.front() == '+') t.remove_prefix(1);
  const auto [p, ec] = std::from_chars(t.data(), t.data() + t.size(), x);
  return ec == std::errc() && p == t.data() + t.size() && !t.empty() && std::isfinite(x);
}

void append_double(std::string& out, double x) {
  char buf[32];
  const auto res = std::to_chars(buf, buf + sizeof buf, x);
  out.append(buf, res.ptr);
}

std::uint64_t check_dims(const std::array<std::int64_t, 3>& dims, const Reporter& fail) {
  const char* axes = "xyz";
  for (int a = 0; a < 3; ++a)
    if (dims[a] <= 0 || dims[a] > std::numeric_limits<int>::max())
      fail.io(std::string("dimension ") + axes[a] + " = " + std::to_string(dims[a]) +
              " out of range");
  const std::uint64_t xy =
      static_cast<std::uint64_t>(dims[0]) * static_cast<std::uint64_t>(dims[1]);
  if (xy > kMaxVolumeVoxels || xy * static_cast<std::uint64_t>(dims[2]) > kMaxVolumeVoxels)
    fail.io("absurd dimensions " + std::to_string(dims[0]) + " x " + std::to_string(dims[1]) +
            " x " + std::to_string(dims[2]) + " (more than 2^31 voxels)");
  return xy * static_cast<std::uint64_t>(dims[2]);
}

double solve_sum(double target, double add, bool& exact) {
  double t = target - add;
  for (int step = 0; step < 16; ++step) {
    if (t + add == target) {
      exact = true;
      return t;
    }
    t = (t + add < target) ? std::nextafter(t, INFINITY) : std::nextafter(t, -INFINITY);
  }
  exact = false;
  return target - add;
}

void inflate_exact(std::string_view in, unsigned char* out, std::size_t out_size, ZFormat fmt,
                   const Reporter& fail) {
  z_stream zs{};
  if (inflateInit2(&zs, fmt == ZFormat::Gzip ? 16 + MAX_WBITS : MAX_WBITS) != Z_OK)
    fail.io("zlib initialisation failed");
  constexpr std::size_t kChunk = std::size_t{1} << 30;  // avail_in/out are 32-bit
  std::size_t in_pos = 0, out_pos = 0;
  const char* what = fmt == ZFormat::Gzip ? "gzip" : "zlib";
  while (true) {
    if (zs.avail_in == 0 && in_pos < in.size()) {
      const std::size_t n = std::min(kChunk, in.size() - in_pos);
      zs.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(in.data() + in_pos));
      zs.avail_in = static_cast<uInt>(n);
      in_pos += n;
    }
    if (zs.avail_out == 0 && out_pos < out_size) {
      const std::size_t n = std::min(kChunk, out_size - out_pos);
      zs.next_out = out + out_pos;
      zs.avail_out = static_cast<uInt>(n);
      out_pos += n;
    }
    const uLong before_in = zs.total_in, before_out = zs.total_out;
    const int rc = inflate(&zs, Z_NO_FLUSH);
    if (rc == Z_STREAM_END) break;
    if (rc == Z_NEED_DICT || rc == Z_DATA_ERROR || rc == Z_MEM_ERROR || rc == Z_STREAM_ERROR) {
      const std::string msg = zs.msg ? zs.msg : "error " + std::to_string(rc);
      inflateEnd(&zs);
      fail.io(std::string("corrupt compressed data (") + what + ": " + msg + ")");
    }
    const bool progressed = zs.total_in != before_in || zs.total_out != before_out;
    if (!progressed) {
      const bool out_full = zs.avail_out == 0 && out_pos == out_size;
      const bool in_empty = zs.avail_in == 0 && in_pos == in.size();
      const std::uint64_t got = zs.total_out;
      inflateEnd(&zs);
      if (out_full)
        fail.io("compressed data holds more than the " + std::to_string(out_size) +
                " bytes the header declares");
      if (in_empty)
        fail.io("truncated compressed data: stream ends after " + std::to_string(got) + " of " +
                std::to_string(out_size) + " bytes");
      fail.io(std::string(what) + " made no progress");
    }
  }
  const std::uint64_t produced = zs.total_out;
  const std::uint64_t consumed = in_pos - zs.avail_in;
  inflateEnd(&zs);
  if (produced != out_size)
    fail.io("compressed data holds " + std::to_string(produced) + " bytes, the header declares " +
            std::to_string(out_size));
  if (consumed != in.size())
    fail.io(std::to_string(in.size() - consumed) + " unexpected bytes after the compressed data");
}

std::string deflate_bytes(std::string_view in, ZFormat fmt, const Reporter& fail) {
  z_stream zs{};
  if (deflateInit2(&zs, Z_DEFAULT_COMPRESSION, Z_DEFLATED,
                   fmt == ZFormat::Gzip ? 16 + MAX_WBITS : MAX_WBITS, 8,
                   Z_DEFAULT_STRATEGY) != Z_OK)
    fail.io("zlib initialisation failed");
  std::string out;
  constexpr std::size_t kChunk = std::size_t{1} << 30;
  std::size_t in_pos = 0;
  char buf[1 << 16];
  int rc = Z_OK;
  do {
    if (zs.avail_in == 0 && in_pos < in.size()) {
      const std::size_t n = std::min(kChunk, in.size() - in_pos);
      zs.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(in.data() + in_pos));
      zs.avail_in = static_cast<uInt>(n);
      in_pos += n;
    }
    zs.next_out = reinterpret_cast<Bytef*>(buf);
    zs.avail_out = sizeof buf;
    rc = deflate(&zs, in_pos == in.size() ? Z_FINISH : Z_NO_FLUSH);
    if (rc == Z_STREAM_ERROR) {
      deflateEnd(&zs);
      fail.io("zlib compression failed");
    }
    out.append(buf, sizeof buf - zs.avail_out);
  } while (rc != Z_STREAM_END);
  deflateEnd(&zs);
  return out;
}

}  // namespace vox::detail
