// SPDX-License-Identifier: GPL-3.0-or-later
#include "sweep.hpp"
#include "camera_option.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <stdexcept>

#include "../harness/run_info.hpp"
#include "../harness/text_util.hpp"  // Stopwatch
#include "../harness/yaml_util.hpp"
#include "vox/core/error.hpp"
#include "vox/core/file.hpp"
#include "vox/exact/exact.hpp"
#include "vox/io/volume.hpp"
#include "vox/scene/reference.hpp"

// The harness's CSV table and sweep folder (shards, meta.json, resume, merge checks).
#include "../harness/report.hpp"
#include "../harness/sweep_dir.hpp"
#include "../harness/table.hpp"

namespace vox::conjecture {

namespace fs = std::filesystem;
using cli::Stopwatch;
using harness::Table;

// --- config ---------------------------------------------------------------------------------

namespace {

fs::path resolve(const std::string& p, const fs::path& base) {
  if (p.rfind("repo:", 0) == 0) return fs::path(VOX_CONJECTURE_SOURCE_DIR) / p.substr(5);
  const fs::path q(p);
  return q.is_absolute() ? q : base / q;
}

bool is_mesh_file(const fs::path& p) {
  std::string e = p.extension().string();
  std::transform(e.begin(), e.end(), e.begin(), [](unsigned char c) { return std::tolower(c); });
  return e == ".off" || e == ".obj" || e == ".ply" || e == ".stl";
}

}  // namespace

StudyConfig parse_study_config(const std::string& text, const std::string& filename,
                               const fs::path& base_dir) {
  const harness::yaml::Reader c(filename);
  const YAML::Node root = harness::yaml::load(text, filename);
  if (!root.IsMap()) throw InvalidInput(filename + ": expected a YAML mapping");
  c.keys(root, "",
         {"kind", "name", "description", "seed", "resolutions", "views", "persp_distance",
          "normals", "criterion", "budget", "mesh_reference", "witnesses", "families"});
  StudyConfig cfg;
  cfg.source = filename;
  cfg.text = text;
  if (!root["kind"] || c.string(root["kind"], "kind") != "conjecture")
    c.fail(root["kind"] ? root["kind"] : root, "kind", "expected 'kind: conjecture'");
  if (root["name"]) cfg.name = c.string(root["name"], "name");
  if (cfg.name.empty() || cfg.name.find('/') != std::string::npos)
    c.fail(root["name"], "name", "expected a non-empty name without '/'");
  if (root["description"]) cfg.description = c.string(root["description"], "description");
  if (root["seed"]) cfg.seed = c.count(root["seed"], "seed");
  if (root["resolutions"]) cfg.resolutions = c.integers(root["resolutions"], "resolutions", 8, 128);
  if (const auto v = root["views"]) {
    c.keys(v, "views", {"ortho", "persp"});
    if (v["ortho"]) cfg.ortho_views = c.integer(v["ortho"], "views.ortho");
    if (v["persp"]) cfg.persp_views = c.integer(v["persp"], "views.persp");
    if (cfg.ortho_views < 0 || cfg.persp_views < 0 || cfg.ortho_views + cfg.persp_views < 1 ||
        cfg.ortho_views + cfg.persp_views > 1000)
      c.fail(v, "views", "expected 0..1000 views of each kind, at least one in all");
  }
  if (const auto d = root["persp_distance"]) {
    const auto v = d.IsSequence() && d.size() == 2
                       ? std::vector<double>{c.number(d[0], "persp_distance"),
                                             c.number(d[1], "persp_distance")}
                       : std::vector<double>{};
    if (v.size() != 2 || !(v[0] >= 1.0) || !(v[1] >= v[0]) || !std::isfinite(v[1]))
      c.fail(d, "persp_distance", "expected [MIN, MAX] with 1 <= MIN <= MAX (world units)");
    cfg.persp_min = v[0], cfg.persp_max = v[1];
  }
  try {
    if (root["normals"]) cfg.normals = NormalSpec::parse(c.string(root["normals"], "normals"));
    if (root["criterion"])
      cfg.criterion = Criterion::parse(c.string(root["criterion"], "criterion"));
  } catch (const InvalidInput& e) {
    c.fail(root["normals"] ? root["normals"] : root["criterion"], "normals/criterion", e.what());
  }
  if (cfg.normals.kind == NormalSpec::Kind::True)
    c.fail(root["normals"], "normals",
           "'true' needs the source solid, which a witness volume does not have; use tw, zh, pca "
           "or cd");
  if (const auto b = root["budget"]) {
    c.keys(b, "budget", {"cases", "seconds"});
    if (b["cases"]) cfg.budget_cases = c.count(b["cases"], "budget.cases");
    if (b["seconds"]) cfg.budget_seconds = c.number(b["seconds"], "budget.seconds");
    if (!(cfg.budget_seconds >= 0)) c.fail(b["seconds"], "budget.seconds", "expected >= 0");
  }
  if (const auto m = root["mesh_reference"]) {
    c.keys(m, "mesh_reference", {"enabled", "detail"});
    if (m["enabled"]) cfg.mesh_reference = c.boolean(m["enabled"], "mesh_reference.enabled");
    if (m["detail"]) cfg.mesh_detail = c.integer(m["detail"], "mesh_reference.detail");
    if (cfg.mesh_detail < 1 || cfg.mesh_detail > 7)
      c.fail(m["detail"], "mesh_reference.detail", "expected 1..7");
  }
  if (const auto w = root["witnesses"]) {
    c.keys(w, "witnesses", {"per_kind", "shrink_seconds", "max_trials", "classes"});
    if (w["max_trials"]) cfg.shrink_trials = c.integer(w["max_trials"], "witnesses.max_trials");
    if (w["classes"]) {
      const std::string v = c.string(w["classes"], "witnesses.classes");
      if (v != "claimed" && v != "all")
        c.fail(w["classes"], "witnesses.classes",
               "expected 'claimed' (the hypotheses the paper claims) or 'all' (every hypothesis)");
      cfg.witnesses_all_classes = v == "all";
    }
    if (w["per_kind"]) cfg.witnesses_per_kind = c.integer(w["per_kind"], "witnesses.per_kind");
    if (w["shrink_seconds"])
      cfg.shrink_seconds = c.number(w["shrink_seconds"], "witnesses.shrink_seconds");
    if (cfg.witnesses_per_kind < 0 || !(cfg.shrink_seconds >= 0) || cfg.shrink_trials < 1)
      c.fail(w, "witnesses", "expected per_kind >= 0, shrink_seconds >= 0, max_trials >= 1");
  }
  const auto fams = root["families"];
  if (!fams || !fams.IsSequence() || fams.size() == 0)
    c.fail(fams ? fams : root, "families", "expected a non-empty list");
  // thickness: a number, a list of numbers or {from, to, step} (voxels, each in (0, 64]).
  auto thickness_values = [&](const YAML::Node& n) {
    std::vector<double> v;
    auto add = [&](const YAML::Node& x, double t) {
      if (!(t > 0 && t <= 64)) {
        char b[32];
        std::snprintf(b, sizeof b, "%g", t);
        c.fail(x, "thickness", std::string(b) + " outside (0, 64] voxels");
      }
      v.push_back(t);
    };
    if (n.IsScalar()) {
      add(n, c.number(n, "thickness"));
    } else if (n.IsSequence() && n.size() > 0) {
      for (const auto& x : n) add(x, c.number(x, "thickness"));
    } else if (n.IsMap() && n["from"] && n["to"] && n["step"]) {
      c.keys(n, "thickness", {"from", "to", "step"});
      const double from = c.number(n["from"], "thickness"), to = c.number(n["to"], "thickness"),
                   step = c.number(n["step"], "thickness");
      if (!(step > 0) || !std::isfinite(step)) c.fail(n, "thickness", "step must be > 0");
      if (!(from <= to) || !std::isfinite(to)) c.fail(n, "thickness", "expected from <= to");
      if ((to - from) / step > 999 + 1e-9) c.fail(n, "thickness", "more than 1000 values");
      // from + k·step, rounded to 1e-9 voxel so that 1 + 0.1·k prints as 1.1, 1.2, ...
      for (int k = 0; from + k * step <= to + 1e-9 * step; ++k)
        add(n, std::round((from + k * step) * 1e9) / 1e9);
    } else {
      c.fail(n, "thickness",
             "expected a number, a non-empty list of numbers or {from: A, to: B, step: S}");
    }
    return v;
  };
  // normals: `random` or a list of vectors [[x, y, z], ...] (normalised).
  auto normal_values = [&](const YAML::Node& n) {
    std::vector<Vec3> v;
    if (n.IsScalar() && n.Scalar() == "random") return v;
    if (!n.IsSequence() || n.size() == 0)
      c.fail(n, "normals", "expected 'random' or a non-empty list of vectors [[x, y, z], ...]");
    for (const auto& x : n) {
      if (!x.IsSequence() || x.size() != 3)
        c.fail(x, "normals", "expected [x, y, z] for each normal (a list of lists)");
      const Vec3 u(c.number(x[0], "normals"), c.number(x[1], "normals"), c.number(x[2], "normals"));
      if (!u.allFinite() || u.norm() < 1e-9) c.fail(x, "normals", "zero or non-finite vector");
      v.push_back(u.normalized());
    }
    return v;
  };
  for (const auto& f : fams) {
    c.keys(f, "families",
           {"family", "count", "resolutions", "files", "dilate6", "thickness", "normals",
            "occluder", "far", "aligned"});
    FamilySpec fs_;
    if (!f["family"]) c.fail(f, "families", "every entry needs 'family'");
    try {
      fs_.family = parse_family(c.string(f["family"], "family"));
    } catch (const InvalidInput& e) {
      c.fail(f["family"], "family", e.what());
    }
    fs_.count = f["count"] ? c.integer(f["count"], "count") : 1;
    if (fs_.count < 0 || fs_.count > 100000) c.fail(f["count"], "count", "expected 0..100000");
    if (f["resolutions"]) fs_.resolutions = c.integers(f["resolutions"], "resolutions", 8, 128);
    if (f["dilate6"]) fs_.dilate6 = c.boolean(f["dilate6"], "dilate6");
    const bool set_params =
        fs_.family == Family::Slab || fs_.family == Family::Shell || fs_.family == Family::Occluder;
    if (f["thickness"]) {
      if (!set_params)
        c.fail(f["thickness"], "thickness", "only for the slab, shell and occluder families");
      fs_.thickness = thickness_values(f["thickness"]);
    }
    if (f["normals"]) {
      if (!set_params)
        c.fail(f["normals"], "normals", "only for the slab, shell and occluder families");
      fs_.normals = normal_values(f["normals"]);
    }
    if (f["aligned"]) {
      if (fs_.family != Family::Occluder)
        c.fail(f["aligned"], "aligned", "only for the occluder family");
      fs_.aligned = c.boolean(f["aligned"], "aligned");
    }
    for (const char* k : {"occluder", "far"}) {
      if (!f[k]) continue;
      if (fs_.family != Family::Occluder) c.fail(f[k], k, "only for the occluder family");
      const std::string v = c.string(f[k], k);
      try {
        if (k[0] == 'o')
          fs_.occluder = parse_occluder_kind(v);
        else
          fs_.far = parse_far_kind(v);
      } catch (const InvalidInput& e) {
        c.fail(f[k], k, e.what());
      }
    }
    if (fs_.family == Family::Mesh) {
      if (!f["files"] || !f["files"].IsSequence())
        c.fail(f, "files", "the mesh family needs a list 'files' (files or folders)");
      for (const auto& p : f["files"]) {
        const fs::path path = resolve(c.string(p, "files"), base_dir);
        if (fs::is_directory(path)) {
          std::vector<fs::path> found;
          for (const auto& e : fs::directory_iterator(path))
            if (e.is_regular_file() && is_mesh_file(e.path())) found.push_back(e.path());
          std::sort(found.begin(), found.end());
          for (const auto& m : found) {
            // Only closed, valid meshes take part; the others are listed in the notes.
            try {
              TriangleMesh mesh = read_mesh(m);
              const MeshReport rep = validate(mesh);
              if (!rep.is_closed() || !rep.is_manifold() || !rep.is_oriented() ||
                  rep.duplicate_faces || rep.self_intersections) {
                cfg.notes.push_back(m.string() + ": skipped (" + rep.defects() + ")");
                continue;
              }
            } catch (const Error& e) {
              cfg.notes.push_back(m.string() + ": skipped (" + e.what() + ")");
              continue;
            }
            fs_.meshes.push_back(m);
          }
        } else if (fs::is_regular_file(path)) {
          fs_.meshes.push_back(path);
        } else {
          cfg.notes.push_back(path.string() + ": not found (meshes from it skipped)");
        }
      }
    }
    cfg.families.push_back(std::move(fs_));
  }
  return cfg;
}

StudyConfig load_study_config(const fs::path& path) {
  if (!fs::is_regular_file(path)) throw IoError(path.string() + ": config not found");
  return parse_study_config(harness::slurp(path), path.string(), path.parent_path());
}

std::vector<ShapeSpec> shape_list(const StudyConfig& cfg) {
  // Per family: its shapes, each a group of resolutions.
  std::vector<std::vector<std::vector<ShapeSpec>>> groups;
  for (const auto& f : cfg.families) {
    std::vector<std::vector<ShapeSpec>> g;
    const auto& res = f.resolutions.empty() ? cfg.resolutions : f.resolutions;
    // Set parameters: every (thickness, normal) combination, each with `count` indices (the
    // same index: the same random pose and sizes); none set: one combination, as before.
    const std::size_t nt = std::max<std::size_t>(1, f.thickness.size());
    const std::size_t nn = std::max<std::size_t>(1, f.normals.size());
    for (int i = 0; i < f.count; ++i) {
      const std::size_t files = f.family == Family::Mesh ? f.meshes.size() : 1;
      for (std::size_t ti = 0; ti < nt; ++ti)
        for (std::size_t ni = 0; ni < nn; ++ni)
          for (std::size_t m = 0; m < files; ++m) {
            std::vector<ShapeSpec> one;
            for (int r : res) {
              ShapeSpec s;
              s.family = f.family;
              s.index = i;
              s.resolution = r;
              s.seed = cfg.seed;
              s.dilate6 = f.dilate6;
              if (f.family == Family::Mesh) {
                s.mesh = f.meshes[m];
                s.mesh_name = f.meshes[m].stem().string();
              }
              if (!f.thickness.empty()) s.thickness = f.thickness[ti];
              if (!f.normals.empty()) {
                s.normal = f.normals[ni];
                s.normal_index = static_cast<int>(ni);
              }
              s.occluder = f.occluder;
              s.far = f.far;
              s.aligned = f.aligned;
              one.push_back(s);
            }
            g.push_back(std::move(one));
          }
    }
    groups.push_back(std::move(g));
  }
  std::vector<ShapeSpec> out;
  std::set<std::string> ids;
  const std::size_t views = static_cast<std::size_t>(cfg.ortho_views + cfg.persp_views);
  std::size_t cases = 0;
  for (std::size_t round = 0;; ++round) {
    bool any = false;
    for (const auto& g : groups) {
      if (round >= g.size()) continue;
      any = true;
      for (const auto& s : g[round]) {
        if (cfg.budget_cases && cases >= cfg.budget_cases) return out;
        if (!ids.insert(s.id()).second) continue;  // the same family listed twice
        out.push_back(s);
        cases += views;
      }
    }
    if (!any) break;
  }
  return out;
}

std::vector<Camera> shape_views(const StudyConfig& cfg, const ShapeSpec& s) {
  // Seeded by the shape without its resolution: a shape has the same views at every resolution.
  Rng r(
      mix_seed(cfg.seed, "views/" + std::string(to_string(s.family)) + "/" + s.mesh_name, s.index));
  // Occluder scenes: directions within 30° of the occluder's normal, through the occluder.
  if (s.family == Family::Occluder)
    return occluder_views(s, r, cfg.ortho_views, cfg.persp_views, cfg.persp_min, cfg.persp_max);
  std::vector<Camera> v;
  for (int i = 0; i < cfg.ortho_views; ++i) v.push_back(Camera::orthographic(r.unit_vector()));
  for (int i = 0; i < cfg.persp_views; ++i) {
    const Vec3 c = r.unit_vector() * r.uniform(cfg.persp_min, cfg.persp_max);
    const Vec3 look(r.uniform(-0.05, 0.05), r.uniform(-0.05, 0.05), r.uniform(-0.05, 0.05));
    v.push_back(Camera::perspective(c, look));
  }
  return v;
}

// --- one shape ------------------------------------------------------------------------------

namespace {

std::string num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.6g", v);
  return b;
}

/// The disagreement kinds that are counted (Kind::None excluded), in column order.
constexpr std::array<Kind, 4> kCounted = {Kind::FirstStep, Kind::ThroughInside,
                                          Kind::GrazingSurface, Kind::Blocked26};

std::vector<std::string> shape_header() {
  std::vector<std::string> h = {"order",  "shape",   "family",  "index",  "res",
                                "voxels", "dropped", "surface", "inside", "hypotheses"};
  for (const auto& [k, v] : check_list(Topology{})) h.push_back(k);
  for (const auto& [k, v] : ShapeSpec{}.params()) h.push_back(k);
  h.insert(h.end(), {"reference", "views", "time_s", "description"});
  return h;
}

/// Per kind: the count, the opportunities (points where the 6-ray made the kind possible), how
/// many of the kind's points each exact reference calls visible, and the first point "i j k".
std::vector<std::string> case_header() {
  std::vector<std::string> h = {"order",      "shape",  "family",   "res",
                                "hypotheses", "view",   "camera",   "projection",
                                "surface",    "tested", "visible6", "visible26"};
  for (Kind k : kCounted) {
    const std::string n = to_string(k);
    h.insert(h.end(), {n, n + "_possible", n + "_cubes_visible", n + "_mesh_visible", n + "_at"});
  }
  h.insert(h.end(), {"through_inside_other", "first_step_inside", "first_step_inside_cubes_visible",
                     "first_step_inside_mesh_visible", "exact_cubes", "err6_cubes", "err26_cubes",
                     "exact_mesh", "err6_mesh", "err26_mesh", "steps6", "steps26"});
  return h;
}

const std::vector<std::string> kShapeHeader = shape_header();
const std::vector<std::string> kCaseHeader = case_header();
const std::vector<std::string> kDisHeader = {
    "order", "shape",  "hypotheses", "view",    "camera",    "kind",        "i",         "j",
    "k",     "state6", "blocker6",   "state26", "blocker26", "exact_cubes", "exact_mesh"};
const std::vector<std::string> kWitHeader = {"order",        "witness", "shape",   "hypotheses",
                                             "view",         "kind",    "camera",  "voxels_before",
                                             "voxels_after", "trials",  "minimal", "time_s"};

struct ShapeRows {
  std::vector<std::string> shape;
  std::vector<std::vector<std::string>> cases, dis;
};

/// A voxel as witness.json writes it: [i, j, k].
nlohmann::ordered_json coord_json(Coord c) {
  return {c.i, c.j, c.k};
}
std::string coord_cell(Coord c) {
  return std::to_string(c.i) + " " + std::to_string(c.j) + " " + std::to_string(c.k);
}

/// Shrink one disagreement and save its folder; returns its witnesses.csv row.
std::vector<std::string> save_witness(const StudyConfig& cfg, const fs::path& out,
                                      const WitnessHook& hook, const std::string& order,
                                      const ShapeSpec& spec, const std::string& id, int view,
                                      const Camera& cam, const Witness& w0) {
  Stopwatch sw;
  ShrinkOptions so;
  so.normals = cfg.normals;
  so.criterion = cfg.criterion;
  so.seconds = cfg.shrink_seconds;
  so.max_trials = cfg.shrink_trials;
  ShrinkReport rep;
  const Witness w = shrink(w0, cam, so, &rep);
  const fs::path dir = out / "witnesses" / id;
  fs::create_directories(dir);
  write_vol(dir / "scene.vol", w.scene);
  // Decide the shrunk witness again (what the files must show).
  const LoadedScene ls = load_scene(w.scene, SceneGeometry{});
  const ClassifiedScene& cs = ls.dense();
  const SurfacePoints& pts = ls.points();
  const std::vector<Vec3> normals = ls.normals(cfg.normals);
  const ViewRuns runs = run_view(ls, normals, cam, cfg.criterion);
  const VisibilityIndex index(cs, pts, false);
  const std::int32_t pi = index.find(cs.spec().linear(w.point));
  if (pi < 0) throw InvalidInput("witness " + id + ": the point is no surface point");
  const PointVisibility& v6 = runs.six[static_cast<std::size_t>(pi)];
  const PointVisibility& v26 = runs.twentysix[static_cast<std::size_t>(pi)];
  if (disagreement(v6, v26, w.point) != w.kind)
    throw InvalidInput("witness " + id + ": the shrunk volume lost the disagreement");
  const Topology topo = topology(cs);
  nlohmann::ordered_json checks = nlohmann::ordered_json::object();
  for (const auto& [k, v] : check_list(topo)) checks[k] = std::stoull(v);
  std::string kept;  // the witnesses.csv cell
  for (const auto& h : w.hypotheses) kept += std::string(kept.empty() ? "" : " ") + h;
  const std::string camera = camera_option(cam);
  const std::string nname = cfg.normals.name();
  const Vec3 pw = cs.spec().world(w.point);
  std::size_t voxels = 0;
  for (const auto& o : w.scene.objects) voxels += o.voxels;
  auto recheck = [&](const char* rays) {
    return "vox visible scene.vol " + camera + " --criterion " + cfg.criterion.name() + " --rays " +
           rays + " --normals " + nname + " -o rays" + rays + ".ply";
  };
  nlohmann::ordered_json j;
  j["id"] = id;
  j["scene"] = "scene.vol";
  j["camera"] = camera;
  j["criterion"] = cfg.criterion.name();
  j["normals"] = nname;
  j["border"] = 6;
  j["point"] = coord_json(w.point);
  j["point_world"] = {pw.x(), pw.y(), pw.z()};
  j["kind"] = to_string(w.kind);
  j["state6"] = vox::to_string(v6.state);
  j["blocker6"] = coord_json(v6.blocker);
  j["state26"] = vox::to_string(v26.state);
  j["blocker26"] = coord_json(v26.blocker);
  j["kept_hypotheses"] = w.hypotheses;
  j["hypotheses"] = split_words(hypotheses_of(topo));
  j["checks"] = checks;
  j["objects"] = w.scene.objects.size();
  j["voxels"] = voxels;
  j["shrink"] = {
      {"voxels_before", rep.voxels_before}, {"trials", rep.trials}, {"minimal", rep.complete}};
  j["source"] = {
      {"shape", spec.id()}, {"family", to_string(spec.family)}, {"seed", cfg.seed}, {"view", view}};
  j["recheck"] = {recheck("6"), recheck("26")};
  write_file_atomic(dir / "witness.json",
                    j.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n");
  const auto r6 = ray_until(cs.spec(), w.point, cam, RayModel::Six, v6.blocker);
  const auto r26 = ray_until(cs.spec(), w.point, cam, RayModel::TwentySix, v26.blocker);
  write_ray_png(dir / "ray.png", cs, w.point, r6, r26,
                std::string(to_string(w.kind)) + ": 6 " + vox::to_string(v6.state) + ", 26 " +
                    vox::to_string(v26.state));
  if (hook) hook({dir, camera, w.point, v6.state, v26.state});
  return {order,
          id,
          spec.id(),
          kept,
          std::to_string(view),
          to_string(w.kind),
          camera,
          std::to_string(rep.voxels_before),
          std::to_string(rep.voxels_after),
          std::to_string(rep.trials),
          rep.complete ? "1" : "0",
          num(sw.seconds())};
}

ShapeRows process_shape(const StudyConfig& cfg, std::size_t order, const ShapeSpec& spec) {
  Stopwatch sw;
  ShapeRows out;
  const std::string ord = std::to_string(order);
  const Shape shape = generate_shape(spec);
  const std::string id = spec.id();
  const std::string fam = std::string(to_string(spec.family)) + (spec.dilate6 ? "+d6" : "");
  const std::string res = std::to_string(spec.resolution);
  std::size_t voxels = 0;
  for (const auto& o : shape.scene.objects) voxels += o.voxels;
  auto shape_row = [&](const std::string& hyps, const Topology* t, const std::string& ref,
                       std::size_t views) {
    std::vector<std::string> r = {ord,
                                  id,
                                  fam,
                                  std::to_string(spec.index),
                                  res,
                                  std::to_string(voxels),
                                  std::to_string(shape.dropped_voxels)};
    r.push_back(t ? std::to_string(t->surface) : "0");
    r.push_back(t ? std::to_string(t->inside) : "0");
    r.push_back(hyps);
    for (const auto& [k, v] : check_list(t ? *t : Topology{})) r.push_back(t ? v : "");
    for (const auto& [k, v] : spec.params()) r.push_back(v);
    r.insert(r.end(), {ref, std::to_string(views), num(sw.seconds()), shape.description});
    return r;
  };
  if (shape.scene.objects.empty()) {
    out.shape = shape_row("empty", nullptr, "", 0);
    return out;
  }
  // Through the scene layer: a generated voxel scene, kept dense (the topology checks and
  // the cube reference read the dense form; the visibility structure is shared by the views).
  const LoadedScene ls = load_scene(shape.scene, shape.geometry.value_or(SceneGeometry{}));
  const ClassifiedScene& cs = ls.dense();
  const Topology topo = topology(cs);
  const std::string hyps = hypotheses_of(topo);
  const SurfacePoints& pts = ls.points();
  const std::vector<Vec3> normals = ls.normals(cfg.normals);
  const ExactReference cubes(ls, ReferenceKind::Cubes);
  std::optional<ExactReference> mref;
  // The mesh reference needs the objects to be the whole solids (no dropped 6-component).
  if (cfg.mesh_reference && shape.geometry && shape.dropped_voxels == 0)
    mref.emplace(ls, ReferenceKind::Mesh,
                 MeshReferenceOptions{.primitive_detail = cfg.mesh_detail});
  const std::vector<Camera> views = shape_views(cfg, spec);
  auto z = [](std::size_t v) { return std::to_string(v); };
  for (std::size_t vi = 0; vi < views.size(); ++vi) {
    const Camera& cam = views[vi];
    const ViewRuns runs = run_view(ls, normals, cam, cfg.criterion);
    const std::vector<std::uint8_t> ex_c = cubes.visible(cam);
    std::vector<std::uint8_t> ex_m;
    if (mref) ex_m = mref->visible(cam);
    std::size_t tested = 0, vis6 = 0, vis26 = 0, steps6 = 0, steps26 = 0;
    std::size_t fs_inside = 0, fs_inside_c = 0, fs_inside_m = 0, ti_other = 0;
    std::array<std::size_t, kKinds> count{}, possible{}, cubes_vis{}, mesh_vis{};
    std::array<std::optional<Coord>, kKinds> first{};
    std::size_t exc = 0, e6c = 0, e26c = 0, exm = 0, e6m = 0, e26m = 0;
    for (std::size_t n = 0; n < pts.size(); ++n) {
      const PointVisibility &a = runs.six[n], &b = runs.twentysix[n];
      const Coord p = pts.points[n];
      const bool v6 = a.state == PointState::Visible, v26 = b.state == PointState::Visible;
      if (a.state != PointState::BackFacing) ++tested;
      vis6 += v6, vis26 += v26;
      steps6 += static_cast<std::size_t>(a.steps), steps26 += static_cast<std::size_t>(b.steps);
      ++possible[static_cast<std::size_t>(opportunity(a, p))];
      const bool xc = ex_c[n] != 0;
      exc += xc, e6c += v6 != xc, e26c += v26 != xc;
      const bool xm = mref && ex_m[n] != 0;
      if (mref) exm += xm, e6m += v6 != xm, e26m += v26 != xm;
      const Kind k = disagreement(a, b, p);
      if (k == Kind::None) continue;
      const auto ki = static_cast<std::size_t>(k);
      ++count[ki];
      cubes_vis[ki] += xc;
      mesh_vis[ki] += xm;
      if (!first[ki]) first[ki] = p;
      // A leak through another object's inside (occluder scenes: the far object's 6-ray stopped
      // in the occluder), as opposed to p's own object.
      if (k == Kind::ThroughInside && cs.scene.ids.at(a.blocker) != cs.scene.ids.at(p)) ++ti_other;
      if (k == Kind::FirstStep && a.state == PointState::OccludedInside)
        ++fs_inside, fs_inside_c += xc, fs_inside_m += xm;
      // The rare kinds are listed point by point; the frequent ones (first_step and
      // grazing_surface, thousands per hypothesis) only per case, with their first point.
      if (k == Kind::ThroughInside || k == Kind::Blocked26)
        out.dis.push_back({ord, id, hyps, z(vi), camera_option(cam), to_string(k), z(p.i), z(p.j),
                           z(p.k), vox::to_string(a.state), coord_cell(a.blocker),
                           vox::to_string(b.state), coord_cell(b.blocker), xc ? "1" : "0",
                           mref ? (xm ? "1" : "0") : ""});
    }
    std::vector<std::string> row = {ord,
                                    id,
                                    fam,
                                    res,
                                    hyps,
                                    z(vi),
                                    camera_option(cam),
                                    cam.is_perspective() ? "persp" : "ortho",
                                    z(pts.size()),
                                    z(tested),
                                    z(vis6),
                                    z(vis26)};
    for (Kind k : kCounted) {
      const auto ki = static_cast<std::size_t>(k);
      row.insert(row.end(), {z(count[ki]), z(possible[ki]), z(cubes_vis[ki]),
                             mref ? z(mesh_vis[ki]) : "", first[ki] ? coord_cell(*first[ki]) : ""});
    }
    row.insert(row.end(), {z(ti_other), z(fs_inside), z(fs_inside_c), mref ? z(fs_inside_m) : "",
                           z(exc), z(e6c), z(e26c), mref ? z(exm) : "", mref ? z(e6m) : "",
                           mref ? z(e26m) : "", z(steps6), z(steps26)});
    out.cases.push_back(std::move(row));
  }
  out.shape = shape_row(hyps, &topo, mref ? "mesh+cubes" : "cubes", views.size());
  return out;
}

harness::SweepMeta sweep_meta(const StudyConfig& cfg, std::size_t shapes, harness::Shard shard,
                              std::vector<double> totals = {}) {
  return {cfg.name, "conjecture", cfg.description, cfg.source,
          cfg.text, shapes,       shard,           std::move(totals)};
}

using RowMap = std::map<std::size_t, std::vector<std::vector<std::string>>>;  // by order

void load_rows(const fs::path& file, const std::vector<std::string>& header, RowMap& into) {
  if (!fs::is_regular_file(file)) return;
  const Table t = harness::read_csv(file);
  if (t.header != header) throw InvalidInput(file.string() + ": unexpected columns");
  for (const auto& r : t.rows) into[std::stoul(r[0])].push_back(r);
}

void write_rows(const fs::path& file, const std::vector<std::string>& header, const RowMap& rows) {
  Table t;
  t.header = header;
  for (const auto& [o, rs] : rows)
    for (const auto& r : rs) t.rows.push_back(r);
  write_file_atomic(file, harness::to_csv(t));
}

/// The sweep's tables (witnesses.csv is written by the witness pass, from these).
struct Tables {
  RowMap shapes, cases, dis;
  void load(const fs::path& dir) {
    load_rows(dir / "shapes.csv", kShapeHeader, shapes);
    load_rows(dir / "cases.csv", kCaseHeader, cases);
    load_rows(dir / "disagreements.csv", kDisHeader, dis);
  }
  /// shapes.csv last: it is the completion marker (a shape is finished when it has a row
  /// there), so a run killed between the renames leaves extra case rows of unfinished shapes,
  /// which load() drops, never a finished shape without its cases.
  void write(const fs::path& dir) const {
    write_rows(dir / "disagreements.csv", kDisHeader, dis);
    write_rows(dir / "cases.csv", kCaseHeader, cases);
    write_rows(dir / "shapes.csv", kShapeHeader, shapes);
  }
  /// Drop the rows of shapes not in `wanted` and of shapes that are not finished: no row in
  /// shapes.csv, or not as many case rows as the shape has views, or not as many
  /// disagreement rows as its cases count through_inside and blocked26 points (a folder
  /// written otherwise than by write(), e.g. by an older vox). Returns how many shapes of
  /// shapes.csv were dropped as incomplete (they are recomputed).
  std::size_t keep_finished(const std::set<std::size_t>& wanted) {
    static const std::size_t views_col = column(kShapeHeader, "views");
    static const std::size_t ti_col = column(kCaseHeader, "through_inside");
    static const std::size_t b26_col = column(kCaseHeader, "blocked26");
    std::size_t incomplete = 0;
    for (auto it = shapes.begin(); it != shapes.end();) {
      const std::size_t order = it->first;
      bool ok = wanted.count(order) && it->second.size() == 1;
      if (ok) {
        const auto c = cases.find(order);
        const std::size_t have = c == cases.end() ? 0 : c->second.size();
        std::size_t rare = 0;
        if (c != cases.end())
          for (const auto& r : c->second) rare += std::stoul(r[ti_col]) + std::stoul(r[b26_col]);
        const auto d = dis.find(order);
        const std::size_t listed = d == dis.end() ? 0 : d->second.size();
        const bool complete = have == std::stoul(it->second[0][views_col]) && listed == rare;
        if (!complete) ++incomplete;
        ok = complete;
      }
      it = ok ? std::next(it) : shapes.erase(it);
    }
    for (auto* m : {&cases, &dis})
      for (auto it = m->begin(); it != m->end();)
        it = shapes.count(it->first) ? std::next(it) : m->erase(it);
    return incomplete;
  }
  static std::size_t column(const std::vector<std::string>& header, const char* name) {
    const auto it = std::find(header.begin(), header.end(), name);
    if (it == header.end()) throw std::logic_error(std::string("no column ") + name);
    return static_cast<std::size_t>(it - header.begin());
  }
};

/// The files of a sweep folder, the completion marker first (removed before meta.json is
/// rewritten for another sweep, so no kill can leave old rows under the new meta.json).
const std::vector<std::string> kSweepFiles = {"shapes.csv",    "cases.csv",  "disagreements.csv",
                                              "witnesses.csv", "summary.md", "thickness.csv"};

/// The witness pass over a finished folder: per (hypothesis, kind) the
/// `witnesses_per_kind` (key witnesses.per_kind) disagreements on the smallest shapes (voxels,
/// then shape order and view) are shrunk and saved; a disagreement chosen for several hypotheses is
/// saved once and keeps all of them. Returns the number of witnesses. Deterministic: depends on the
/// CSV files and the config only, so a merge of shards and an unsharded run save the same
/// witnesses.
std::size_t write_witnesses(const StudyConfig& cfg, const fs::path& dir, const WitnessHook& hook,
                            bool progress) {
  const Table shapes = harness::read_csv(dir / "shapes.csv");
  const Table cases = harness::read_csv(dir / "cases.csv");
  const int hs = shapes.column("hypotheses"), hc = cases.column("hypotheses");
  const int vc = cases.column("view");
  if (hs < 0 || hc < 0 || vc < 0) throw InvalidInput(dir.string() + ": unexpected columns");
  struct Pick {
    std::size_t order;
    int view;
    Kind kind;
    Coord point;
    std::vector<std::string> hyps;
  };
  // Per (hypothesis, kind) the candidates ordered by the shape's voxel count, then (order,
  // view): the smallest shapes first, so that shrinking starts small (a shape whose hypothesis
  // breaks under any removal, e.g. a 6-dilated box in dt(26,6), cannot shrink much).
  std::map<std::size_t, std::size_t> voxels;
  const int vx = shapes.column("voxels");
  if (vx < 0) throw InvalidInput(dir.string() + ": unexpected columns");
  for (const auto& r : shapes.rows)
    voxels[std::stoul(r[0])] = std::stoul(r[static_cast<std::size_t>(vx)]);
  // voxels, order, view, the kind's first point "i j k" ((order, view) is unique per row).
  using Key = std::tuple<std::size_t, std::size_t, int, std::string>;
  std::map<std::pair<std::string, int>, std::set<Key>> best;
  std::array<std::size_t, kCounted.size()> count_col{}, at_col{};
  for (std::size_t i = 0; i < kCounted.size(); ++i) {
    const std::string n = to_string(kCounted[i]);
    const int c = cases.column(n.c_str()), a = cases.column((n + "_at").c_str());
    if (c < 0 || a < 0) throw InvalidInput(dir.string() + ": unexpected columns");
    count_col[i] = static_cast<std::size_t>(c), at_col[i] = static_cast<std::size_t>(a);
  }
  for (const auto& r : cases.rows) {
    const std::size_t order = std::stoul(r[0]);
    const int view = std::stoi(r[static_cast<std::size_t>(vc)]);
    const std::vector<std::string> hyps = split_words(r[static_cast<std::size_t>(hc)]);
    for (std::size_t i = 0; i < kCounted.size(); ++i) {
      if (r[count_col[i]] == "0") continue;
      for (const auto& h : hyps) {
        if (!cfg.witnesses_all_classes && !hypothesis(h).claimed) continue;
        auto& set = best[{h, static_cast<int>(kCounted[i])}];
        set.insert(Key{voxels[order], order, view, r[at_col[i]]});
        if (set.size() > static_cast<std::size_t>(cfg.witnesses_per_kind))
          set.erase(std::prev(set.end()));
      }
    }
  }
  std::map<std::tuple<std::size_t, int, int>, Pick> picks;  // (order, view, kind)
  for (const auto& [hk, set] : best)
    for (const auto& [vox, order, view, at] : set) {
      Pick& p = picks[{order, view, hk.second}];
      if (p.hyps.empty()) {
        const auto c = split_words(at);
        if (c.size() != 3) throw InvalidInput(dir.string() + ": bad point '" + at + "'");
        p = {order,
             view,
             static_cast<Kind>(hk.second),
             Coord{std::stoi(c[0]), std::stoi(c[1]), std::stoi(c[2])},
             {}};
      }
      p.hyps.push_back(hk.first);
    }
  for (auto& [key, p] : picks) {  // hypotheses in table order
    std::vector<std::string> ordered;
    for (const auto& h : hypotheses())
      if (std::find(p.hyps.begin(), p.hyps.end(), h.name) != p.hyps.end())
        ordered.push_back(h.name);
    p.hyps = ordered;
  }
  fs::remove_all(dir / "witnesses");
  const std::vector<ShapeSpec> all = shape_list(cfg);
  RowMap wit;
  std::size_t n = 0;
  for (const auto& [key, p] : picks) {
    if (p.order >= all.size()) throw InvalidInput(dir.string() + ": shape order out of range");
    const ShapeSpec& spec = all[p.order];
    const std::string id = spec.id() + "-v" + std::to_string(p.view) + "-" + to_string(p.kind);
    if (progress)
      std::fprintf(stderr, "\rwitness %zu/%zu %s            ", ++n, picks.size(), id.c_str());
    const Shape shape = generate_shape(spec);
    const std::vector<Camera> views = shape_views(cfg, spec);
    const Camera& cam = views.at(static_cast<std::size_t>(p.view));
    // Drop the "all" hypothesis from what shrinking must keep: it always holds.
    std::vector<std::string> keep;
    for (const auto& h : p.hyps)
      if (h != "all") keep.push_back(h);
    const Witness w{shape.scene, p.point, p.kind, keep};
    ShrinkOptions so;
    so.normals = cfg.normals;
    so.criterion = cfg.criterion;
    if (!holds(w, cam, so))
      throw InvalidInput("witness " + id + ": the disagreement does not reproduce (a bug)");
    std::vector<std::string> row =
        save_witness(cfg, dir, hook, std::to_string(p.order), spec, id, p.view, cam, w);
    std::string hl;
    for (const auto& h : p.hyps) hl += (hl.empty() ? "" : " ") + h;
    row[3] = hl;
    wit[p.order].push_back(std::move(row));
  }
  if (progress && n) std::fprintf(stderr, "\n");
  write_rows(dir / "witnesses.csv", kWitHeader, wit);
  return picks.size();
}

/// thickness.png from thickness.csv (when the study has occluder rows and python3 with
/// matplotlib exists; VOX_PYTHON overrides the interpreter). A missing plot is a note.
void plot_thickness(const fs::path& dir, std::vector<std::string>& notes) {
  if (!fs::is_regular_file(dir / "thickness.csv")) return;
  harness::run_plot_script(
      fs::path(VOX_CONJECTURE_SOURCE_DIR) / "experiments" / "conjecture" / "plot_thickness.py",
      {(dir / "thickness.csv").string()}, "thickness.png", notes);
}

}  // namespace

// --- run ------------------------------------------------------------------------------------

namespace {

/// The cost of a shape relative to a 6-dilated one of the same resolution (whose mesh
/// reference is not used), measured on the canonical study (results/conjecture, time_s at
/// 32^3): curved primitives pay for their mesh reference.
double family_factor(const ShapeSpec& s) {
  if (s.dilate6) return 1.0;
  switch (s.family) {
    case Family::Ball:
    case Family::Ellipsoid:
      return 10.0;
    case Family::Torus:
    case Family::Mesh:
      return 7.0;
    case Family::Cylinder:
    case Family::Occluder:
      return 4.0;
    case Family::AaBox:
      return 3.0;
    case Family::Box:
    case Family::Slab:
    case Family::Shell:
      return 1.5;
    case Family::Difference:
      return 1.0;
    case Family::Union:
    case Family::Polycube:
      return 0.5;
  }
  return 1.0;
}

}  // namespace

std::vector<double> shape_weights(const std::vector<ShapeSpec>& shapes) {
  std::vector<double> w;
  w.reserve(shapes.size());
  // (resolution^3 + a per-shape constant of 8192 voxels) x the family's factor: on the
  // canonical study, max/min shard time 1.04 (4 shards), 1.11 (16), 1.20 (64), against 1.16,
  // 1.23, 1.45 for resolution^3 alone (docs/cluster.md).
  for (const auto& s : shapes)
    w.push_back((std::pow(static_cast<double>(s.resolution), 3) + 8192) * family_factor(s));
  return w;
}

StudyReport run_study(const StudyConfig& cfg, const StudyOptions& opt) {
  const harness::Shard shard{opt.shard_index, opt.shard_count};
  shard.check();
  Stopwatch total;
  StudyReport rep;
  rep.notes = cfg.notes;
  const std::vector<ShapeSpec> all = shape_list(cfg);
  // The shapes of the I-th of N balanced shards (a cost model: shape_weights).
  const std::vector<double> weights = shape_weights(all);
  const std::vector<std::size_t> mine = shard.items(weights);
  rep.shapes = mine.size();
  fs::create_directories(opt.out);
  const harness::SweepMeta meta = sweep_meta(
      cfg, all.size(), shard,
      shard.sharded() ? harness::shard_totals(weights, shard.count) : std::vector<double>{});

  if (const std::size_t n = harness::remove_stale_temporaries(opt.out))
    rep.notes.push_back("removed " + std::to_string(n) + " temporary file" + (n > 1 ? "s" : "") +
                        " of an interrupted run from " + opt.out.string());
  Tables tab;
  bool resume = false;
  if (!opt.force && fs::is_regular_file(opt.out / "shapes.csv")) {
    if (harness::same_sweep(harness::read_meta(opt.out), meta)) {
      tab.load(opt.out);
      resume = true;
    } else {
      rep.notes.push_back((opt.out / "shapes.csv").string() +
                          " was written by another build, config or shard: recomputing");
    }
  }
  if (!resume)
    for (const auto& f : kSweepFiles) fs::remove(opt.out / f);
  harness::write_meta(opt.out, meta);
  // Drop rows of shapes that are not finished (an interrupted run) or not in this list.
  const std::set<std::size_t> wanted(mine.begin(), mine.end());
  if (const std::size_t n = tab.keep_finished(wanted))
    rep.notes.push_back(std::to_string(n) + " shape" + (n > 1 ? "s" : "") + " of " +
                        (opt.out / "shapes.csv").string() +
                        " without all their cases (an interrupted run): recomputed");

  // SIGINT / SIGTERM (install_interrupt_cleanup) end the run after the current shape, once
  // the finished shapes are saved.
  std::optional<DeferInterrupts> defer(std::in_place);
  // Finished shapes are saved every 5 s (VOX_CONJECTURE_FLUSH_SECONDS overrides: the resume
  // tests save after every shape), on a signal and at the end.
  double flush_seconds = 5.0;
  if (const char* f = std::getenv("VOX_CONJECTURE_FLUSH_SECONDS")) flush_seconds = std::atof(f);
  harness::Progress progress(mine.size(), opt.progress);
  Stopwatch work, since_flush;
  std::size_t k = 0;
  for (std::size_t order : mine) {
    ++k;
    if (interrupt_requested()) {
      progress.done();
      tab.write(opt.out);
      finish_interrupt();  // ends the program (status 128 + signal)
    }
    if (tab.shapes.count(order)) {
      ++rep.skipped;
      continue;
    }
    if (cfg.budget_seconds > 0 && total.seconds() > cfg.budget_seconds) {
      rep.stopped_by_time = true;
      break;
    }
    progress.cell(k - 1, all[order].id(), rep.computed, work.seconds());
    ShapeRows rows;
    try {
      rows = process_shape(cfg, order, all[order]);
    } catch (const Error& e) {
      progress.done();
      tab.write(opt.out);
      throw InvalidInput(cfg.name + ": shape " + all[order].id() + ": " + e.what());
    }
    tab.cases[order] = rows.cases;
    if (!rows.dis.empty()) tab.dis[order] = rows.dis;
    tab.shapes[order] = {rows.shape};
    ++rep.computed;
    if (since_flush.seconds() >= flush_seconds) {
      tab.write(opt.out);
      since_flush = Stopwatch();
    }
  }
  progress.cell(mine.size(), "done", rep.computed, work.seconds());
  progress.done();
  tab.write(opt.out);
  defer.reset();
  finish_interrupt();  // a signal during the last shape: saved above
  for (const auto& [o, rs] : tab.cases) rep.cases += rs.size();
  if (!shard.sharded() && !rep.stopped_by_time) {
    rep.witnesses = write_witnesses(cfg, opt.out, opt.witness_hook, opt.progress);
    write_file_atomic(opt.out / "summary.md", study_summary(cfg, opt.out));
    plot_thickness(opt.out, rep.notes);
  }
  rep.seconds = total.seconds();
  return rep;
}

void merge_study(const StudyConfig& cfg, const fs::path& out, const std::vector<fs::path>& shards,
                 const WitnessHook& hook) {
  harness::check_shards(shards, harness::hex64(harness::fnv1a64(cfg.text)));
  Tables tab;
  fs::create_directories(out);
  const std::vector<double> weights = shape_weights(shape_list(cfg));
  std::map<int, std::vector<int>> owners;  // by shard count
  for (const auto& d : shards) {
    Tables t;
    t.load(d);
    // Every shape of a shard folder is a shape of that balanced shard.
    const std::optional<harness::MetaRecord> meta = harness::read_meta(d);
    if (const auto sh = meta && meta->shard ? harness::Shard::parse(*meta->shard)
                                            : std::optional<harness::Shard>()) {
      auto it = owners.find(sh->count);
      if (it == owners.end())
        it = owners.emplace(sh->count, harness::balanced_shards(weights, sh->count)).first;
      for (const auto& [order, row] : t.shapes)
        if (order >= it->second.size() || it->second[order] != sh->index)
          throw InvalidInput("merge: " + (d / "shapes.csv").string() + ": shape " +
                             std::to_string(order) + " is not a shape of shard " + sh->label() +
                             " (shards of another assignment)");
    }
    tab.shapes.merge(t.shapes);
    tab.cases.merge(t.cases);
    tab.dis.merge(t.dis);
  }
  const std::vector<ShapeSpec> list = shape_list(cfg);
  harness::check_complete(
      list.size(), [&](std::size_t i) { return tab.shapes.count(i) > 0; }, "shapes",
      [&](std::size_t i) { return std::to_string(i) + " (" + list[i].id() + ")"; });
  tab.write(out);
  harness::write_meta(out, sweep_meta(cfg, list.size(), {}));
  write_witnesses(cfg, out, hook, false);
  write_file_atomic(out / "summary.md", study_summary(cfg, out));
  std::vector<std::string> notes;
  plot_thickness(out, notes);
  for (const auto& n : notes) std::fprintf(stderr, "note: %s\n", n.c_str());
}

}  // namespace vox::conjecture
