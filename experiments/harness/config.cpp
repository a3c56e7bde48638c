// SPDX-License-Identifier: GPL-3.0-or-later
#include "config.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "build_info.hpp"
#include "ray_pairs.hpp"
#include "vox/camera/camera.hpp"
#include "vox/io/volume.hpp"
#include "vox/mesh/primitive.hpp"
#include "vox/normals/normals.hpp"
#include "vox/ray/discrete_ray.hpp"
#include "vox/scene/load.hpp"
#include "vox/visibility/visibility.hpp"
#include "yaml_util.hpp"

namespace vox::harness {

namespace fs = std::filesystem;

std::uint64_t fnv1a64(const std::string& text) {
  std::uint64_t h = 0xcbf29ce484222325ull;
  for (unsigned char c : text) {
    h ^= c;
    h *= 0x100000001b3ull;
  }
  return h;
}

std::uint64_t fnv1a64_file(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError(path.string() + ": cannot read");
  std::uint64_t h = 0xcbf29ce484222325ull;
  std::vector<char> buf(1 << 20);
  while (in) {
    in.read(buf.data(), static_cast<std::streamsize>(buf.size()));
    const std::streamsize n = in.gcount();
    for (std::streamsize i = 0; i < n; ++i) {
      h ^= static_cast<unsigned char>(buf[static_cast<std::size_t>(i)]);
      h *= 0x100000001b3ull;
    }
  }
  if (in.bad()) throw IoError(path.string() + ": read failed");
  return h;
}

std::string hex64(std::uint64_t v) {
  char b[17];
  std::snprintf(b, sizeof b, "%016llx", static_cast<unsigned long long>(v));
  return b;
}

const Axis* Config::axis(const std::string& n) const {
  for (const auto& a : axes)
    if (a.name == n) return &a;
  return nullptr;
}

const SceneSpec& Config::scene(const std::string& n) const {
  for (const auto& s : scenes)
    if (s.name == n) return s;
  throw InvalidInput("no scene named '" + n + "' in config " + source);
}

const CameraSpec& Config::camera(const std::string& label) const {
  for (const auto& c : cameras)
    if (c.label == label) return c;
  throw InvalidInput("no camera '" + label + "' in config " + source);
}

const std::string& Cell::get(const std::string& axis) const {
  for (const auto& [k, v] : params)
    if (k == axis) return v;
  throw InvalidInput("cell " + std::to_string(index) + " has no parameter '" + axis + "'");
}

bool Cell::has(const std::string& axis) const {
  return std::any_of(params.begin(), params.end(), [&](const auto& p) { return p.first == axis; });
}

namespace {

/// Parsing context: the file (typed reads and messages, yaml_util.hpp), where relative paths
/// resolve.
struct Ctx : yaml::Reader {
  using yaml::Reader::Reader;
  fs::path base;
  fs::path repo;
  bool check_files = true;
  std::vector<std::string>* notes = nullptr;
};

using yaml::kind_name;

std::string fmt_num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.6g", v);
  return b;
}

std::string fmt_vec(const Vec3& v) {
  return fmt_num(v.x()) + "," + fmt_num(v.y()) + "," + fmt_num(v.z());
}

fs::path resolve_path(const Ctx& c, const std::string& p) {
  if (p.rfind("repo:", 0) == 0) return (c.repo / p.substr(5)).lexically_normal();
  const fs::path q(p);
  return q.is_absolute() ? q : (c.base / q).lexically_normal();
}

// --- canonical axis values ------------------------------------------------------------------

/// Canonical text of one axis value (also used for `where` filters).
std::string canonical(const Ctx& c, const std::string& axis, const YAML::Node& n,
                      const std::string& key) {
  if (axis == "resolution") return std::to_string(c.integer(n, key, 1, kMaxResolution));
  if (axis == "voxel_size" || axis == "tau_image_px" || axis == "tau_depth_voxels")
    return fmt_num(c.positive(n, key));
  if (axis == "border") {
    const int b = c.integer(n, key);
    if (b != 6 && b != 26) c.fail(n, key, "must be 6 or 26, got " + n.Scalar());
    return std::to_string(b);
  }
  const std::string s = c.string(n, key);
  auto one_of = [&](std::initializer_list<const char*> ok) {
    std::string list;
    for (const char* o : ok) {
      if (s == o) return s;
      list += (list.empty() ? "" : ", ") + std::string(o);
    }
    c.fail(n, key, "unknown value '" + s + "' (expected one of: " + list + ")");
  };
  try {
    if (axis == "method") return one_of({"fast", "stabbing", "per-voxel"});
    if (axis == "components") return one_of({"keep-all", "keep-largest", "fail"});
    if (axis == "reference") return one_of({"mesh", "cubes", "none"});
    if (axis == "normals") return NormalSpec::parse(s).name();
    if (axis == "criterion") return Criterion::parse(s).name();
    if (axis == "rays") return to_string(parse_ray_options(s));
  } catch (const InvalidInput& e) {
    c.fail(n, key, e.what());
  }
  return s;  // scene names, camera labels
}

/// Config keys (and obvious aliases) → axis names.
std::string axis_alias(const std::string& k) {
  static const std::map<std::string, std::string> m = {
      {"scenes", "scene"},
      {"grid.resolution", "resolution"},
      {"grid.voxel_size", "voxel_size"},
      {"voxelizer.method", "method"},
      {"voxelizer.components", "components"},
      {"surface.border", "border"},
      {"cameras", "camera"},
      {"criteria", "criterion"},
      {"references", "reference"},
      {"metrics.tau_image_px", "tau_image_px"},
      {"metrics.tau_depth_voxels", "tau_depth_voxels"}};
  auto it = m.find(k);
  return it == m.end() ? k : it->second;
}

// --- scenes ---------------------------------------------------------------------------------

Eigen::Matrix3d parse_rotation(const Ctx& c, const YAML::Node& n, const std::string& key) {
  c.keys(n, key, {"axis", "angle", "random"});
  if (n["random"]) {
    if (n["axis"] || n["angle"]) c.fail(n, key, "give either random or axis and angle");
    return random_rotation(
        static_cast<unsigned>(c.integer(n["random"], key + ".random", 0, 1 << 30)));
  }
  if (!n["axis"] || !n["angle"]) c.fail(n, key, "needs axis [x, y, z] and angle (degrees)");
  const Vec3 axis = c.vec3(n["axis"], key + ".axis");
  if (axis.norm() == 0) c.fail(n["axis"], key + ".axis", "must be non-zero");
  return rotation(axis.normalized(), c.number(n["angle"], key + ".angle") * M_PI / 180.0);
}

/// Parse one solid; returns false for a missing optional mesh (a note is added).
bool parse_solid(const Ctx& c, const YAML::Node& n, const std::string& key, SolidSpec& s) {
  static const std::vector<std::pair<std::string, SolidSpec::Kind>> kinds = {
      {"mesh", SolidSpec::Kind::Mesh},   {"ball", SolidSpec::Kind::Ball},
      {"box", SolidSpec::Kind::Box},     {"ellipsoid", SolidSpec::Kind::Ellipsoid},
      {"torus", SolidSpec::Kind::Torus}, {"cylinder", SolidSpec::Kind::Cylinder}};
  c.keys(n, key,
         {"mesh", "ball", "box", "ellipsoid", "torus", "cylinder", "name", "scale", "rotate",
          "translate", "optional", "subdivide", "decimate"});
  std::string kind_key;
  for (const auto& [k, kind] : kinds)
    if (n[k]) {
      if (!kind_key.empty())
        c.fail(n[k], key + "." + k, "a solid has one of mesh/ball/box/... only");
      kind_key = k;
      s.kind = kind;
    }
  if (kind_key.empty()) c.fail(n, key, "needs one of: mesh, ball, box, ellipsoid, torus, cylinder");
  const bool optional = n["optional"] ? c.boolean(n["optional"], key + ".optional") : false;
  if (n["rotate"]) s.rotation = parse_rotation(c, n["rotate"], key + ".rotate");
  if (n["translate"]) s.translate = c.vec3(n["translate"], key + ".translate");
  const YAML::Node body = n[kind_key];
  const std::string bk = key + "." + kind_key;
  if (s.kind == SolidSpec::Kind::Mesh) {
    s.path = resolve_path(c, c.string(body, bk));
    s.name = s.path.stem().string();
    if (n["scale"]) {
      const YAML::Node sc = n["scale"];
      if (sc.IsSequence())
        s.scale = c.vec3(sc, key + ".scale");
      else
        s.scale = Vec3::Constant(c.number(sc, key + ".scale"));
      if ((s.scale.array() == 0).any()) c.fail(sc, key + ".scale", "must be non-zero");
    }
    // A member of the mesh's family (vox/mesh/remesh.hpp): decimated, then Loop-subdivided.
    if (n["decimate"]) s.decimate = c.integer(n["decimate"], key + ".decimate", 4, 1 << 25);
    if (n["subdivide"]) s.subdivide = c.integer(n["subdivide"], key + ".subdivide", 0, 8);
    if (c.check_files && !fs::is_regular_file(s.path)) {
      if (!optional) c.fail(body, bk, "file not found: " + s.path.string());
      if (c.notes) c.notes->push_back("skipped missing optional mesh " + s.path.string());
      return false;
    }
  } else {
    if (n["scale"]) c.fail(n["scale"], key + ".scale", "only meshes take scale (give sizes)");
    if (n["optional"]) c.fail(n["optional"], key + ".optional", "only meshes can be optional");
    for (const char* k : {"subdivide", "decimate"})
      if (n[k]) c.fail(n[k], key + "." + k, "only meshes are subdivided or decimated");
    std::vector<std::string> need;
    switch (s.kind) {
      case SolidSpec::Kind::Ball:
        need = {"radius"};
        break;
      case SolidSpec::Kind::Box:
        need = {"half"};
        break;
      case SolidSpec::Kind::Ellipsoid:
        need = {"radii"};
        break;
      case SolidSpec::Kind::Torus:
        need = {"major", "minor"};
        break;
      default:
        need = {"radius", "half_height"};
        break;
    }
    std::vector<std::string> allowed = need;
    allowed.push_back("centre");
    c.keys(body, bk, allowed);
    for (const auto& k : need)
      if (!body[k]) c.fail(body, bk, "missing key '" + k + "'");
    if (body["centre"]) s.centre = c.vec3(body["centre"], bk + ".centre");
    s.name = kind_key;
    switch (s.kind) {
      case SolidSpec::Kind::Ball:
        s.size = Vec3::Constant(c.positive(body["radius"], bk + ".radius"));
        break;
      case SolidSpec::Kind::Box:
      case SolidSpec::Kind::Ellipsoid: {
        const std::string k = need[0];
        s.size = c.vec3(body[k], bk + "." + k);
        if ((s.size.array() <= 0).any()) c.fail(body[k], bk + "." + k, "must be > 0");
        break;
      }
      case SolidSpec::Kind::Torus:
        s.size = Vec3(c.positive(body["major"], bk + ".major"),
                      c.positive(body["minor"], bk + ".minor"), 0);
        if (s.size.y() >= s.size.x())
          c.fail(body["minor"], bk + ".minor", "must be smaller than major");
        break;
      default:
        s.size = Vec3(c.positive(body["radius"], bk + ".radius"),
                      c.positive(body["half_height"], bk + ".half_height"), 0);
        break;
    }
  }
  if (n["name"]) s.name = c.string(n["name"], key + ".name");
  return true;
}

/// Parse one scene; returns false when every solid was a missing optional mesh.
bool parse_scene(const Ctx& c, const YAML::Node& n, const std::string& key, SceneSpec& s) {
  if (n.IsScalar()) {
    const std::string v = n.Scalar();
    if (v == "paper:two-spheres" || v == "paper:two-cuboids") {
      s.builtin = v;
      s.name = v;
      s.default_resolution = v == "paper:two-spheres" ? 75 : 50;
      return true;
    }
    if (v.rfind("paper:", 0) == 0)
      c.fail(n, key, "unknown built-in scene '" + v + "' (paper:two-spheres, paper:two-cuboids)");
    const fs::path p = resolve_path(c, v);
    if (c.check_files && !fs::is_regular_file(p)) c.fail(n, key, "file not found: " + p.string());
    s.name = p.stem().string();
    if (volume_format_from_extension(p)) {  // .vol .binvox .nrrd .vti .raw
      s.volume = p;
    } else {
      SolidSpec solid;
      solid.path = p;
      solid.name = s.name;
      s.solids.push_back(solid);
    }
    return true;
  }
  c.keys(n, key, {"name", "builtin", "volume", "solids", "allow_open", "allow_self_intersections"});
  const int sources = !!n["builtin"] + !!n["volume"] + !!n["solids"];
  if (sources != 1) c.fail(n, key, "needs exactly one of builtin, volume, solids");
  if (n["allow_open"]) s.allow_open = c.boolean(n["allow_open"], key + ".allow_open");
  if (n["allow_self_intersections"])
    s.allow_self_intersections =
        c.boolean(n["allow_self_intersections"], key + ".allow_self_intersections");
  if (n["builtin"]) {
    if (!parse_scene(c, n["builtin"], key + ".builtin", s)) return false;
    if (s.builtin.empty())
      c.fail(n["builtin"], key + ".builtin", "expected paper:two-spheres or paper:two-cuboids");
  } else if (n["volume"]) {
    s.volume = resolve_path(c, c.string(n["volume"], key + ".volume"));
    if (c.check_files && !fs::is_regular_file(s.volume))
      c.fail(n["volume"], key + ".volume", "file not found: " + s.volume.string());
    s.name = s.volume.stem().string();
  } else {
    const YAML::Node list = n["solids"];
    if (!list.IsSequence() || list.size() == 0)
      c.fail(list, key + ".solids", "expected a non-empty list of solids");
    for (std::size_t i = 0; i < list.size(); ++i) {
      SolidSpec solid;
      if (parse_solid(c, list[i], key + ".solids[" + std::to_string(i) + "]", solid))
        s.solids.push_back(solid);
    }
    for (const auto& solid : s.solids) s.name += (s.name.empty() ? "" : "+") + solid.name;
  }
  if (n["name"]) s.name = c.string(n["name"], key + ".name");
  if (s.solids.empty() && s.builtin.empty() && s.volume.empty()) {
    if (c.notes) c.notes->push_back("skipped scene '" + s.name + "': none of its meshes exists");
    return false;
  }
  return true;
}

// --- cameras --------------------------------------------------------------------------------

/// splitmix64: a portable deterministic generator (std distributions differ across libraries).
struct SplitMix {
  std::uint64_t s;
  std::uint64_t next() {
    std::uint64_t z = (s += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
  }
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }
};

void parse_cameras(const Ctx& c, const YAML::Node& n, std::vector<CameraSpec>& out) {
  for (const auto& e : c.items(n, "cameras")) {
    const std::string key = "cameras[" + std::to_string(out.size()) + "]";
    c.keys(e, key, {"ortho", "persp", "random", "name", "look_at", "up", "fov"});
    const int kinds = !!e["ortho"] + !!e["persp"] + !!e["random"];
    if (kinds != 1) c.fail(e, key, "needs exactly one of ortho, persp, random");
    if (e["random"]) {
      const YAML::Node r = e["random"];
      c.keys(r, key + ".random", {"count", "seed", "kind", "distance"});
      if (!r["count"]) c.fail(r, key + ".random", "missing key 'count'");
      const int count = c.integer(r["count"], key + ".random.count", 1, 10000);
      const int seed = r["seed"] ? c.integer(r["seed"], key + ".random.seed", 0, 1 << 30) : 1;
      const std::string kind =
          r["kind"] ? c.string(r["kind"], key + ".random.kind") : std::string("ortho");
      if (kind != "ortho" && kind != "persp")
        c.fail(r["kind"], key + ".random.kind", "expected ortho or persp, got '" + kind + "'");
      const double dist = r["distance"] ? c.positive(r["distance"], key + ".random.distance") : 3.0;
      if (kind == "persp" && dist <= 1.0)
        c.fail(r["distance"], key + ".random.distance",
               "must be > 1 (in half-diagonals of the grid box) so the camera is outside the grid");
      if (kind == "ortho" && r["distance"])
        c.fail(r["distance"], key + ".random.distance", "only for kind persp");
      SplitMix rng{static_cast<std::uint64_t>(seed) * 0x2545f4914f6cdd1dull + 1};
      for (int i = 0; i < count; ++i) {
        const double z = 2 * rng.uniform() - 1, phi = 2 * M_PI * rng.uniform();
        const double rr = std::sqrt(std::max(0.0, 1 - z * z));
        const Vec3 d(rr * std::cos(phi), rr * std::sin(phi), z);
        CameraSpec cs;
        cs.perspective = kind == "persp";
        cs.vec = d;
        if (cs.perspective) {
          cs.distance = dist;  // centre = grid centre + dist · half-diagonal · d (runner)
          cs.label = "persp-random:" + fmt_vec(d) + "@" + fmt_num(dist);
          cs.name = "random " + std::to_string(i);
        } else {
          cs.label = "ortho:" + fmt_vec(d);
          cs.name = "random " + std::to_string(i);
        }
        out.push_back(cs);
      }
      continue;
    }
    CameraSpec cs;
    cs.perspective = !!e["persp"];
    const std::string kk = key + (cs.perspective ? ".persp" : ".ortho");
    cs.vec = c.vec3(e[cs.perspective ? "persp" : "ortho"], kk);
    if (e["up"]) cs.up = c.vec3(e["up"], key + ".up");
    if (cs.perspective) {
      if (e["look_at"]) cs.look_at = c.vec3(e["look_at"], key + ".look_at");
      if (e["fov"]) {
        cs.fov = c.number(e["fov"], key + ".fov");
        if (!(cs.fov > 0 && cs.fov < 180)) c.fail(e["fov"], key + ".fov", "must be in (0, 180)");
      }
    } else {
      if (e["look_at"]) c.fail(e["look_at"], key + ".look_at", "only perspective cameras");
      if (e["fov"]) c.fail(e["fov"], key + ".fov", "only perspective cameras");
    }
    try {
      if (cs.perspective)
        (void)Camera::perspective(cs.vec, cs.look_at.value_or(cs.vec + Vec3(0, 0, -1)), cs.up,
                                  cs.fov);
      else
        (void)Camera::orthographic(cs.vec, cs.up);
    } catch (const InvalidInput& ex) {
      c.fail(e, key, ex.what());
    }
    cs.label = (cs.perspective ? "persp:" : "ortho:") + fmt_vec(cs.vec);
    if (cs.look_at) cs.label += ";look_at=" + fmt_vec(*cs.look_at);
    if (e["up"]) cs.label += ";up=" + fmt_vec(cs.up);
    if (e["fov"]) cs.label += ";fov=" + fmt_num(cs.fov);
    cs.name = e["name"] ? c.string(e["name"], key + ".name") : cs.label;
    out.push_back(cs);
  }
  std::set<std::string> seen;
  for (const auto& cs : out)
    if (!seen.insert(cs.label).second) c.fail(n, "cameras", "duplicate camera " + cs.label);
}

// --- ray_pairs --------------------------------------------------------------------------------

/// `ray_pairs: true | false | {rays: [A, B], panel: NAME, magnify: K}` (after the axes and zip).
void parse_ray_pairs(const Ctx& c, const YAML::Node& n, Config& cfg) {
  RayPairsSpec& rp = cfg.ray_pairs;
  if (n.IsScalar()) {
    rp.enabled = c.boolean(n, "ray_pairs");
  } else {
    c.keys(n, "ray_pairs", {"rays", "panel", "magnify"});
    rp.enabled = true;
    if (const YAML::Node r = n["rays"]) {
      if (!r.IsSequence() || r.size() != 2)
        c.fail(r, "ray_pairs.rays", "expected a list of 2 ray models, got " + kind_name(r));
      rp.first = canonical(c, "rays", r[0], "ray_pairs.rays[0]");
      rp.second = canonical(c, "rays", r[1], "ray_pairs.rays[1]");
      if (rp.first == rp.second)
        c.fail(r, "ray_pairs.rays", "the two ray models are the same ('" + rp.first + "')");
    }
    if (const YAML::Node p = n["panel"]) {
      rp.panel = c.string(p, "ray_pairs.panel");
      if (rp.panel.empty() ||
          rp.panel.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ"
                                     "0123456789_-.") != std::string::npos)
        c.fail(p, "ray_pairs.panel", "use letters, digits, '_', '-', '.' only (it names a file)");
    }
    if (n["magnify"]) rp.magnify = c.integer(n["magnify"], "ray_pairs.magnify", 1, 16);
  }
  if (!rp.enabled) return;
  if (!cfg.has_cameras) c.fail(n, "ray_pairs", "needs cameras");
  const Axis* rays = cfg.axis("rays");
  for (const std::string& v : {rp.first, rp.second})
    if (std::find(rays->values.begin(), rays->values.end(), v) == rays->values.end())
      c.fail(n, "ray_pairs",
             "ray model '" + v + "' is not a value of the rays axis (add it to rays)");
  for (const auto& z : cfg.zip)
    if (std::find(z.begin(), z.end(), "rays") != z.end())
      c.fail(n, "ray_pairs", "needs rays as a plain axis, not zipped");
}

// --- panels ---------------------------------------------------------------------------------

void parse_panels(const Ctx& c, const YAML::Node& n, Config& cfg) {
  if (!n.IsSequence()) c.fail(n, "images.panels", "expected a list, got " + kind_name(n));
  std::set<std::string> names;
  for (std::size_t i = 0; i < n.size(); ++i) {
    const YAML::Node p = n[i];
    const std::string key = "images.panels[" + std::to_string(i) + "]";
    c.keys(p, key, {"name", "title", "rows", "cols", "where", "exact_row", "crop", "magnify"});
    PanelSpec ps;
    if (!p["name"]) c.fail(p, key, "missing key 'name'");
    ps.name = c.string(p["name"], key + ".name");
    if (ps.name.empty() ||
        ps.name.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOP"
                                  "QRSTUVWXYZ0123456789_-.") != std::string::npos)
      c.fail(p["name"], key + ".name", "use letters, digits, '_', '-', '.' only");
    if (!names.insert(ps.name).second) c.fail(p["name"], key + ".name", "duplicate panel name");
    if (p["title"]) ps.title = c.string(p["title"], key + ".title");
    for (const char* rc : {"rows", "cols"}) {
      if (!p[rc]) continue;
      std::string a = axis_alias(c.string(p[rc], key + "." + rc));
      if (!cfg.axis(a)) c.fail(p[rc], key + "." + rc, "not a sweep axis: '" + a + "'");
      (std::string(rc) == "rows" ? ps.rows : ps.cols) = a;
    }
    if (p["where"]) {
      const YAML::Node w = p["where"];
      if (!w.IsMap()) c.fail(w, key + ".where", "expected a mapping axis: value");
      for (auto it = w.begin(); it != w.end(); ++it) {
        const std::string a = axis_alias(it->first.Scalar());
        const std::string wk = key + ".where." + it->first.Scalar();
        const Axis* ax = cfg.axis(a);
        if (!ax) c.fail(it->first, wk, "not a sweep axis");
        std::string v;
        if (a == "camera") {
          const std::string s = c.string(it->second, wk);
          for (const auto& cs : cfg.cameras)
            if (cs.name == s || cs.label == s) v = cs.label;
          if (v.empty()) c.fail(it->second, wk, "no camera named '" + s + "'");
        } else {
          v = canonical(c, a, it->second, wk);
        }
        if (std::find(ax->values.begin(), ax->values.end(), v) == ax->values.end())
          c.fail(it->second, wk, "value '" + v + "' is not in the sweep");
        ps.where.emplace_back(a, v);
      }
    }
    if (p["exact_row"]) ps.exact_row = c.boolean(p["exact_row"], key + ".exact_row");
    if (p["crop"]) {
      const YAML::Node cr = p["crop"];
      if (!cr.IsSequence() || cr.size() != 4)
        c.fail(cr, key + ".crop", "expected [x, y, w, h] (fractions of the image)");
      for (int k = 0; k < 4; ++k) {
        ps.crop[k] = c.number(cr[k], key + ".crop[" + std::to_string(k) + "]");
        if (ps.crop[k] < 0 || ps.crop[k] > 1)
          c.fail(cr[k], key + ".crop", "fractions must be in [0, 1]");
      }
      if (ps.crop[2] <= 0 || ps.crop[3] <= 0 || ps.crop[0] + ps.crop[2] > 1 + 1e-12 ||
          ps.crop[1] + ps.crop[3] > 1 + 1e-12)
        c.fail(cr, key + ".crop", "the rectangle must be non-empty and inside the image");
      ps.has_crop = true;
    }
    if (p["magnify"]) ps.magnify = c.integer(p["magnify"], key + ".magnify", 1, 16);
    if (ps.exact_row) cfg.images.exact = true;
    cfg.images.panels.push_back(ps);
  }
}

}  // namespace

// --- the config -----------------------------------------------------------------------------

Config parse_config(const std::string& text, const std::string& filename, const fs::path& base_dir,
                    const ParseOptions& options) {
  Config cfg;
  cfg.source = filename;
  cfg.text = text;
  cfg.base_dir = base_dir;
  Ctx c(filename);
  c.base = base_dir;
  c.check_files = options.check_files;
  c.notes = &cfg.notes;
  {
    const fs::path b = fs::absolute(base_dir).lexically_normal();
    const bool in_tree = b.filename() == "configs" && b.parent_path().filename() == "experiments";
    c.repo = in_tree ? b.parent_path().parent_path() : fs::path(VOX_HARNESS_SOURCE_DIR);
  }
  const YAML::Node root = yaml::load(text, filename);
  if (!root.IsMap()) c.fail(root, "config", "expected a mapping at the top level");
  c.keys(root, "",
         {"name", "description", "scene", "grid", "voxelizer", "surface", "normals", "cameras",
          "criteria", "rays", "references", "metrics", "images", "zip", "ray_pairs"});

  cfg.name = root["name"] ? c.string(root["name"], "name") : fs::path(filename).stem().string();
  if (cfg.name.empty() ||
      cfg.name.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOP"
                                 "QRSTUVWXYZ0123456789_-.") != std::string::npos)
    c.fail(root["name"], "name", "use letters, digits, '_', '-', '.' only (it names a folder)");
  if (root["description"]) cfg.description = c.string(root["description"], "description");

  auto add_axis = [&](const std::string& name, const YAML::Node& n, const std::string& key) {
    Axis a;
    a.name = name;
    a.line = yaml::line(n);
    const auto list = c.items(n, key);
    for (std::size_t i = 0; i < list.size(); ++i) {
      const std::string v =
          canonical(c, name, list[i], n.IsSequence() ? key + "[" + std::to_string(i) + "]" : key);
      if (std::find(a.values.begin(), a.values.end(), v) != a.values.end())
        c.fail(list[i], key, "duplicate value '" + v + "'");
      a.values.push_back(v);
    }
    cfg.axes.push_back(a);
  };
  auto add_default_axis = [&](const std::string& name, std::vector<std::string> values) {
    cfg.axes.push_back({name, std::move(values), 0});
  };

  // scene
  if (!root["scene"]) c.fail(root, "scene", "missing (a built-in name, a file, or a mapping)");
  {
    const YAML::Node sn = root["scene"];
    const auto list = c.items(sn, "scene");
    Axis a{"scene", {}, yaml::line(sn)};
    for (std::size_t i = 0; i < list.size(); ++i) {
      SceneSpec s;
      const std::string key = sn.IsSequence() ? "scene[" + std::to_string(i) + "]" : "scene";
      if (!parse_scene(c, list[i], key, s)) continue;
      for (const auto& o : cfg.scenes)
        if (o.name == s.name) c.fail(list[i], key, "duplicate scene name '" + s.name + "'");
      a.values.push_back(s.name);
      cfg.scenes.push_back(s);
    }
    if (cfg.scenes.empty()) c.fail(sn, "scene", "no scene left (every mesh file is missing)");
    cfg.axes.push_back(a);
  }
  const bool all_geometry = std::all_of(cfg.scenes.begin(), cfg.scenes.end(),
                                        [](const SceneSpec& s) { return s.has_geometry(); });

  // grid
  if (const YAML::Node g = root["grid"]) {
    c.keys(g, "grid", {"resolution", "voxel_size", "padding"});
    if (g["resolution"] && g["voxel_size"])
      c.fail(g["voxel_size"], "grid.voxel_size", "give resolution or voxel_size, not both");
    if (g["resolution"]) add_axis("resolution", g["resolution"], "grid.resolution");
    if (g["voxel_size"]) add_axis("voxel_size", g["voxel_size"], "grid.voxel_size");
    if (g["padding"]) cfg.padding = c.integer(g["padding"], "grid.padding", 1, 64);
  }
  if (!cfg.axis("resolution") && !cfg.axis("voxel_size")) {
    int res = cfg.scenes.front().default_resolution;
    for (const auto& s : cfg.scenes)
      if (s.default_resolution != res) res = 64;
    add_default_axis("resolution", {std::to_string(res)});
  }

  // voxelizer, surface
  if (const YAML::Node v = root["voxelizer"]) {
    c.keys(v, "voxelizer", {"method", "components"});
    if (v["method"]) add_axis("method", v["method"], "voxelizer.method");
    if (v["components"]) add_axis("components", v["components"], "voxelizer.components");
  }
  if (!cfg.axis("method")) add_default_axis("method", {"fast"});
  if (!cfg.axis("components")) add_default_axis("components", {"keep-all"});
  if (const YAML::Node s = root["surface"]) {
    c.keys(s, "surface", {"border"});
    if (s["border"]) add_axis("border", s["border"], "surface.border");
  }
  if (!cfg.axis("border")) add_default_axis("border", {"6"});

  // normals
  if (root["normals"])
    add_axis("normals", root["normals"], "normals");
  else
    add_default_axis("normals", {default_normals(all_geometry)});  // as `vox --normals auto`
  if (!all_geometry)
    for (const auto& v : cfg.axis("normals")->values)
      if (v == "true" || v == "true:phong")
        c.fail(root["normals"], "normals",
               "'true' needs meshes or primitives; a scene is a volume file");

  // cameras and what depends on them
  cfg.has_cameras = !!root["cameras"];
  if (cfg.has_cameras) {
    parse_cameras(c, root["cameras"], cfg.cameras);
    Axis a{"camera", {}, yaml::line(root["cameras"])};
    for (const auto& cs : cfg.cameras) a.values.push_back(cs.label);
    cfg.axes.push_back(a);
    if (root["criteria"])
      add_axis("criterion", root["criteria"], "criteria");
    else
      add_default_axis("criterion", {"halfspace"});
    if (root["rays"])
      add_axis("rays", root["rays"], "rays");
    else
      add_default_axis("rays", {"26"});
    if (root["references"])
      add_axis("reference", root["references"], "references");
    else
      add_default_axis("reference", {all_geometry ? "mesh" : "cubes"});
    if (!all_geometry)
      for (const auto& v : cfg.axis("reference")->values)
        if (v == "mesh")
          c.fail(root["references"], "references",
                 "'mesh' needs meshes or primitives; a scene is a volume file");
  } else {
    for (const char* k : {"criteria", "rays", "references"})
      if (root[k]) c.fail(root[k], k, "needs cameras (a config without cameras measures normals)");
  }

  // metrics
  if (const YAML::Node m = root["metrics"]) {
    c.keys(
        m, "metrics",
        {"tau_image_px", "tau_depth_voxels", "coverage_refine", "pixels_per_voxel", "mesh_detail"});
    if (!cfg.has_cameras) c.fail(m, "metrics", "needs cameras");
    if (m["tau_image_px"]) add_axis("tau_image_px", m["tau_image_px"], "metrics.tau_image_px");
    if (m["tau_depth_voxels"])
      add_axis("tau_depth_voxels", m["tau_depth_voxels"], "metrics.tau_depth_voxels");
    if (m["coverage_refine"])
      cfg.coverage_refine = c.integer(m["coverage_refine"], "metrics.coverage_refine", 1, 8);
    if (m["pixels_per_voxel"]) {
      cfg.metrics_pixels_per_voxel = c.positive(m["pixels_per_voxel"], "metrics.pixels_per_voxel");
      if (cfg.metrics_pixels_per_voxel > 8)
        c.fail(m["pixels_per_voxel"], "metrics.pixels_per_voxel", "must be ≤ 8");
    }
    if (m["mesh_detail"])
      cfg.mesh_detail = c.integer(m["mesh_detail"], "metrics.mesh_detail", 1, 8);
  }
  if (cfg.has_cameras) {
    if (!cfg.axis("tau_image_px")) add_default_axis("tau_image_px", {"1"});
    if (!cfg.axis("tau_depth_voxels")) add_default_axis("tau_depth_voxels", {"1.5"});
  }

  // images
  if (const YAML::Node im = root["images"]) {
    c.keys(im, "images", {"cells", "exact", "errors", "pixels_per_voxel", "splat_px", "panels"});
    if (!cfg.has_cameras) c.fail(im, "images", "needs cameras");
    if (im["cells"]) cfg.images.cells = c.boolean(im["cells"], "images.cells");
    if (im["exact"]) cfg.images.exact = c.boolean(im["exact"], "images.exact");
    if (im["errors"]) cfg.images.errors = c.boolean(im["errors"], "images.errors");
    if (im["pixels_per_voxel"]) {
      cfg.images.pixels_per_voxel = c.positive(im["pixels_per_voxel"], "images.pixels_per_voxel");
      if (cfg.images.pixels_per_voxel > 16)
        c.fail(im["pixels_per_voxel"], "images.pixels_per_voxel", "must be ≤ 16");
    }
    if (im["splat_px"]) cfg.images.splat_px = c.positive(im["splat_px"], "images.splat_px");
    if (im["panels"]) {
      if (!cfg.images.cells) c.fail(im["panels"], "images.panels", "needs images.cells: true");
      parse_panels(c, im["panels"], cfg);
    }
  } else if (!cfg.has_cameras) {
    cfg.images.cells = false;
  }

  // zip
  if (const YAML::Node z = root["zip"]) {
    if (!z.IsSequence()) c.fail(z, "zip", "expected a list of lists of axis names");
    std::set<std::string> used;
    for (std::size_t i = 0; i < z.size(); ++i) {
      const std::string key = "zip[" + std::to_string(i) + "]";
      const YAML::Node g = z[i];
      if (!g.IsSequence() || g.size() < 2)
        c.fail(g, key, "expected a list of at least 2 axis names");
      std::vector<std::string> group;
      std::size_t len = 0;
      std::string first;
      for (std::size_t k = 0; k < g.size(); ++k) {
        const std::string a = axis_alias(c.string(g[k], key));
        const Axis* ax = cfg.axis(a);
        if (!ax) c.fail(g[k], key, "not a sweep axis: '" + a + "'");
        if (!used.insert(a).second) c.fail(g[k], key, "axis '" + a + "' is zipped twice");
        if (k == 0) {
          len = ax->values.size();
          first = a;
        } else if (ax->values.size() != len) {
          c.fail(g[k], key,
                 "axes " + first + " (" + std::to_string(len) + " values) and " + a + " (" +
                     std::to_string(ax->values.size()) + " values) differ in length");
        }
        group.push_back(a);
      }
      cfg.zip.push_back(group);
    }
  }
  if (const YAML::Node rp = root["ray_pairs"]) parse_ray_pairs(c, rp, cfg);
  return cfg;
}

// --- what a cell reads ----------------------------------------------------------------------

namespace {

std::string exact_num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.17g", v);
  return b;
}

std::string exact_vec(const Vec3& v) {
  return exact_num(v.x()) + "," + exact_num(v.y()) + "," + exact_num(v.z());
}

/// "file NAME SIZE HASH" of an input file: its name (the extension picks the reader) and its
/// content, not its folder (the key of a committed result does not depend on the checkout).
std::string file_identity(const fs::path& p, std::map<fs::path, std::string>& cache) {
  auto it = cache.find(p);
  if (it != cache.end()) return it->second;
  std::string id = "file " + p.filename().string();
  std::error_code ec;
  if (fs::is_regular_file(p, ec))
    id += " " + std::to_string(fs::file_size(p)) + " " + hex64(fnv1a64_file(p));
  else
    id += " missing";
  return cache.emplace(p, id).first->second;
}

const char* solid_kind(SolidSpec::Kind k) {
  switch (k) {
    case SolidSpec::Kind::Mesh:
      return "mesh";
    case SolidSpec::Kind::Ball:
      return "ball";
    case SolidSpec::Kind::Box:
      return "box";
    case SolidSpec::Kind::Ellipsoid:
      return "ellipsoid";
    case SolidSpec::Kind::Torus:
      return "torus";
    case SolidSpec::Kind::Cylinder:
      return "cylinder";
  }
  return "?";
}

std::string cell_inputs(const Config& cfg, const Cell& cell,
                        std::map<fs::path, std::string>& files) {
  std::string s;
  auto line = [&](const std::string& l) { s.append(l).append("\n"); };
  const SceneSpec& sc = cfg.scene(cell.get("scene"));
  line("scene.builtin=" + sc.builtin);
  if (!sc.volume.empty()) line("scene.volume=" + file_identity(sc.volume, files));
  for (const SolidSpec& so : sc.solids) {
    std::string l = std::string("scene.solid=") + solid_kind(so.kind) + " name=" + so.name;
    if (so.kind == SolidSpec::Kind::Mesh)
      l += " " + file_identity(so.path, files) + " scale=" + exact_vec(so.scale);
    if (so.decimate) l.append(" decimate=").append(std::to_string(so.decimate));
    if (so.subdivide) l.append(" subdivide=").append(std::to_string(so.subdivide));
    l += " rotation=";
    for (int i = 0; i < 9; ++i) l.append(i ? "," : "").append(exact_num(so.rotation(i / 3, i % 3)));
    l += " translate=" + exact_vec(so.translate);
    if (so.kind != SolidSpec::Kind::Mesh)
      l += " centre=" + exact_vec(so.centre) + " size=" + exact_vec(so.size);
    line(l);
  }
  line(std::string("scene.allow_open=") + (sc.allow_open ? "1" : "0"));
  line(std::string("scene.allow_self_intersections=") + (sc.allow_self_intersections ? "1" : "0"));
  line("grid.padding=" + std::to_string(cfg.padding));
  if (cfg.has_cameras) {
    const CameraSpec& cs = cfg.camera(cell.get("camera"));
    std::string l = std::string("camera=") + (cs.perspective ? "persp " : "ortho ") +
                    exact_vec(cs.vec) + " up=" + exact_vec(cs.up) + " fov=" + exact_num(cs.fov) +
                    " distance=" + exact_num(cs.distance);
    if (cs.look_at) l += " look_at=" + exact_vec(*cs.look_at);
    line(l);
    line("metrics.coverage_refine=" + std::to_string(cfg.coverage_refine));
    line("metrics.pixels_per_voxel=" + exact_num(cfg.metrics_pixels_per_voxel));
    line("metrics.mesh_detail=" + std::to_string(cfg.mesh_detail));
    line(std::string("images=") + (cfg.images.cells ? "cells " : "") +
         (cfg.images.exact ? "exact " : "") + (cfg.images.errors ? "errors " : "") +
         "pixels_per_voxel=" + exact_num(cfg.images.pixels_per_voxel) +
         " splat_px=" + exact_num(cfg.images.splat_px));
    if (is_ray_pair_cell(cfg, cell))
      line("ray_pairs=" + cfg.ray_pairs.first + "," + cfg.ray_pairs.second);
  }
  return s;
}

}  // namespace

std::string cell_inputs(const Config& config, const Cell& cell) {
  std::map<fs::path, std::string> files;
  return cell_inputs(config, cell, files);
}

std::vector<Cell> expand(const Config& config) {
  std::map<fs::path, std::string> files;  // identities of the input files, each read once
  // Groups of axes that vary together: zipped groups, else one axis each; ordered by the
  // position of their first axis in the sweep.
  std::vector<std::vector<std::size_t>> groups;
  std::vector<int> group_of(config.axes.size(), -1);
  for (const auto& z : config.zip) {
    std::vector<std::size_t> g;
    for (const auto& name : z)
      for (std::size_t a = 0; a < config.axes.size(); ++a)
        if (config.axes[a].name == name) g.push_back(a);
    std::sort(g.begin(), g.end());
    for (auto a : g) group_of[a] = static_cast<int>(groups.size());
    groups.push_back(g);
  }
  std::vector<std::vector<std::size_t>> ordered;
  std::vector<bool> done(groups.size(), false);
  for (std::size_t a = 0; a < config.axes.size(); ++a) {
    if (group_of[a] < 0) {
      ordered.push_back({a});
    } else if (!done[group_of[a]]) {
      done[group_of[a]] = true;
      ordered.push_back(groups[group_of[a]]);
    }
  }
  std::size_t total = 1;
  for (const auto& g : ordered) total *= config.axes[g[0]].values.size();
  std::vector<Cell> cells;
  cells.reserve(total);
  std::vector<std::size_t> pick(config.axes.size(), 0);
  for (std::size_t n = 0; n < total; ++n) {
    std::size_t r = n;
    for (std::size_t gi = ordered.size(); gi-- > 0;) {
      const std::size_t len = config.axes[ordered[gi][0]].values.size();
      for (auto a : ordered[gi]) pick[a] = r % len;
      r /= len;
    }
    Cell cell;
    cell.index = n;
    std::string canon;
    for (std::size_t a = 0; a < config.axes.size(); ++a) {
      const auto& ax = config.axes[a];
      cell.params.emplace_back(ax.name, ax.values[pick[a]]);
      canon += ax.name + "=" + ax.values[pick[a]] + "\n";
      if (ax.values.size() > 1) {
        std::string v = ax.values[pick[a]];
        if (ax.name == "camera") v = config.camera(v).name;
        cell.label += (cell.label.empty() ? "" : " ") + ax.name + "=" + v;
      }
    }
    // The key covers everything the row depends on: the parameters and what the cell reads
    // of the rest of the config (resume reuses a row only under the same key).
    cell.key = hex64(fnv1a64(canon + "--\n" + cell_inputs(config, cell, files)));
    if (cell.label.empty()) cell.label = config.name;
    cells.push_back(std::move(cell));
  }
  return cells;
}

// --- loading --------------------------------------------------------------------------------

namespace {

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  if (!in) throw IoError(p.string() + ": cannot read the config");
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace

Config load_config(const std::string& name_or_path, const ParseOptions& options) {
  const fs::path p(name_or_path);
  if (fs::is_regular_file(p))
    return parse_config(slurp(p), p.string(), fs::absolute(p).parent_path(), options);
  const bool is_name = name_or_path.find('/') == std::string::npos && p.extension() != ".yaml" &&
                       p.extension() != ".yml";
  if (is_name) {
    for (const fs::path& dir : {fs::current_path() / "experiments" / "configs",
                                fs::path(VOX_HARNESS_SOURCE_DIR) / "experiments" / "configs"}) {
      const fs::path f = dir / (name_or_path + ".yaml");
      if (fs::is_regular_file(f)) {
        // Name the file relative to the current folder when it is below it (portable meta.json).
        const fs::path rel = f.lexically_relative(fs::current_path());
        const bool below = !rel.empty() && *rel.begin() != "..";
        return parse_config(slurp(f), below ? rel.string() : f.string(),
                            fs::absolute(f).parent_path(), options);
      }
    }
    const std::string text = embedded_config(name_or_path);
    if (!text.empty()) {
      const fs::path dir = fs::path(VOX_HARNESS_SOURCE_DIR) / "experiments" / "configs";
      return parse_config(text, "builtin:" + name_or_path,
                          fs::is_directory(dir) ? dir : fs::current_path(), options);
    }
  }
  std::string known;
  for (const auto& n : embedded_config_names()) known += (known.empty() ? "" : ", ") + n;
  throw IoError(name_or_path + ": no such config file or name (built-in names: " + known + ")");
}

// --- ray pairs (config key ray_pairs: which cells are pair cells) ------------------------------

bool is_free_axis(const std::string& a) {
  return a == "reference" || a == "tau_image_px" || a == "tau_depth_voxels";
}

bool is_pair_value(const Config& cfg, const std::string& axis, const std::string& value) {
  if (axis == "rays") return value == cfg.ray_pairs.first;
  if (!is_free_axis(axis)) return true;
  const Axis* a = cfg.axis(axis);
  return !a || a->values.empty() || value == a->values.front();
}

bool is_ray_pair_cell(const Config& cfg, const Cell& cell) {
  if (!cfg.ray_pairs.enabled) return false;
  return std::all_of(cell.params.begin(), cell.params.end(),
                     [&](const auto& p) { return is_pair_value(cfg, p.first, p.second); });
}

}  // namespace vox::harness
