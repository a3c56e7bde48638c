// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// \file Volume files: DGtal `.vol`, `.binvox`, NRRD (`.nrrd`), VTK ImageData XML (`.vti`) and
/// raw + JSON sidecar (`.raw` + `.raw.json`), read and written; layouts and label encodings
/// in docs/formats.md.
///
/// Every volume holds one value per voxel. Two label encodings exist:
///  - object-id (default): 0 empty, 1..K object ids (the Scene);
///  - class: 0 empty, 1 surface, 2 inside (a ClassifiedScene's labels; objects are not told
///    apart, reading such a file gives one object, id 1, plus the stored classes).
/// `.vti` holds both at once (CellData arrays `object` and `label`); `.binvox` holds
/// occupancy (version 1) or ids ≤ 255 (version 2) on a cubic grid.
///
/// Readers are strict: a truncated, corrupt or inconsistent file throws IoError whose message
/// is one line "<file>: <defect>"; no reader reads past the bytes it was given, and every
/// reader checks the declared size against the bytes present (or the most a compressed
/// payload can decode to) before it allocates. Grids above 2^31 voxels are refused.

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "vox/core/packed.hpp"
#include "vox/core/scene.hpp"

namespace vox {

enum class VolumeFormat { Vol, Binvox, Nrrd, Vti, Raw };
enum class VolumeLabels { ObjectId, Class };

std::string to_string(VolumeFormat f);  ///< "vol", "binvox", "nrrd", "vti", "raw"

/// Every volume format, in the order above.
const std::vector<VolumeFormat>& volume_formats();
/// The extensions written and recognised, with the dot, in the order of volume_formats():
/// ".vol", ".binvox", ".nrrd", ".vti", ".raw".
std::vector<std::string> volume_extensions();
/// The extension of `f` (".vol", ...).
std::string volume_extension(VolumeFormat f);
/// True for the formats with a compressed form (VolumeWriteOptions::compress): .vol (Version
/// 3, zlib), NRRD (gzip encoding), .vti (vtkZLibDataCompressor); .binvox (run-length already)
/// and raw have none.
bool volume_format_compresses(VolumeFormat f);

/// Format from the file extension (.vol .binvox .nrrd .nhdr is not supported .vti .raw).
std::optional<VolumeFormat> volume_format_from_extension(const std::filesystem::path& path);
/// Format from the first bytes ("Center-"/"X:" .vol header, "#binvox", "NRRD000", "<?xml" or
/// "<VTKFile"); raw data has no magic (nullopt).
std::optional<VolumeFormat> volume_format_from_magic(std::string_view head);
/// Extension first, then magic of an existing file. nullopt: not a volume.
std::optional<VolumeFormat> detect_volume_format(const std::filesystem::path& path);

struct VolumeWriteOptions {
  /// .vol Version 3, NRRD gzip, .vti zlib blocks; ignored by .binvox and raw (front ends refuse
  /// it there: volume_format_compresses).
  bool compress = false;
  VolumeLabels labels = VolumeLabels::ObjectId;  ///< what the voxel values mean
  const Grid3<Label>* classes = nullptr;         ///< required for Class; .vti adds it as `label`
};

/// A volume as read: the scene (object ids), the stored classes when the file had them, and
/// notes on what the reader assumed.
struct Volume {
  Scene scene;
  std::optional<Grid3<Label>> classes;
  VolumeFormat format = VolumeFormat::Vol;
  std::vector<std::string> notes;
};

/// Read any supported volume (format by extension, then by magic). \throws IoError.
Volume read_volume(const std::filesystem::path& path);
/// Parse bytes already in memory as `format` (`sidecar`: the JSON header of a raw volume);
/// `name` is used in error messages. The fuzz targets enter here.
Volume parse_volume(std::string_view bytes, VolumeFormat format, const std::filesystem::path& name,
                    std::string_view sidecar = {});

/// Write `scene` in the format of the extension (or `format`) atomically. Returns notes on what
/// the format could not hold (e.g. binvox padding to a cube). \throws IoError, InvalidInput.
std::vector<std::string> write_volume(const std::filesystem::path& path, const Scene& scene,
                                      const VolumeWriteOptions& options = {},
                                      std::optional<VolumeFormat> format = {});

// --- DGtal .vol (kept for existing callers) ---------------------------------------------

struct VolWriteOptions {
  bool compress = false;  ///< Version 3 (zlib) instead of Version 2 (raw)
};

/// Write a scene's object ids (ids must be ≤ 255) atomically. \throws IoError, InvalidInput.
void write_vol(const std::filesystem::path& path, const Scene& scene,
               const VolWriteOptions& options = {});
/// The same file from a packed scene, streamed slice by slice (memory: one slice, nx·ny bytes,
/// plus zlib's state; no dense id grid): byte-identical to write_vol of to_scene(scene).
void write_vol(const std::filesystem::path& path, const PackedScene& scene,
               const VolWriteOptions& options = {});

/// Read a `.vol` (Version 2 or 3). Every non-zero value becomes an object id. Truncated,
/// malformed or inconsistent files throw IoError naming the file and the defect; the reader
/// never reads past the data it was given.
Scene read_vol(const std::filesystem::path& path);

}  // namespace vox
