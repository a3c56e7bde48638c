// SPDX-License-Identifier: GPL-3.0-or-later
// .binvox (Patrick Min's binvox; format by Michael Kazhdan): ASCII header lines
//   #binvox 1            (2: values up to 255 instead of 0/1)
//   dim D D D            (a cube: the three must be equal)
//   translate tx ty tz   (optional)
//   scale s              (optional)
//   data
// then run-length pairs of bytes (value, count), count 1..255, covering D^3 voxels in the
// order index = x·D² + z·D + y: y runs fastest, then z, then x. Voxel (x, y, z) is libvox's
// (i, j, k); its centre is translate + scale·((x, y, z) + ½)/D, so h = scale/D and
// origin = translate + h/2.
#include <algorithm>
#include <cmath>

#include "io/io_util.hpp"
#include "io/volume_formats.hpp"

namespace vox::detail {

std::string format_binvox(const VoxelValues& v, std::vector<std::string>& notes,
                          const Reporter& fail) {
  const GridSpec& s = v.spec;
  const int d = std::max({s.dims[0], s.dims[1], s.dims[2]});
  if (static_cast<std::uint64_t>(d) * d * d > kMaxVolumeVoxels)
    fail.input("grid too large for a binvox cube (" + std::to_string(d) + "^3 voxels)");
  const std::uint16_t maxv = max_value(v);
  if (maxv > 255)
    fail.input("object id " + std::to_string(maxv) + " does not fit binvox (ids must be <= 255)");
  if (v.labels == VolumeLabels::Class)
    fail.input("binvox cannot hold class labels (its values are occupancy or ids)");
  const int version = maxv > 1 ? 2 : 1;
  if (version == 2)
    notes.push_back(
        "binvox: several objects, written as version 2 (values = ids); "
        "version-1-only readers will refuse it");
  if (s.dims[0] != d || s.dims[1] != d || s.dims[2] != d)
    notes.push_back("binvox grids are cubes: padded " + std::to_string(s.dims[0]) + "x" +
                    std::to_string(s.dims[1]) + "x" + std::to_string(s.dims[2]) +
                    " with empty voxels to " + std::to_string(d) + "^3");
  // Choose scale and translate so that reading gives back h and origin bit for bit.
  double scale = s.h * d;
  for (int step = 0; step < 16 && scale / d != s.h; ++step)
    scale = scale / d < s.h ? std::nextafter(scale, INFINITY) : std::nextafter(scale, -INFINITY);
  const double h = scale / d;
  bool exact = h == s.h;
  std::string out = "#binvox " + std::to_string(version) + "\ndim " + std::to_string(d) + " " +
                    std::to_string(d) + " " + std::to_string(d) + "\ntranslate";
  for (int a = 0; a < 3; ++a) {
    bool ok = false;
    const double t = solve_sum(s.origin[a], 0.5 * h, ok);
    exact = exact && ok;
    out += ' ';
    append_double(out, t);
  }
  out += "\nscale ";
  append_double(out, scale);
  out += "\ndata\n";
  if (!exact) notes.push_back("binvox: origin or voxel size rounded by a few ulps");
  // Run-length encode in binvox order.
  int value = -1, count = 0;
  auto flush = [&] {
    if (count) {
      out.push_back(static_cast<char>(value));
      out.push_back(static_cast<char>(count));
    }
  };
  for (int x = 0; x < d; ++x)
    for (int z = 0; z < d; ++z)
      for (int y = 0; y < d; ++y) {
        const bool in = x < s.dims[0] && y < s.dims[1] && z < s.dims[2];
        const int val = in ? v.values[s.linear({x, y, z})] : 0;
        if (val == value && count < 255) {
          ++count;
        } else {
          flush();
          value = val;
          count = 1;
        }
      }
  flush();
  return out;
}

VoxelValues parse_binvox(std::string_view data, const Reporter& fail) {
  if (data.empty()) fail.io("empty file");
  std::size_t pos = 0;
  auto next_line = [&](std::string_view& line) {
    const std::size_t nl = data.find('\n', pos);
    if (nl == std::string_view::npos || nl - pos > 256) return false;
    line = data.substr(pos, nl - pos);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    pos = nl + 1;
    return true;
  };
  std::string_view line;
  if (!next_line(line) || line.substr(0, 7) != "#binvox")
    fail.io("not a binvox file (first line must be '#binvox 1')");
  const auto magic = split_ws(line.substr(7));
  std::int64_t version = 0;
  if (magic.size() != 1 || !parse_int(magic[0], version) || (version != 1 && version != 2))
    fail.io("unsupported binvox version " + printable(line) + " (expected 1 or 2)");
  VoxelValues out;
  std::int64_t d = 0;
  bool have_dim = false, have_translate = false, have_scale = false, have_data = false;
  double translate[3] = {0, 0, 0}, scale = 1;
  for (int lines = 0; lines < 32 && next_line(line); ++lines) {
    const auto w = split_ws(line);
    if (w.empty()) continue;
    if (w[0] == "data" && w.size() == 1) {
      have_data = true;
      break;
    }
    if (w[0] == "dim") {
      if (have_dim) fail.io("duplicate 'dim' line");
      std::array<std::int64_t, 3> dims{};
      if (w.size() != 4 || !parse_int(w[1], dims[0]) || !parse_int(w[2], dims[1]) ||
          !parse_int(w[3], dims[2]))
        fail.io("bad 'dim' line " + printable(line) + " (expected 'dim D D D')");
      check_dims(dims, fail);
      if (dims[0] != dims[1] || dims[1] != dims[2])
        fail.io("binvox dims " + printable(line) +
                " are not equal (the format is defined for cubes only)");
      d = dims[0];
      have_dim = true;
    } else if (w[0] == "translate") {
      if (have_translate) fail.io("duplicate 'translate' line");
      if (w.size() != 4 || !parse_double(w[1], translate[0]) || !parse_double(w[2], translate[1]) ||
          !parse_double(w[3], translate[2]))
        fail.io("bad 'translate' line " + printable(line));
      have_translate = true;
    } else if (w[0] == "scale") {
      if (have_scale) fail.io("duplicate 'scale' line");
      if (w.size() != 2 || !parse_double(w[1], scale) || scale <= 0)
        fail.io("bad 'scale' line " + printable(line) + " (expected a positive number)");
      have_scale = true;
    } else {
      fail.io("unknown binvox header line " + printable(line));
    }
  }
  if (!have_data) fail.io("truncated header: no 'data' line");
  if (!have_dim) fail.io("missing 'dim' line");
  if (!have_translate || !have_scale)
    out.notes.push_back("binvox without translate/scale: the grid is the unit cube [0,1]^3");
  const std::uint64_t total = static_cast<std::uint64_t>(d) * d * d;
  const std::string_view payload = data.substr(pos);
  if (payload.size() % 2)
    fail.io("odd number of data bytes (the data are (value, count) pairs): truncated?");
  if (total > 255 * (payload.size() / 2))
    fail.io("truncated data: " + std::to_string(payload.size() / 2) + " runs cannot cover the " +
            std::to_string(total) + " voxels of dim " + std::to_string(d));
  GridSpec& spec = out.spec;
  const int n = static_cast<int>(d);
  spec.dims = {n, n, n};
  spec.h = scale / static_cast<double>(d);
  if (!(spec.h > 0) || !std::isfinite(spec.h)) fail.io("scale gives a zero voxel size");
  for (int a = 0; a < 3; ++a) spec.origin[a] = translate[a] + 0.5 * spec.h;
  out.values.assign(total, 0);
  std::uint64_t filled = 0;
  const auto* p = reinterpret_cast<const unsigned char*>(payload.data());
  const std::size_t nd = static_cast<std::size_t>(d);
  for (std::size_t r = 0; r + 1 < payload.size(); r += 2) {
    const unsigned value = p[r], count = p[r + 1];
    if (count == 0) fail.io("run " + std::to_string(r / 2) + " has length 0 (corrupt data)");
    if (version == 1 && value > 1)
      fail.io("value " + std::to_string(value) + " in a version 1 file (only 0 and 1)");
    if (filled + count > total)
      fail.io("runs cover more than the " + std::to_string(total) + " voxels of dim " +
              std::to_string(d) + " (" + std::to_string(payload.size() - r - 2) +
              " bytes left over)");
    if (value) {
      for (unsigned c = 0; c < count; ++c) {
        const std::uint64_t idx = filled + c;
        const std::size_t y = idx % nd, z = (idx / nd) % nd, x = idx / (nd * nd);
        out.values[x + nd * (y + nd * z)] = static_cast<std::uint16_t>(value);
      }
    }
    filled += count;
  }
  if (filled != total)
    fail.io("truncated data: runs cover " + std::to_string(filled) + " of " +
            std::to_string(total) + " voxels");
  return out;
}

}  // namespace vox::detail
