// SPDX-License-Identifier: GPL-3.0-or-later
// Raw volume + JSON sidecar: `scene.raw` holds the samples only (x fastest, no header, so
// numpy.fromfile / ParaView's raw image reader / any tool can load it), `scene.raw.json` says
// what they are:
//   {"format": "libvox-raw", "version": 1, "dims": [nx, ny, nz], "type": "uint8"|"uint16",
//    "endian": "little"|"big", "order": "x-fastest", "origin": [x, y, z], "voxel_size": h,
//    "labels": "object-id"|"class"}
// Required: dims, type. Defaults: endian little, origin (0,0,0), voxel_size 1, labels
// object-id. Unknown keys are an error (a typo must not pass silently), and so are two equal
// keys. Read and written with nlohmann::json.
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <set>

#include "io/io_util.hpp"
#include "io/volume_formats.hpp"

namespace vox::detail {

namespace {

using Json = nlohmann::ordered_json;

/// nlohmann's parse error without its "[json.exception.parse_error.N] " tag, printable, one
/// line.
std::string json_problem(const std::string& what) {
  const auto tag = what.find("] ");
  std::string s = what.rfind("[json.exception", 0) == 0 && tag != std::string::npos
                      ? what.substr(tag + 2)
                      : what;
  for (char& c : s)
    if (static_cast<unsigned char>(c) < 0x20 || static_cast<unsigned char>(c) > 0x7e) c = '?';
  if (s.size() > 160) s = s.substr(0, 157) + "...";
  return s;
}

}  // namespace

std::string format_raw(const VoxelValues& v, std::string& sidecar, const Reporter& fail) {
  (void)fail;
  const GridSpec& s = v.spec;
  const bool wide = max_value(v) > 255;
  Json j;
  j["format"] = "libvox-raw";
  j["version"] = 1;
  j["dims"] = {s.dims[0], s.dims[1], s.dims[2]};
  j["type"] = wide ? "uint16" : "uint8";
  j["endian"] = "little";
  j["order"] = "x-fastest";
  j["origin"] = {s.origin[0], s.origin[1], s.origin[2]};
  j["voxel_size"] = s.h;
  j["labels"] = labels_name(v.labels);
  sidecar = j.dump(2) + "\n";
  std::string bytes;
  bytes.reserve(v.values.size() * (wide ? 2 : 1));
  for (std::uint16_t x : v.values) {
    if (wide)
      put_le<std::uint16_t>(bytes, x);
    else
      bytes.push_back(static_cast<char>(x));
  }
  return bytes;
}

VoxelValues parse_raw(std::string_view data, std::string_view sidecar, const Reporter& fail) {
  auto bad = [&](const std::string& what) { fail.io("header (.raw.json): " + what); };
  // The parser keeps the last of two equal keys and nests without bound: the callback sees
  // each top-level key and each nesting, and stops both.
  std::string problem;
  std::set<std::string> keys;
  const Json::parser_callback_t check = [&](int depth, Json::parse_event_t event, Json& parsed) {
    if (!problem.empty()) return false;
    if ((event == Json::parse_event_t::object_start || event == Json::parse_event_t::array_start) &&
        depth > 8)
      problem = "JSON nested too deeply";
    else if (event == Json::parse_event_t::key && depth == 1 &&
             !keys.insert(parsed.get<std::string>()).second)
      problem = "duplicate key " + printable(parsed.get<std::string>());
    return problem.empty();
  };
  Json j;
  try {
    j = Json::parse(sidecar.begin(), sidecar.end(), check);
  } catch (const Json::exception& e) {
    bad("malformed JSON: " + json_problem(e.what()));
  }
  if (!problem.empty()) bad(problem);
  if (!j.is_object()) bad("malformed JSON: expected an object");
  for (const auto& [k, v] : j.items())
    if (k != "format" && k != "version" && k != "dims" && k != "type" && k != "endian" &&
        k != "order" && k != "origin" && k != "voxel_size" && k != "labels")
      bad("unknown key " + printable(k));
  auto str = [&](const char* k, const char* dflt) -> std::string {
    if (!j.contains(k)) {
      if (!dflt) bad(std::string("missing key \"") + k + "\"");
      return dflt;
    }
    if (!j[k].is_string()) bad(std::string("\"") + k + "\" must be a string");
    return j[k].get<std::string>();
  };
  auto vec3 = [&](const char* k, double out[3]) {
    const Json& v = j[k];
    if (!v.is_array() || v.size() != 3 ||
        !std::all_of(v.begin(), v.end(), [](const Json& x) { return x.is_number(); }))
      bad(std::string("\"") + k + "\" must be an array of three numbers");
    for (int a = 0; a < 3; ++a) {
      out[a] = v[a].get<double>();
      if (!std::isfinite(out[a])) bad(std::string("\"") + k + "\" must be finite numbers");
    }
  };
  if (str("format", "libvox-raw") != "libvox-raw") bad("\"format\" must be \"libvox-raw\"");
  if (j.contains("version") && (!j["version"].is_number() || j["version"].get<double>() != 1))
    bad("unsupported \"version\" (expected 1)");
  if (str("order", "x-fastest") != "x-fastest") bad("\"order\" must be \"x-fastest\"");
  if (!j.contains("dims")) bad("missing key \"dims\"");
  double d[3];
  vec3("dims", d);
  std::array<std::int64_t, 3> dims{};
  for (int a = 0; a < 3; ++a) {
    if (d[a] != std::floor(d[a]) || d[a] < 1 || d[a] > 2147483647.0)
      bad("\"dims\" must be positive integers");
    dims[a] = static_cast<std::int64_t>(d[a]);
  }
  const std::uint64_t total = check_dims(dims, fail);
  const std::string type = str("type", nullptr);
  int bytes = 0;
  if (type == "uint8")
    bytes = 1;
  else if (type == "uint16")
    bytes = 2;
  else
    bad("unsupported \"type\" " + printable(type) + " (uint8 or uint16)");
  const std::string endian = str("endian", "little");
  if (endian != "little" && endian != "big") bad("\"endian\" must be \"little\" or \"big\"");
  VoxelValues out;
  if (!parse_labels_name(str("labels", "object-id"), out.labels))
    bad("\"labels\" must be \"object-id\" or \"class\"");
  for (int a = 0; a < 3; ++a) out.spec.dims[a] = static_cast<int>(dims[a]);
  if (j.contains("origin")) {
    double o[3];
    vec3("origin", o);
    out.spec.origin = Vec3(o[0], o[1], o[2]);
  }
  if (j.contains("voxel_size")) {
    const Json& h = j["voxel_size"];
    if (!h.is_number() || !(h.get<double>() > 0) || !std::isfinite(h.get<double>()))
      bad("\"voxel_size\" must be a positive number");
    out.spec.h = h.get<double>();
  }
  const std::uint64_t nbytes = total * static_cast<std::uint64_t>(bytes);
  if (data.size() < nbytes)
    fail.io("truncated data: " + std::to_string(data.size()) + " of " + std::to_string(nbytes) +
            " bytes");
  if (data.size() > nbytes)
    fail.io(std::to_string(data.size() - nbytes) + " unexpected bytes after the data");
  out.values.resize(total);
  const auto* p = reinterpret_cast<const unsigned char*>(data.data());
  for (std::uint64_t n = 0; n < total; ++n)
    out.values[n] = static_cast<std::uint16_t>(get_uint(p + n * bytes, bytes, endian == "big"));
  return out;
}

}  // namespace vox::detail
