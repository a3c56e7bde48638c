// SPDX-License-Identifier: GPL-3.0-or-later
#include "outputs.hpp"

#include <cstdio>

#include "vox/core/file.hpp"

namespace vox::cli {

namespace {

/// Append `word` to `list` with `sep` between words (appends: GCC 12 warns falsely
/// (-Wrestrict) on "literal" + string).
void add_word(std::string& list, const std::string& word, const char* sep) {
  if (!list.empty()) list += sep;
  list += word;
}

}  // namespace

VolumeFormat check_volume_output(const std::string& option, const std::string& path,
                                 const std::string& format, bool compress) {
  std::optional<VolumeFormat> f;
  for (VolumeFormat c : volume_formats())
    if (to_string(c) == format) f = c;
  if (!format.empty() && !f) {
    std::string names;
    for (VolumeFormat c : volume_formats()) add_word(names, to_string(c), "|");
    throw UsageError("--format " + format + ": unknown volume format (" + names + ")");
  }
  check_output_path(option, path, f ? std::vector<std::string>{} : volume_extensions());
  const VolumeFormat fmt = f ? *f : *volume_format_from_extension(path);
  if (compress && !volume_format_compresses(fmt)) {
    std::string ok;
    for (VolumeFormat c : volume_formats())
      if (volume_format_compresses(c)) add_word(ok, volume_extension(c), ", ");
    throw UsageError("--compress: " + volume_extension(fmt) +
                     " has no compressed form (compressed: " + ok + ")");
  }
  return fmt;
}

std::vector<std::string> write_scene_volume(const std::string& path, const LoadedScene& ls,
                                            VolumeFormat format, VolumeLabels labels,
                                            bool compress) {
  if (format == VolumeFormat::Vol && labels == VolumeLabels::ObjectId &&
      ls.storage() == Storage::Packed) {
    write_vol(path, ls.packed(), {.compress = compress});
    return {};
  }
  VolumeWriteOptions o;
  o.compress = compress;
  o.labels = labels;
  if (labels == VolumeLabels::Class || format == VolumeFormat::Vti) o.classes = &ls.dense().labels;
  return write_volume(path, ls.dense().scene, o, format);
}

void check_json_output(const std::string& option, const std::string& path) {
  if (path.empty() || path == "-") return;
  check_output_path(option, path, {".json"});
}

void write_json_output(const std::string& path, const std::string& text) {
  if (path == "-") {
    std::fwrite(text.data(), 1, text.size(), stdout);
    std::fflush(stdout);
    return;
  }
  write_file_atomic(path, text);
}

std::string resolve_reference(const std::string& option, const std::string& given,
                              const std::vector<std::string>& sources) {
  std::string volume;
  for (const auto& s : sources)
    if (is_volume_source(s)) volume = s;
  if (given.empty()) return volume.empty() ? "mesh" : "cubes";
  if (given == "mesh" && !volume.empty())
    throw UsageError(option + " mesh: " + volume +
                     " is a volume, it has no mesh (use --reference cubes, the default for "
                     "volumes)");
  return given;
}

}  // namespace vox::cli
