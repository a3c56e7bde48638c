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
// libvox adds three keys: "Vox-Labels: object-id|class", "Vox-Origin: x y z" and
// "Vox-Voxel-Size: h". Reading is strict: unknown Version, malformed or duplicated fields,
// absurd dimensions, missing or extra data bytes (trailing bytes after the voxels are an
// error, for raw and for compressed data) and bad zlib streams throw IoError.
#include <zlib.h>

#include <algorithm>
#include <bit>
#include <array>
#include <cmath>
#include <cstdint>
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "io/io_util.hpp"
#include "io/volume_formats.hpp"
#include "vox/core/file.hpp"
#include "vox/core/progress.hpp"
#include "vox/io/volume.hpp"

namespace vox {
namespace fs = std::filesystem;

namespace detail {

namespace {
constexpr std::size_t kMaxHeaderLines = 64;  // DGtal's MAX_HEADERNUMLINES
}  // namespace

namespace {

/// The header: every line up to and including ".".
std::string vol_header(const GridSpec& spec, VolumeLabels labels, bool compress) {
  std::string out;
  const char* axes[] = {"X", "Y", "Z"};
  for (int a = 0; a < 3; ++a)
    out += std::string("Center-") + axes[a] + ": " + std::to_string((spec.dims[a] - 1) / 2) + "\n";
  for (int a = 0; a < 3; ++a)
    out += std::string(axes[a]) + ": " + std::to_string(spec.dims[a]) + "\n";
  out += "Voxel-Size: 1\nAlpha-Color: 0\nVoxel-Endian: 0\nInt-Endian: 0123\n";
  out += compress ? "Version: 3\n" : "Version: 2\n";
  out += std::string("Vox-Labels: ") + labels_name(labels) + "\nVox-Origin: ";
  for (int a = 0; a < 3; ++a) {
    if (a) out += ' ';
    append_double(out, spec.origin[a]);
  }
  out += "\nVox-Voxel-Size: ";
  append_double(out, spec.h);
  out += "\n.\n";
  return out;
}

}  // namespace

std::string format_vol(const VoxelValues& v, bool compress, const Reporter& fail) {
  std::string bytes(v.values.size(), '\0');
  for (std::size_t n = 0; n < v.values.size(); ++n) {
    if (v.values[n] > 255)
      fail.input("object id " + std::to_string(v.values[n]) + " at voxel " + std::to_string(n) +
                 " does not fit a .vol byte (ids must be <= 255)");
    bytes[n] = static_cast<char>(v.values[n]);
  }
  std::string out = vol_header(v.spec, v.labels, compress);
  out += compress ? deflate_bytes(bytes, ZFormat::Zlib, fail) : bytes;
  return out;
}

VoxelValues parse_vol(std::string_view data, const Reporter& fail) {
  if (data.empty()) fail.io("empty file");
  std::map<std::string, std::string> fields;
  std::size_t pos = 0, line_no = 0;
  bool terminated = false;
  while (pos < data.size()) {
    const std::size_t nl = data.find('\n', pos);
    if (nl == std::string_view::npos) break;
    std::string_view line = data.substr(pos, nl - pos);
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
  std::array<std::int64_t, 3> dims{};
  const char* axes[] = {"X", "Y", "Z"};
  for (int a = 0; a < 3; ++a) {
    const std::string& text = get(axes[a]);
    if (!parse_int(text, dims[a]))
      fail.io(std::string("bad number for '") + axes[a] + "': " + printable(text));
  }
  const std::uint64_t total = check_dims(dims, fail);
  const std::string& version = get("Version");
  if (version != "2" && version != "3")
    fail.io("unsupported .vol Version " + printable(version) + " (expected 2 or 3)");
  if (fields.count("Voxel-Size")) {
    std::int64_t vs = 0;
    if (!parse_int(fields["Voxel-Size"], vs) || vs != 1)
      fail.io("unsupported Voxel-Size " + printable(fields["Voxel-Size"]) + " (expected 1 byte)");
  }
  VoxelValues out;
  if (fields.count("Vox-Labels") && !parse_labels_name(fields["Vox-Labels"], out.labels))
    fail.io("unsupported Vox-Labels " + printable(fields["Vox-Labels"]) +
            " (expected object-id or class)");

  GridSpec& spec = out.spec;
  for (int a = 0; a < 3; ++a) spec.dims[a] = static_cast<int>(dims[a]);
  if (fields.count("Vox-Origin")) {
    const std::string& text = fields["Vox-Origin"];
    const auto parts = split_ws(text);
    if (parts.size() != 3)
      fail.io("bad Vox-Origin " + printable(text) + " (expected three numbers)");
    for (int a = 0; a < 3; ++a)
      if (!parse_double(parts[a], spec.origin[a]))
        fail.io("bad Vox-Origin " + printable(text) + " (expected three finite numbers)");
  } else if (fields.count("Center-X")) {
    // A DGtal file: its domain's lower corner is Center − (size − 1)/2 (DGtal's VolReader;
    // it looks at Center-Y/Z only when Center-X is present, and takes missing ones as 0).
    for (int a = 0; a < 3; ++a) {
      const std::string key = std::string("Center-") + axes[a];
      std::int64_t c = 0;
      if (fields.count(key) && (!parse_int(fields[key], c) || c < -(std::int64_t{1} << 40) ||
                                c > (std::int64_t{1} << 40)))
        fail.io("bad number for '" + key + "': " + printable(fields[key]));
      spec.origin[a] = static_cast<double>(c - (dims[a] - 1) / 2);
    }
  }
  if (fields.count("Vox-Voxel-Size")) {
    if (!parse_double(fields["Vox-Voxel-Size"], spec.h) || spec.h <= 0)
      fail.io("bad Vox-Voxel-Size " + printable(fields["Vox-Voxel-Size"]));
  }

  const std::string_view payload = data.substr(pos);
  std::vector<unsigned char> bytes;
  if (version == "2") {
    if (payload.size() < total)
      fail.io("truncated data: the header declares " + std::to_string(total) +
              " voxels, the file holds " + std::to_string(payload.size()) + " bytes");
    if (payload.size() > total)
      fail.io(std::to_string(payload.size() - total) + " unexpected bytes after the " +
              std::to_string(total) + " voxels");
    bytes.assign(payload.begin(), payload.end());
  } else {
    if (payload.empty()) fail.io("truncated data: no compressed voxels after the header");
    if (total > max_inflated(payload.size()))
      fail.io("truncated compressed data: " + std::to_string(payload.size()) +
              " bytes cannot hold the " + std::to_string(total) + " voxels the header declares");
    bytes.resize(static_cast<std::size_t>(total));
    inflate_exact(payload, bytes.data(), bytes.size(), ZFormat::Zlib, fail);
  }
  out.values.assign(bytes.begin(), bytes.end());
  return out;
}

}  // namespace detail

void write_vol(const fs::path& path, const Scene& scene, const VolWriteOptions& options) {
  write_volume(path, scene, {.compress = options.compress}, VolumeFormat::Vol);
}

void write_vol(const fs::path& path, const PackedScene& scene, const VolWriteOptions& options) {
  const detail::Reporter fail{path};
  const GridSpec& spec = scene.spec;
  for (int a = 0; a < 3; ++a)
    if (spec.dims[a] <= 0) fail.input("cannot write an empty grid (dims must be > 0)");
  if (static_cast<std::uint64_t>(spec.size()) > detail::kMaxVolumeVoxels)
    fail.input("grid too large (more than 2^31 voxels)");
  if (!spec.origin.allFinite() || !std::isfinite(spec.h) || spec.h <= 0)
    fail.input("grid origin and voxel size must be finite (and h > 0)");
  for (const auto& o : scene.objects)
    if (o.info.id > 255 && o.bits.count())
      fail.input("object id " + std::to_string(o.info.id) +
                 " does not fit a .vol byte (ids must be <= 255)");
  AtomicFileWriter file(path);
  file.append(detail::vol_header(spec, VolumeLabels::ObjectId, options.compress));
  z_stream zs{};
  if (options.compress && deflateInit(&zs, Z_DEFAULT_COMPRESSION) != Z_OK)
    fail.io("zlib initialisation failed");
  const std::size_t nx = static_cast<std::size_t>(spec.dims[0]);
  const std::size_t sxy = nx * static_cast<std::size_t>(spec.dims[1]);
  std::string slice(sxy, '\0'), out;
  std::vector<char> buf(1 << 16);
  ProgressScope progress("write volume", static_cast<std::uint64_t>(spec.dims[2]));
  for (int k = 0; k < spec.dims[2]; ++k) {
    std::fill(slice.begin(), slice.end(), '\0');
    for (const auto& o : scene.objects) {
      const BoxBits& b = o.bits;
      if (k < b.lo().k || k >= b.hi().k) continue;
      for (int j = 0; j < b.dims()[1]; ++j) {
        const std::uint64_t* row = b.row(j, k - b.lo().k);
        char* dst = slice.data() + static_cast<std::size_t>(b.lo().j + j) * nx + b.lo().i;
        for (std::size_t w = 0; w < b.words_per_row(); ++w)
          for (std::uint64_t x = row[w]; x; x &= x - 1)
            dst[w * 64 + static_cast<std::size_t>(std::countr_zero(x))] =
                static_cast<char>(o.info.id);
      }
    }
    if (!options.compress) {
      file.append(slice);
      progress.advance();
      continue;
    }
    const bool last = k + 1 == spec.dims[2];
    zs.next_in = reinterpret_cast<Bytef*>(slice.data());
    zs.avail_in = static_cast<uInt>(slice.size());
    int rc = Z_OK;
    do {
      zs.next_out = reinterpret_cast<Bytef*>(buf.data());
      zs.avail_out = static_cast<uInt>(buf.size());
      rc = deflate(&zs, last ? Z_FINISH : Z_NO_FLUSH);
      if (rc == Z_STREAM_ERROR) {
        deflateEnd(&zs);
        fail.io("zlib compression failed");
      }
      file.append(std::string_view(buf.data(), buf.size() - zs.avail_out));
    } while (zs.avail_out == 0 || (last && rc != Z_STREAM_END));
    progress.advance();
  }
  if (options.compress) deflateEnd(&zs);
  file.commit();
}

Scene read_vol(const fs::path& path) {
  const detail::Reporter fail{path};
  return std::move(
      parse_volume(detail::read_file_bytes(path, fail), VolumeFormat::Vol, path).scene);
}

}  // namespace vox
