// SPDX-License-Identifier: GPL-3.0-or-later
// DGtal .vol volumes (DGtal io/writers/VolWriter.ih and io/readers/VolReader.ih).
//
// Layout: ASCII header lines "Key: value" ending with a line ".", then one byte per voxel,
// x fastest, raw (Version: 2) or as one zlib stream (Version: 3, RFC 1950 as written by zlib's
// compress() and boost's zlib_compressor; no extra size field). DGtal's reader keeps up to 64
// header fields and ignores keys it does not know; a header line (with its '\n') must be at most
// 127 bytes, and the value starts two bytes after the colon (": "). DGtal's writer puts
// Center-{X,Y,Z} = lower bound + (upper − lower)/2 (integer division) and its reader places the
// domain's lower corner at Center − (size − 1)/2, so libvox writes Center = (n − 1)/2 for its
// 0-based grids, which DGtal reads back as the domain [0, n − 1].
//
// libvox adds three keys: "Vox-Labels: object-id", "Vox-Origin: x y z" and
// "Vox-Voxel-Size: h". Reading is strict: unknown Version, malformed or duplicated fields,
// absurd dimensions, missing or extra data bytes (trailing bytes after the voxels are an
// error, for raw and for compressed data) and bad zlib streams throw IoError.
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>
#include <zlib.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <limits>
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "vox/io/volume.hpp"

#include "detail/reporter.hpp"
#include "vox/core/file.hpp"

namespace vox {
namespace fs = std::filesystem;

namespace {

constexpr std::uint64_t kMaxVoxels = std::uint64_t{1} << 34;
constexpr std::size_t kMaxHeaderLines = 64;  // DGtal's MAX_HEADERNUMLINES

using detail::Reporter;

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

bool parse_int(std::string_view t, std::int64_t& x) {
  const auto [p, ec] = std::from_chars(t.data(), t.data() + t.size(), x);
  return ec == std::errc() && p == t.data() + t.size() && !t.empty();
}

bool parse_double(std::string_view t, double& x) {
  const auto [p, ec] = std::from_chars(t.data(), t.data() + t.size(), x);
  return ec == std::errc() && p == t.data() + t.size() && !t.empty() && std::isfinite(x);
}

void append_double(std::string& out, double x) {
  char buf[32];
  const auto res = std::to_chars(buf, buf + sizeof buf, x);  // shortest exact representation
  out.append(buf, res.ptr);
}

/// Inflate one zlib stream into exactly `out.size()` bytes; the stream must end exactly there
/// and be followed by nothing.
void inflate_exact(std::string_view in, std::vector<unsigned char>& out, const Reporter& fail) {
  z_stream zs{};
  if (inflateInit(&zs) != Z_OK) fail.io("zlib initialisation failed");
  constexpr std::size_t kChunk = std::size_t{1} << 30;  // avail_in/out are 32-bit
  std::size_t in_pos = 0, out_pos = 0;
  int rc = Z_OK;
  while (true) {
    if (zs.avail_in == 0 && in_pos < in.size()) {
      const std::size_t n = std::min(kChunk, in.size() - in_pos);
      zs.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(in.data() + in_pos));
      zs.avail_in = static_cast<uInt>(n);
      in_pos += n;
    }
    if (zs.avail_out == 0 && out_pos < out.size()) {
      const std::size_t n = std::min(kChunk, out.size() - out_pos);
      zs.next_out = out.data() + out_pos;
      zs.avail_out = static_cast<uInt>(n);
      out_pos += n;
    }
    const uLong before_in = zs.total_in, before_out = zs.total_out;
    rc = inflate(&zs, Z_NO_FLUSH);
    if (rc == Z_STREAM_END) break;
    if (rc == Z_NEED_DICT || rc == Z_DATA_ERROR || rc == Z_MEM_ERROR || rc == Z_STREAM_ERROR) {
      const std::string msg = zs.msg ? zs.msg : "error " + std::to_string(rc);
      inflateEnd(&zs);
      fail.io("corrupt compressed data (zlib: " + msg + ")");
    }
    const bool progressed = zs.total_in != before_in || zs.total_out != before_out;
    if (!progressed) {
      const bool out_full = zs.avail_out == 0 && out_pos == out.size();
      const bool in_empty = zs.avail_in == 0 && in_pos == in.size();
      const std::uint64_t got = zs.total_out;
      inflateEnd(&zs);
      if (out_full) {
        fail.io("compressed data holds more than the " + std::to_string(out.size()) +
                " voxels the header declares");
      }
      if (in_empty) {
        fail.io("truncated compressed data: stream ends after " + std::to_string(got) + " of " +
                std::to_string(out.size()) + " voxels");
      }
      fail.io("zlib made no progress");
    }
  }
  const std::uint64_t produced = zs.total_out;
  const std::uint64_t consumed = (in_pos - zs.avail_in);
  inflateEnd(&zs);
  if (produced != out.size()) {
    fail.io("compressed data holds " + std::to_string(produced) + " voxels, the header declares " +
            std::to_string(out.size()));
  }
  if (consumed != in.size()) {
    fail.io(std::to_string(in.size() - consumed) + " unexpected bytes after the compressed data");
  }
}

}  // namespace

void write_vol(const fs::path& path, const Scene& scene, const VolWriteOptions& options) {
  const Reporter fail{path};
  const GridSpec& spec = scene.spec();
  for (int a = 0; a < 3; ++a)
    if (spec.dims[a] <= 0) fail.input("cannot write an empty grid (dims must be > 0)");
  if (static_cast<std::uint64_t>(spec.size()) > kMaxVoxels) fail.input("grid too large for a .vol");
  if (scene.ids.size() != spec.size()) fail.input("id grid size does not match its dims");
  if (!spec.origin.allFinite() || !std::isfinite(spec.h) || spec.h <= 0)
    fail.input("grid origin and voxel size must be finite (and h > 0)");
  std::vector<unsigned char> bytes(spec.size());
  const auto& ids = scene.ids.data();
  for (std::size_t v = 0; v < ids.size(); ++v) {
    if (ids[v] > 255) {
      fail.input("object id " + std::to_string(ids[v]) + " at voxel " + std::to_string(v) +
                 " does not fit a .vol byte (ids must be <= 255)");
    }
    bytes[v] = static_cast<unsigned char>(ids[v]);
  }

  std::string out;
  const char* axes[] = {"X", "Y", "Z"};
  for (int a = 0; a < 3; ++a)
    out += std::string("Center-") + axes[a] + ": " + std::to_string((spec.dims[a] - 1) / 2) + "\n";
  for (int a = 0; a < 3; ++a)
    out += std::string(axes[a]) + ": " + std::to_string(spec.dims[a]) + "\n";
  out += "Voxel-Size: 1\nAlpha-Color: 0\nVoxel-Endian: 0\nInt-Endian: 0123\n";
  out += options.compress ? "Version: 3\n" : "Version: 2\n";
  out += "Vox-Labels: object-id\nVox-Origin: ";
  for (int a = 0; a < 3; ++a) {
    if (a) out += ' ';
    append_double(out, spec.origin[a]);
  }
  out += "\nVox-Voxel-Size: ";
  append_double(out, spec.h);
  out += "\n.\n";

  if (options.compress) {
    uLongf len = compressBound(static_cast<uLong>(bytes.size()));
    std::vector<unsigned char> z(len);
    if (compress2(z.data(), &len, bytes.data(), static_cast<uLong>(bytes.size()),
                  Z_DEFAULT_COMPRESSION) != Z_OK)
      fail.io("zlib compression failed");
    out.append(reinterpret_cast<const char*>(z.data()), len);
  } else {
    out.append(reinterpret_cast<const char*>(bytes.data()), bytes.size());
  }
  write_file_atomic(path, out);
}

Scene read_vol(const fs::path& path) {
  const Reporter fail{path};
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
  if (data.empty()) fail.io("empty file");

  // Header.
  std::map<std::string, std::string> fields;
  std::size_t pos = 0, line_no = 0;
  bool terminated = false;
  while (pos < data.size()) {
    const std::size_t nl = data.find('\n', pos);
    if (nl == std::string::npos) break;
    std::string_view line(data.data() + pos, nl - pos);
    pos = nl + 1;
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    if (line == ".") {
      terminated = true;
      break;
    }
    const std::size_t colon = line.find(':');
    if (colon == std::string_view::npos || colon == 0)
      fail.io("header line " + std::to_string(line_no) +
              " is not 'Key: value': " + printable(line));
    const std::string key = trim(line.substr(0, colon));
    if (fields.count(key)) fail.io("duplicate header field '" + key + "'");
    fields[key] = trim(line.substr(colon + 1));
    if (fields.size() > 4 * kMaxHeaderLines) fail.io("header has too many lines");
  }
  if (!terminated) fail.io("truncated or not a .vol file: no header terminator line '.'");

  auto get = [&](const char* key) -> const std::string& {
    const auto it = fields.find(key);
    if (it == fields.end()) fail.io(std::string("missing header field '") + key + "'");
    return it->second;
  };
  std::array<int, 3> dims{};
  const char* axes[] = {"X", "Y", "Z"};
  for (int a = 0; a < 3; ++a) {
    std::int64_t n = 0;
    const std::string& text = get(axes[a]);
    if (!parse_int(text, n))
      fail.io(std::string("bad number for '") + axes[a] + "': " + printable(text));
    if (n <= 0 || n > std::numeric_limits<int>::max())
      fail.io(std::string("dimension ") + axes[a] + " = " + std::to_string(n) + " out of range");
    dims[a] = static_cast<int>(n);
  }
  const std::uint64_t voxels =
      static_cast<std::uint64_t>(dims[0]) * static_cast<std::uint64_t>(dims[1]);
  if (voxels > kMaxVoxels || voxels * static_cast<std::uint64_t>(dims[2]) > kMaxVoxels) {
    fail.io("absurd dimensions " + std::to_string(dims[0]) + " x " + std::to_string(dims[1]) +
            " x " + std::to_string(dims[2]) + " (more than 2^34 voxels)");
  }
  const std::uint64_t total = voxels * static_cast<std::uint64_t>(dims[2]);
  const std::string& version = get("Version");
  if (version != "2" && version != "3")
    fail.io("unsupported .vol Version " + printable(version) + " (expected 2 or 3)");
  if (fields.count("Voxel-Size")) {
    std::int64_t vs = 0;
    if (!parse_int(fields["Voxel-Size"], vs) || vs != 1)
      fail.io("unsupported Voxel-Size " + printable(fields["Voxel-Size"]) + " (expected 1 byte)");
  }
  if (fields.count("Vox-Labels") && fields["Vox-Labels"] != "object-id")
    fail.io("unsupported Vox-Labels " + printable(fields["Vox-Labels"]) + " (expected object-id)");

  GridSpec spec;
  spec.dims = dims;
  if (fields.count("Vox-Origin")) {
    const std::string& text = fields["Vox-Origin"];
    std::string_view rest(text);
    for (int a = 0; a < 3; ++a) {
      while (!rest.empty() && rest.front() == ' ') rest.remove_prefix(1);
      const std::size_t end = std::min(rest.find(' '), rest.size());
      if (!parse_double(rest.substr(0, end), spec.origin[a]))
        fail.io("bad Vox-Origin " + printable(text) + " (expected three finite numbers)");
      rest.remove_prefix(end);
    }
    if (!trim(rest).empty())
      fail.io("bad Vox-Origin " + printable(text) + " (expected three numbers)");
  } else if (fields.count("Center-X")) {
    // A DGtal file: its domain's lower corner is Center − (size − 1)/2 (DGtal's VolReader;
    // it looks at Center-Y/Z only when Center-X is present, and takes missing ones as 0).
    for (int a = 0; a < 3; ++a) {
      const std::string key = std::string("Center-") + axes[a];
      std::int64_t c = 0;
      if (fields.count(key) && !parse_int(fields[key], c))
        fail.io("bad number for '" + key + "': " + printable(fields[key]));
      spec.origin[a] = static_cast<double>(c - (dims[a] - 1) / 2);
    }
  }
  if (fields.count("Vox-Voxel-Size")) {
    if (!parse_double(fields["Vox-Voxel-Size"], spec.h) || spec.h <= 0)
      fail.io("bad Vox-Voxel-Size " + printable(fields["Vox-Voxel-Size"]));
  }

  // Data.
  const std::string_view payload(data.data() + pos, data.size() - pos);
  std::vector<unsigned char> bytes;
  if (version == "2") {
    if (payload.size() < total) {
      fail.io("truncated data: the header declares " + std::to_string(total) +
              " voxels, the file holds " + std::to_string(payload.size()) + " bytes");
    }
    if (payload.size() > total) {
      fail.io(std::to_string(payload.size() - total) + " unexpected bytes after the " +
              std::to_string(total) + " voxels");
    }
    bytes.assign(payload.begin(), payload.end());
  } else {
    if (payload.empty()) fail.io("truncated data: no compressed voxels after the header");
    bytes.resize(static_cast<std::size_t>(total));
    inflate_exact(payload, bytes, fail);
  }

  Scene scene;
  scene.ids = IdGrid(spec, 0);
  auto& ids = scene.ids.data();
  for (std::size_t v = 0; v < bytes.size(); ++v) ids[v] = bytes[v];
  scene.recount();
  return scene;
}

}  // namespace vox
