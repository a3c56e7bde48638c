// SPDX-License-Identifier: GPL-3.0-or-later
// `vox view`: one self-contained HTML page (three.js from Debian's libjs-three and the data
// inlined) showing a scene's surface points by visibility state, a points PLY of `vox visible`,
// or a conjecture witness with its 6- and 26-ray. Page and encoding: docs/viewer.md.

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "common.hpp"
#include "conjecture/study.hpp"
#include "visible.hpp"
#include "vox/core/file.hpp"
#include "vox/io/points.hpp"

namespace vox::cli {

extern const char* const kViewPageTemplate;  // page_template.cpp (from experiments/viewer/)

namespace {

namespace fs = std::filesystem;

/// Above this many voxels the page draws points instead of instanced cubes.
constexpr std::size_t kPointsAbove = 200000;

std::string base64(const void* data, std::size_t bytes) {
  static const char* tab = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  const auto* p = static_cast<const unsigned char*>(data);
  std::string o;
  o.reserve((bytes + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 2 < bytes; i += 3) {
    const unsigned v = (p[i] << 16) | (p[i + 1] << 8) | p[i + 2];
    o += tab[v >> 18], o += tab[(v >> 12) & 63], o += tab[(v >> 6) & 63], o += tab[v & 63];
  }
  if (i + 1 == bytes) {
    const unsigned v = p[i] << 16;
    o += tab[v >> 18], o += tab[(v >> 12) & 63], o += "==";
  } else if (i + 2 == bytes) {
    const unsigned v = (p[i] << 16) | (p[i + 1] << 8);
    o += tab[v >> 18], o += tab[(v >> 12) & 63], o += tab[(v >> 6) & 63], o += '=';
  }
  return o;
}

template <class T>
std::string b64(const std::vector<T>& v) {
  return base64(v.data(), v.size() * sizeof(T));
}

std::vector<std::uint16_t> coords_u16(const std::vector<Coord>& cs) {
  std::vector<std::uint16_t> o;
  o.reserve(3 * cs.size());
  for (const Coord& c : cs)
    for (int a = 0; a < 3; ++a) o.push_back(static_cast<std::uint16_t>(c[a]));
  return o;
}

std::vector<std::int16_t> coords_i16(const std::vector<PointVisibility>& vis) {
  std::vector<std::int16_t> o;
  o.reserve(3 * vis.size());
  for (const auto& p : vis)
    for (int a = 0; a < 3; ++a) o.push_back(static_cast<std::int16_t>(p.blocker[a]));
  return o;
}

using Json = nlohmann::ordered_json;

Json vec_json(const Vec3& v) {
  return {v.x(), v.y(), v.z()};
}

Json coord_json(Coord c) {
  return {c.i, c.j, c.k};
}

/// Everything the page needs, as the members of its JSON data object.
struct PageData {
  std::string title, description;
  GridSpec spec;
  const Camera* camera = nullptr;
  const SurfacePoints* points = nullptr;
  const std::vector<Vec3>* normals = nullptr;
  const std::vector<PointVisibility>* visibility = nullptr;
  const std::vector<PointVisibility>* visibility6 = nullptr;  ///< witness: the 6-ray decision
  std::vector<Coord> inside;
  std::vector<ObjectId> inside_object;
  std::vector<std::pair<ObjectId, std::string>> objects;
  Json witness;  ///< the "witness" member, null when not a witness
};

std::string data_json(const PageData& d) {
  const std::size_t n = d.points->size();
  for (int a = 0; a < 3; ++a)
    if (d.spec.dims[a] > 32767)
      throw InvalidInput("vox view: grids above 32767 voxels per axis are not supported");
  std::vector<std::uint8_t> state(n);
  std::vector<std::uint16_t> object(n);
  std::vector<std::int8_t> normal(3 * n);
  std::vector<std::int32_t> steps(n);
  for (std::size_t q = 0; q < n; ++q) {
    state[q] = static_cast<std::uint8_t>((*d.visibility)[q].state);
    object[q] = d.points->objects[q];
    steps[q] = (*d.visibility)[q].steps;
    for (int a = 0; a < 3; ++a) {
      const double c = std::isfinite((*d.normals)[q][a]) ? (*d.normals)[q][a] : 0.0;
      normal[3 * q + a] = static_cast<std::int8_t>(std::lround(std::clamp(c, -1.0, 1.0) * 127));
    }
  }
  Json j;
  j["version"] = 1;
  j["title"] = d.title;
  j["description"] = d.description;
  j["dims"] = {d.spec.dims[0], d.spec.dims[1], d.spec.dims[2]};
  j["origin"] = vec_json(d.spec.origin);
  j["h"] = d.spec.h;
  j["points_above"] = kPointsAbove;
  if (d.camera) {
    if (d.camera->is_perspective())
      j["camera"] = {{"kind", "persp"},
                     {"eye", vec_json(d.spec.index(d.camera->centre()))},
                     {"look", vec_json(d.spec.index(d.camera->look_at()))}};
    else
      j["camera"] = {{"kind", "ortho"}, {"dir", vec_json(d.camera->forward())}};
    j["camera_option"] = camera_option(*d.camera);
  }
  j["objects"] = Json::array();
  for (const auto& [id, name] : d.objects) j["objects"].push_back({{"id", id}, {"name", name}});
  j["n"] = n;
  j["ijk"] = b64(coords_u16(d.points->points));
  j["state"] = b64(state);
  j["object"] = b64(object);
  j["normal"] = b64(normal);
  j["blocker"] = b64(coords_i16(*d.visibility));
  j["steps"] = b64(steps);
  if (d.visibility6) {
    std::vector<std::uint8_t> s6(n);
    for (std::size_t q = 0; q < n; ++q)
      s6[q] = static_cast<std::uint8_t>((*d.visibility6)[q].state);
    j["state6"] = b64(s6);
    j["blocker6"] = b64(coords_i16(*d.visibility6));
  }
  if (!d.inside.empty()) {
    j["inside"] = b64(coords_u16(d.inside));
    j["inside_object"] = b64(d.inside_object);
  }
  if (!d.witness.is_null()) j["witness"] = d.witness;
  return j.dump(-1, ' ', false, Json::error_handler_t::replace);
}

std::string three_dir() {
  const char* env = std::getenv("VOX_THREE_DIR");
  return env && *env ? env : "/usr/share/javascript/three";
}

std::string read_js(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  if (!in)
    throw IoError("vox view: " + p.string() +
                  " not found: install the Debian package libjs-three (apt-get install "
                  "libjs-three) or set VOX_THREE_DIR");
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void replace_once(std::string& s, const std::string& what, const std::string& with) {
  const auto at = s.find(what);
  if (at == std::string::npos) throw Error("vox view: page template lacks " + what + " (a bug)");
  s.replace(at, what.size(), with);
}

/// `</` would end the inline script: written as `<\/` (same string in JS and JSON).
std::string script_safe(std::string s) {
  for (std::size_t at = 0; (at = s.find("</", at)) != std::string::npos; at += 3)
    s.replace(at, 2, "<\\/");
  return s;
}

void write_page(const fs::path& out, const PageData& d) {
  const fs::path dir = three_dir();
  const std::string three = read_js(dir / "three.min.js");
  const std::string orbit = read_js(dir / "examples/js/controls/OrbitControls.js");
  std::string page = kViewPageTemplate;
  // Data first: the three.js text could contain the other markers' spelling.
  replace_once(page, "/*VOX_DATA*/", script_safe(data_json(d)));
  replace_once(page, "<script>/*VOX_THREE*/</script>",
               "<script>" + script_safe(three) + "</script>");
  replace_once(page, "<script>/*VOX_ORBIT*/</script>",
               "<script>" + script_safe(orbit) + "</script>");
  write_file_atomic(out, page);
}

PageData objects_of(const ClassifiedScene& cs, PageData d) {
  for (const auto& o : cs.scene.objects) d.objects.push_back({o.id, o.name});
  return d;
}

Camera camera_from_option(const std::string& opt, const GridSpec& spec, const std::string& where) {
  const auto sp = opt.find(' ');
  ViewArgs v;
  if (sp == std::string::npos) throw InvalidInput(where + ": camera '" + opt + "' not understood");
  const std::string kind = opt.substr(0, sp);
  if (kind == "--ortho")
    v.ortho = opt.substr(sp + 1);
  else if (kind == "--persp")
    v.persp = opt.substr(sp + 1);
  else
    throw InvalidInput(where + ": camera '" + opt + "' not understood");
  return v.camera(spec);
}

/// A points PLY (read_points_ply) rather than a mesh PLY: its header declares `state`.
bool is_points_ply(const std::string& src) {
  if (fs::path(src).extension() != ".ply" || !fs::is_regular_file(src)) return false;
  std::ifstream in(src, std::ios::binary);
  std::string header(4096, '\0');
  in.read(header.data(), static_cast<std::streamsize>(header.size()));
  header.resize(static_cast<std::size_t>(in.gcount()));
  const auto end = header.find("end_header");
  return header.find("property uchar state") < end;
}

void view_points_ply(const std::string& src, const fs::path& out) {
  const PointsPly ply = read_points_ply(src);
  std::unique_ptr<Camera> cam;
  std::string desc = src;
  for (const auto& [k, v] : ply.comments) {
    if (k == "camera") cam = std::make_unique<Camera>(camera_from_option(v, ply.spec, src));
    desc += ", " + k + " " + v;
  }
  std::vector<ObjectId> ids;
  for (ObjectId id : ply.points.objects)
    if (std::find(ids.begin(), ids.end(), id) == ids.end()) ids.push_back(id);
  std::sort(ids.begin(), ids.end());
  PageData d;
  d.title = fs::path(src).filename().string();
  d.description = desc;
  d.spec = ply.spec;
  d.camera = cam.get();
  d.points = &ply.points;
  d.normals = &ply.normals;
  d.visibility = &ply.visibility;
  for (ObjectId id : ids) d.objects.push_back({id, ""});
  write_page(out, d);
}

}  // namespace

/// The witness page of a conjecture witness folder (scene.vol + witness.json): both decisions
/// recomputed through the `vox visible` code path, the rays from conjecture::ray_until.
void write_witness_view(const fs::path& dir, const fs::path& out) {
  const fs::path wj = dir / "witness.json";
  if (!fs::is_regular_file(wj) || !fs::is_regular_file(dir / "scene.vol"))
    throw InvalidInput(dir.string() +
                       ": not a witness folder (scene.vol and witness.json expected)");
  Json w;
  try {
    std::ifstream in(wj, std::ios::binary);
    w = Json::parse(in);
  } catch (const Json::parse_error& e) {
    throw IoError(wj.string() + ": not valid JSON (" + e.what() + ")");
  }
  std::string camera_opt, criterion, normals, id;
  Coord p{};
  std::optional<int> border;
  try {
    camera_opt = w.at("camera").get<std::string>();
    criterion = w.at("criterion").get<std::string>();
    normals = w.at("normals").get<std::string>();
    id = w.contains("id") ? w["id"].get<std::string>() : dir.filename().string();
    const Json& point = w.at("point");
    if (!point.is_array() || point.size() != 3) throw std::invalid_argument("point");
    for (int a = 0; a < 3; ++a) p[a] = point[a].get<int>();
    if (w.contains("border")) border = w["border"].get<int>();
  } catch (const std::exception& e) {
    throw IoError(wj.string() + ": missing or bad camera/criterion/normals/point/border (" +
                  e.what() + ")");
  }
  SceneArgs sa;
  sa.sources = {(dir / "scene.vol").string()};
  if (border) sa.border = *border;
  LoadedScene ls = load_scene(sa, false);
  ViewArgs v;
  const auto sp = camera_opt.find(' ');
  if (sp == std::string::npos)
    throw InvalidInput(wj.string() + ": bad camera '" + camera_opt + "'");
  (camera_opt.substr(0, sp) == "--ortho" ? v.ortho : v.persp) = camera_opt.substr(sp + 1);
  v.criterion = criterion;
  v.normals = normals;
  v.rays = "6";
  const ViewResult r6 = compute_view(ls, v);
  v.rays = "26";
  const ViewResult r26 = compute_view(ls, v);
  std::size_t idx = r26.points->size();
  for (std::size_t q = 0; q < r26.points->size(); ++q)
    if (r26.points->points[q] == p) idx = q;
  if (idx == r26.points->size())
    throw InvalidInput(wj.string() + ": the point " + coord_json(p).dump() +
                       " is not a surface point");
  const GridSpec& spec = ls.spec();
  const ClassifiedScene& cs = ls.dense();
  const Coord b6 = r6.visibility[idx].blocker, b26 = r26.visibility[idx].blocker;
  const auto ray6 = conjecture::ray_until(spec, p, *r26.camera, RayModel::Six, b6);
  const auto ray26 = conjecture::ray_until(spec, p, *r26.camera, RayModel::TwentySix, b26);
  PageData d;
  d.title = "witness " + id;
  d.description = dir.filename().string() + ": " + std::to_string(r26.points->size()) +
                  " surface points; colours: the 26-ray decision";
  d.spec = spec;
  d.camera = r26.camera.get();
  d.points = r26.points;
  d.normals = &r26.normals;
  d.visibility = &r26.visibility;
  d.visibility6 = &r6.visibility;
  for (std::size_t c = 0; c < spec.size(); ++c)
    if (cs.labels[c] == Label::Inside) {
      d.inside.push_back(spec.coord(c));
      d.inside_object.push_back(cs.scene.ids[c]);
    }
  d = objects_of(cs, std::move(d));
  d.witness = {{"point", coord_json(p)},
               {"normal", vec_json(r26.normals[idx])},
               {"blocker6", coord_json(b6)},
               {"blocker26", coord_json(b26)},
               {"ray6", b64(coords_u16(ray6))},
               {"ray26", b64(coords_u16(ray26))},
               {"json", w}};
  write_page(out, d);
}

Runner add_view(CLI::App& app) {
  auto* sub = app.add_subcommand(
      "view",
      "Write one self-contained 3D web page (three.js inlined, no network) of a scene's "
      "visibility, a points PLY of `vox visible`, or a conjecture witness folder");
  auto args = std::make_shared<SceneArgs>();
  auto view = std::make_shared<ViewArgs>();
  auto out = std::make_shared<std::string>();
  args->add_to(*sub, false);
  view->add_to(*sub);
  sub->add_option("-o,--output", *out, "Output page (.html or .htm)")->required();
  return [=]() {
    check_output_path("-o", *out, {".html", ".htm"});
    const std::string src = args->sources.at(0);
    if (fs::is_directory(src)) {
      write_witness_view(src, *out);
    } else if (is_points_ply(src)) {
      view_points_ply(src, *out);
    } else {
      view->validate();
      LoadedScene ls = load_scene(*args);
      const ViewResult r = compute_view(ls, *view);
      print_view_summary(r);
      PageData d;
      d.title = ls.description();
      d.description = camera_option(*r.camera) + ", criterion " + r.criterion.name() + ", rays " +
                      to_string(r.rays) + ", normals " + r.normal_spec.name();
      d.spec = ls.spec();
      d.camera = r.camera.get();
      d.points = r.points;
      d.normals = &r.normals;
      d.visibility = &r.visibility;
      d = objects_of(ls.dense(), std::move(d));
      write_page(*out, d);
      print_stats(*args, ls);
    }
    std::printf("wrote %s (%ju bytes)\n", out->c_str(),
                static_cast<std::uintmax_t>(fs::file_size(*out)));
    return 0;
  };
}

}  // namespace vox::cli
