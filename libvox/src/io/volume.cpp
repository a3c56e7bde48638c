// SPDX-License-Identifier: GPL-3.0-or-later
// Volume files: format detection, the Scene <-> value-grid conversion shared by every format,
// and the read/write entry points.
#include <algorithm>
#include <cctype>
#include <cmath>
#include <fstream>

#include "io/io_util.hpp"
#include "io/volume_formats.hpp"
#include "vox/core/file.hpp"
#include "vox/core/progress.hpp"
#include "vox/io/volume.hpp"

namespace vox {
namespace fs = std::filesystem;

namespace detail {

const char* labels_name(VolumeLabels l) {
  return l == VolumeLabels::Class ? "class" : "object-id";
}

bool parse_labels_name(std::string_view s, VolumeLabels& l) {
  if (s == "object-id")
    l = VolumeLabels::ObjectId;
  else if (s == "class")
    l = VolumeLabels::Class;
  else
    return false;
  return true;
}

std::uint16_t max_value(const VoxelValues& v) {
  std::uint16_t m = 0;
  for (std::uint16_t x : v.values) m = std::max(m, x);
  return m;
}

namespace {

Volume to_volume(VoxelValues&& v, VolumeFormat format, const Reporter& fail) {
  Volume out;
  out.format = format;
  out.notes = std::move(v.notes);
  if (!std::isfinite(v.spec.h) || v.spec.h <= 0 || !v.spec.origin.allFinite())
    fail.io("voxel size and origin must be finite (and the voxel size > 0)");
  if (v.values.size() != v.spec.size()) fail.io("internal: value count does not match the dims");
  out.scene.ids = IdGrid(v.spec, 0);
  auto& ids = out.scene.ids.data();
  auto check_classes = [&](const std::vector<std::uint8_t>& c, const char* what) {
    Grid3<Label> g(v.spec, Label::Empty);
    for (std::size_t n = 0; n < c.size(); ++n) {
      if (c[n] > 2)
        fail.io(std::string(what) + " value " + std::to_string(c[n]) + " at voxel " +
                std::to_string(n) + " is not a class (0 empty, 1 surface, 2 inside)");
      g[n] = static_cast<Label>(c[n]);
    }
    return g;
  };
  if (v.labels == VolumeLabels::Class) {
    std::vector<std::uint8_t> c(v.values.size());
    for (std::size_t n = 0; n < c.size(); ++n) {
      if (v.values[n] > 2)
        fail.io("class value " + std::to_string(v.values[n]) + " at voxel " + std::to_string(n) +
                " is not a class (0 empty, 1 surface, 2 inside)");
      c[n] = static_cast<std::uint8_t>(v.values[n]);
      ids[n] = c[n] ? 1 : 0;
    }
    out.classes = check_classes(c, "class");
    out.notes.push_back("class labels: all non-empty voxels form object 1");
  } else {
    std::copy(v.values.begin(), v.values.end(), ids.begin());
    if (v.classes) {
      if (v.classes->size() != ids.size()) fail.io("label array size does not match the dims");
      out.classes = check_classes(*v.classes, "label");
      for (std::size_t n = 0; n < ids.size(); ++n)
        if ((ids[n] != 0) != ((*v.classes)[n] != 0))
          fail.io("label array disagrees with the object array at voxel " + std::to_string(n) +
                  " (empty in one, not in the other)");
    }
  }
  out.scene.recount();
  return out;
}

std::string lower_ext(const fs::path& p) {
  std::string e = p.extension().string();
  std::transform(e.begin(), e.end(), e.begin(), [](unsigned char c) { return std::tolower(c); });
  return e;
}

fs::path sidecar_of(const fs::path& raw) {
  return fs::path(raw.string() + ".json");
}

}  // namespace
}  // namespace detail

std::string to_string(VolumeFormat f) {
  switch (f) {
    case VolumeFormat::Vol:
      return "vol";
    case VolumeFormat::Binvox:
      return "binvox";
    case VolumeFormat::Nrrd:
      return "nrrd";
    case VolumeFormat::Vti:
      return "vti";
    case VolumeFormat::Raw:
      return "raw";
  }
  return "?";
}

const std::vector<VolumeFormat>& volume_formats() {
  static const std::vector<VolumeFormat> all = {VolumeFormat::Vol, VolumeFormat::Binvox,
                                                VolumeFormat::Nrrd, VolumeFormat::Vti,
                                                VolumeFormat::Raw};
  return all;
}

std::string volume_extension(VolumeFormat f) {
  std::string e = ".";
  e += to_string(f);  // an append: GCC 12 warns falsely (-Wrestrict) on "." + string
  return e;
}

std::vector<std::string> volume_extensions() {
  std::vector<std::string> out;
  for (VolumeFormat f : volume_formats()) out.push_back(volume_extension(f));
  return out;
}

bool volume_format_compresses(VolumeFormat f) {
  return f == VolumeFormat::Vol || f == VolumeFormat::Nrrd || f == VolumeFormat::Vti;
}

std::optional<VolumeFormat> volume_format_from_extension(const fs::path& path) {
  const std::string e = detail::lower_ext(path);
  for (VolumeFormat f : volume_formats())
    if (e == volume_extension(f)) return f;
  return std::nullopt;
}

std::optional<VolumeFormat> volume_format_from_magic(std::string_view head) {
  auto starts = [&](std::string_view m) { return head.substr(0, m.size()) == m; };
  if (starts("#binvox")) return VolumeFormat::Binvox;
  if (starts("NRRD000")) return VolumeFormat::Nrrd;
  if (starts("<VTKFile")) return VolumeFormat::Vti;
  if (starts("<?xml") && head.find("<VTKFile") != std::string_view::npos &&
      head.find("ImageData") != std::string_view::npos)
    return VolumeFormat::Vti;
  if (starts("Center-X:") || starts("X:")) return VolumeFormat::Vol;
  return std::nullopt;
}

std::optional<VolumeFormat> detect_volume_format(const fs::path& path) {
  if (auto f = volume_format_from_extension(path)) return f;
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) return std::nullopt;
  std::ifstream in(path, std::ios::binary);
  std::string head(512, '\0');
  in.read(head.data(), static_cast<std::streamsize>(head.size()));
  head.resize(static_cast<std::size_t>(in.gcount()));
  return volume_format_from_magic(head);
}

Volume parse_volume(std::string_view bytes, VolumeFormat format, const fs::path& name,
                    std::string_view sidecar) {
  const detail::Reporter fail{name};
  detail::VoxelValues v;
  switch (format) {
    case VolumeFormat::Vol:
      v = detail::parse_vol(bytes, fail);
      break;
    case VolumeFormat::Binvox:
      v = detail::parse_binvox(bytes, fail);
      break;
    case VolumeFormat::Nrrd:
      v = detail::parse_nrrd(bytes, fail);
      break;
    case VolumeFormat::Vti:
      v = detail::parse_vti(bytes, fail);
      break;
    case VolumeFormat::Raw:
      v = detail::parse_raw(bytes, sidecar, fail);
      break;
  }
  return detail::to_volume(std::move(v), format, fail);
}

Volume read_volume(const fs::path& path) {
  const detail::Reporter fail{path};
  const auto format = detect_volume_format(path);
  if (!format) {
    std::error_code ec;
    if (!fs::exists(path, ec)) fail.io("no such file");
    fail.io("not a volume file (known: .vol, .binvox, .nrrd, .vti, .raw with .raw.json)");
  }
  if (*format == VolumeFormat::Raw) {
    const fs::path side = detail::sidecar_of(path);
    std::error_code ec;
    if (!fs::exists(side, ec)) fail.io("raw volume without its header " + side.filename().string());
    const std::string header = detail::read_file_bytes(side, detail::Reporter{side});
    ProgressScope progress("read volume", 2);  // phases: the bytes, the parse
    const std::string bytes = detail::read_file_bytes(path, fail);
    progress.advance();
    Volume v = parse_volume(bytes, *format, path, header);
    progress.advance();
    return v;
  }
  ProgressScope progress("read volume", 2);
  const std::string bytes = detail::read_file_bytes(path, fail);
  progress.advance();
  Volume v = parse_volume(bytes, *format, path);
  progress.advance();
  return v;
}

std::vector<std::string> write_volume(const fs::path& path, const Scene& scene,
                                      const VolumeWriteOptions& options,
                                      std::optional<VolumeFormat> format) {
  const detail::Reporter fail{path};
  if (!format) format = volume_format_from_extension(path);
  if (!format)
    fail.input("unknown volume extension '" + path.extension().string() +
               "' (known: .vol, .binvox, .nrrd, .vti, .raw)");
  const GridSpec& spec = scene.spec();
  for (int a = 0; a < 3; ++a)
    if (spec.dims[a] <= 0) fail.input("cannot write an empty grid (dims must be > 0)");
  if (static_cast<std::uint64_t>(spec.size()) > detail::kMaxVolumeVoxels)
    fail.input("grid too large (more than 2^31 voxels)");
  if (scene.ids.size() != spec.size()) fail.input("id grid size does not match its dims");
  if (!spec.origin.allFinite() || !std::isfinite(spec.h) || spec.h <= 0)
    fail.input("grid origin and voxel size must be finite (and h > 0)");
  if (options.labels == VolumeLabels::Class && !options.classes)
    fail.input("class labels requested but no classification given");
  if (options.classes && options.classes->spec() != spec)
    fail.input("the classification's grid differs from the scene's");

  ProgressScope progress("write volume", 2);  // phases: the values, the file
  detail::VoxelValues v;
  v.spec = spec;
  v.labels = options.labels;
  if (options.labels == VolumeLabels::Class) {
    v.values.resize(spec.size());
    for (std::size_t n = 0; n < v.values.size(); ++n)
      v.values[n] = static_cast<std::uint16_t>((*options.classes)[n]);
  } else {
    v.values = scene.ids.data();
    if (options.classes && *format == VolumeFormat::Vti) {
      v.classes.emplace(spec.size());
      for (std::size_t n = 0; n < spec.size(); ++n)
        (*v.classes)[n] = static_cast<std::uint8_t>((*options.classes)[n]);
    }
  }
  progress.advance();
  std::vector<std::string> notes;
  if (options.classes && options.labels == VolumeLabels::ObjectId && *format != VolumeFormat::Vti)
    notes.push_back(to_string(*format) +
                    " holds one value per voxel: object ids written, classes dropped");
  switch (*format) {
    case VolumeFormat::Vol:
      write_file_atomic(path, detail::format_vol(v, options.compress, fail));
      break;
    case VolumeFormat::Binvox:
      write_file_atomic(path, detail::format_binvox(v, notes, fail));
      break;
    case VolumeFormat::Nrrd:
      write_file_atomic(path, detail::format_nrrd(v, options.compress, fail));
      break;
    case VolumeFormat::Vti:
      write_file_atomic(path, detail::format_vti(v, options.compress, fail));
      break;
    case VolumeFormat::Raw: {
      std::string side;
      const std::string data = detail::format_raw(v, side, fail);
      write_file_atomic(path, data);
      write_file_atomic(detail::sidecar_of(path), side);
      break;
    }
  }
  progress.advance();
  return notes;
}

}  // namespace vox
