// SPDX-License-Identifier: GPL-3.0-or-later
#include "study.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "shapes.hpp"
#include "vox/core/error.hpp"
#include "vox/ray/discrete_ray.hpp"
#include "vox/render/image.hpp"

namespace vox::conjecture {

// --- predicates and hypotheses --------------------------------------------------------------

namespace {

double pass_fraction(std::size_t failed, std::size_t of) {
  return of == 0 ? 1.0 : static_cast<double>(of - failed) / static_cast<double>(of);
}

Topology object_topology(const ClassifiedScene& scene, ObjectId object) {
  const std::vector<CheckResult> checks = check_object(scene, object, {.max_examples = 0});
  auto find = [&](const std::string& name) -> const CheckResult& {
    for (const auto& c : checks)
      if (c.name == name) return c;
    throw InvalidInput("topology: check '" + name + "' not reported by check_object");
  };
  Topology t;
  t.objects = 1;
  t.o6_connected = find("o6_connected").pass;
  t.s6_touches_inside = find("s6_touches_inside").pass;
  t.s26_touches_inside = find("s26_touches_inside").pass;
  t.separating6 = find("separating(6)").pass;
  t.separating26 = find("separating(26)").pass;
  t.sep_components6 = find("separating_components(6)").pass;
  t.sep_components26 = find("separating_components(26)").pass;
  t.mr26_6_failed = find("mr(26,6)").failed;
  t.mr6_26_failed = find("mr(6,26)").failed;
  t.critical_O = find("well_composed(O)").failed;
  t.critical_I = find("well_composed(I)").failed;
  t.tunnels26 = find("tunnels26").failed;
  t.i_tunnels26 = find("i_tunnels26").failed;
  // |S| is what s6_touches_inside examines; I = O − S.
  t.surface = find("s6_touches_inside").tested;
  for (const auto& o : scene.scene.objects)
    if (o.id == object) t.inside = o.voxels - t.surface;
  return t;
}

}  // namespace

double Topology::mr26_6() const {
  return pass_fraction(mr26_6_failed, surface);
}
double Topology::mr6_26() const {
  return pass_fraction(mr6_26_failed, surface);
}

Topology topology(const ClassifiedScene& scene, ObjectId object) {
  if (object != 0) return object_topology(scene, object);
  if (scene.scene.objects.empty()) throw InvalidInput("topology: the scene has no object");
  Topology t;
  for (const auto& o : scene.scene.objects) {
    const Topology q = object_topology(scene, o.id);
    t.objects += 1;
    t.o6_connected = t.o6_connected && q.o6_connected;
    t.s6_touches_inside = t.s6_touches_inside && q.s6_touches_inside;
    t.s26_touches_inside = t.s26_touches_inside && q.s26_touches_inside;
    t.separating6 = t.separating6 && q.separating6;
    t.separating26 = t.separating26 && q.separating26;
    t.sep_components6 = t.sep_components6 && q.sep_components6;
    t.sep_components26 = t.sep_components26 && q.sep_components26;
    t.mr26_6_failed += q.mr26_6_failed;
    t.mr6_26_failed += q.mr6_26_failed;
    t.critical_O += q.critical_O;
    t.critical_I += q.critical_I;
    t.tunnels26 += q.tunnels26;
    t.i_tunnels26 += q.i_tunnels26;
    t.surface += q.surface;
    t.inside += q.inside;
  }
  return t;
}

namespace {

bool h_paper(const Topology& t) {
  return t.o6_connected && t.s6_touches_inside && t.sep_components6 && t.tunnels26 == 0;
}
bool h_dt266(const Topology& t) {
  return t.o6_connected && t.sep_components6 && t.mr26_6_failed == 0;
}
bool h_dt626(const Topology& t) {
  return t.o6_connected && t.sep_components26 && t.mr6_26_failed == 0;
}
bool h_wc(const Topology& t) {
  return t.well_composed();
}
bool h_i26(const Topology& t) {
  return t.i_tunnels26 == 0;
}
bool h_o26(const Topology& t) {
  return t.tunnels26 == 0;
}

}  // namespace

const std::vector<Hypothesis>& hypotheses() {
  static const std::vector<Hypothesis> h = {
      {"all", "every shape", false, "the baseline: no condition on S, O or I",
       [](const Topology&) { return true; }},
      {"paper", "o6_connected, s6_touches_inside, sep_components6, tunnels26 = 0", true,
       "Sect. 3.2's wording, separation relaxed per S-component: S separates Z^3 − S into two "
       "6-connected parts (per S-component), "
       "every point of S 6-adjacent to O − S, no 26-tunnel in O",
       h_paper},
      {"dt(26,6)", "o6_connected, sep_components6, every point of S passes mr(26,6)", true,
       "a Morgenthaler–Rosenfeld (26,6)-surface: a surface of discrete topology (Sect. 5)",
       h_dt266},
      {"dt(6,26)", "o6_connected, sep_components26, every point of S passes mr(6,26)", true,
       "a Morgenthaler–Rosenfeld (6,26)-surface: a surface of discrete topology (Sect. 5)",
       h_dt626},
      {"well-composed", "critical_O = 0, critical_I = 0", false,
       "a condition on O and I (Latecki): no critical 2×2(×2) configuration", h_wc},
      {"O26free", "tunnels26 = 0", false, "O has no 26-tunnel (no Fig. 2(a) configuration)", h_o26},
      {"I26free", "i_tunnels26 = 0", false,
       "a condition on I: no 26-step of Z^3 − I crosses I (the way a 26-ray leaks through I)",
       h_i26},
      {"O26free+I26free", "tunnels26 = 0, i_tunnels26 = 0", false, "both tunnel conditions",
       [](const Topology& t) { return h_o26(t) && h_i26(t); }},
      {"paper+I26free", "paper, i_tunnels26 = 0", false, "the paper's hypothesis and I26free",
       [](const Topology& t) { return h_paper(t) && h_i26(t); }},
      {"paper+wc", "paper, well-composed", false, "the paper's hypothesis, well composed",
       [](const Topology& t) { return h_paper(t) && h_wc(t); }},
      {"dt(6,26)+wc", "dt(6,26), well-composed", false,
       "(6,26)-surfaces that are well composed (the former dt-wc class)",
       [](const Topology& t) { return h_dt626(t) && h_wc(t); }},
  };
  return h;
}

const Hypothesis& hypothesis(const std::string& name) {
  std::string all;
  for (const auto& h : hypotheses()) {
    if (h.name == name) return h;
    all += (all.empty() ? "" : ", ") + h.name;
  }
  throw InvalidInput("unknown hypothesis '" + name + "' (expected one of " + all + ")");
}

std::vector<std::string> split_words(const std::string& s) {
  std::vector<std::string> out;
  std::size_t a = 0;
  while (a < s.size()) {
    const std::size_t b = s.find(' ', a);
    const std::size_t e = b == std::string::npos ? s.size() : b;
    if (e > a) out.push_back(s.substr(a, e - a));
    a = e + 1;
  }
  return out;
}

std::string hypotheses_of(const Topology& t) {
  std::string s;
  for (const auto& h : hypotheses())
    if (h.holds(t)) s += (s.empty() ? "" : " ") + h.name;
  return s;
}

std::vector<std::pair<std::string, std::string>> check_list(const Topology& t) {
  auto b = [](bool x) { return std::string(x ? "1" : "0"); };
  auto z = [](std::size_t v) { return std::to_string(v); };
  return {{"objects", z(t.objects)},
          {"o6_connected", b(t.o6_connected)},
          {"s6_touches_inside", b(t.s6_touches_inside)},
          {"s26_touches_inside", b(t.s26_touches_inside)},
          {"separating6", b(t.separating6)},
          {"separating26", b(t.separating26)},
          {"sep_components6", b(t.sep_components6)},
          {"sep_components26", b(t.sep_components26)},
          {"mr26_6_failed", z(t.mr26_6_failed)},
          {"mr6_26_failed", z(t.mr6_26_failed)},
          {"critical_O", z(t.critical_O)},
          {"critical_I", z(t.critical_I)},
          {"tunnels26", z(t.tunnels26)},
          {"i_tunnels26", z(t.i_tunnels26)}};
}

// --- one view -------------------------------------------------------------------------------

namespace {
constexpr std::array<const char*, kKinds> kKindNames = {"none", "first_step", "through_inside",
                                                        "grazing_surface", "blocked26"};
bool in_block(Coord q, Coord p) {
  return std::abs(q.i - p.i) <= 1 && std::abs(q.j - p.j) <= 1 && std::abs(q.k - p.k) <= 1;
}
bool occluded(PointState s) {
  return s == PointState::OccludedInside || s == PointState::OccludedSurface;
}
}  // namespace

const char* to_string(Kind k) {
  const int i = static_cast<int>(k);
  return i >= 0 && i < kKinds ? kKindNames[static_cast<std::size_t>(i)] : "?";
}

Kind parse_kind(const std::string& s) {
  for (int i = 0; i < kKinds; ++i)
    if (s == kKindNames[static_cast<std::size_t>(i)]) return static_cast<Kind>(i);
  throw InvalidInput("unknown disagreement kind '" + s + "'");
}

Kind opportunity(const PointVisibility& six, Coord p) {
  if (six.state == PointState::Visible) return Kind::Blocked26;
  if (!occluded(six.state)) return Kind::None;
  if (in_block(six.blocker, p)) return Kind::FirstStep;
  return six.state == PointState::OccludedInside ? Kind::ThroughInside : Kind::GrazingSurface;
}

Kind disagreement(const PointVisibility& six, const PointVisibility& twentysix, Coord p) {
  if (twentysix.state == PointState::Visible && occluded(six.state)) return opportunity(six, p);
  if (six.state == PointState::Visible && occluded(twentysix.state)) return Kind::Blocked26;
  return Kind::None;
}

ViewRuns run_view(const ClassifiedScene& scene, const SurfacePoints& points,
                  const std::vector<Vec3>& normals, const Camera& camera,
                  const Criterion& criterion) {
  VisibilityOptions o;
  o.criterion = criterion;
  ViewRuns r;
  o.rays.model = RayModel::Six;
  r.six = compute_visibility(scene, points, normals, camera, o);
  o.rays.model = RayModel::TwentySix;
  r.twentysix = compute_visibility(scene, points, normals, camera, o);
  return r;
}

ViewRuns run_view(const LoadedScene& scene, const std::vector<Vec3>& normals, const Camera& camera,
                  const Criterion& criterion) {
  VisibilityOptions o;
  o.criterion = criterion;
  ViewRuns r;
  o.rays.model = RayModel::Six;
  r.six = scene.visibility(normals, camera, o);
  o.rays.model = RayModel::TwentySix;
  r.twentysix = scene.visibility(normals, camera, o);
  return r;
}

// --- shrinking ------------------------------------------------------------------------------

namespace {

struct PointRuns {
  PointVisibility six, twentysix;
};

/// Classify and decide p with both ray models; nullopt when p is not a surface point.
std::optional<PointRuns> decide(const ClassifiedScene& cs, Coord p, const Camera& camera,
                                const ShrinkOptions& options) {
  if (!cs.spec().contains(p) || cs.labels.at(p) != Label::Surface) return std::nullopt;
  const SurfacePoints pts = surface_points(cs);
  const std::vector<Vec3> normals = estimate_normals(cs, pts, options.normals);
  const VisibilityIndex index(cs, pts, false);
  const std::int32_t i = index.find(cs.spec().linear(p));
  if (i < 0) return std::nullopt;
  VisibilityOptions o;
  o.criterion = options.criterion;
  PointRuns r;
  o.rays.model = RayModel::Six;
  r.six = point_visibility(cs, static_cast<std::size_t>(i), pts, normals, index, camera, o);
  o.rays.model = RayModel::TwentySix;
  r.twentysix = point_visibility(cs, static_cast<std::size_t>(i), pts, normals, index, camera, o);
  return r;
}

Coord bbox_lo(const Scene& s) {
  Coord lo{s.spec().dims[0], s.spec().dims[1], s.spec().dims[2]};
  for (std::size_t v = 0; v < s.ids.size(); ++v)
    if (s.ids[v]) {
      const Coord c = s.spec().coord(v);
      for (int a = 0; a < 3; ++a) lo[a] = std::min(lo[a], c[a]);
    }
  return lo;
}
Coord bbox_hi(const Scene& s) {
  Coord hi{-1, -1, -1};
  for (std::size_t v = 0; v < s.ids.size(); ++v)
    if (s.ids[v]) {
      const Coord c = s.spec().coord(v);
      for (int a = 0; a < 3; ++a) hi[a] = std::max(hi[a], c[a]);
    }
  return hi;
}

}  // namespace

bool holds(const Witness& w, const Camera& camera, const ShrinkOptions& options) {
  if (!w.scene.spec().contains(w.point) || w.scene.ids.at(w.point) == 0) return false;
  const ClassifiedScene cs = classify(w.scene, Border::Six);
  const auto r = decide(cs, w.point, camera, options);
  if (!r || disagreement(r->six, r->twentysix, w.point) != w.kind) return false;
  const Topology t = topology(cs);
  for (const auto& h : w.hypotheses)
    if (!hypothesis(h).holds(t)) return false;
  return true;
}

Scene normalize(const Scene& scene, Coord keep) {
  const GridSpec& g = scene.spec();
  const ObjectId own = g.contains(keep) ? scene.ids.at(keep) : 0;
  Scene out;
  out.ids = IdGrid(g, 0);
  for (const auto& o : scene.objects) {
    Grid3<std::uint8_t> mask(g, 0);
    for (std::size_t v = 0; v < mask.size(); ++v) mask[v] = scene.ids[v] == o.id;
    const Scene one = single_object(mask, o.id == own ? std::optional<Coord>(keep) : std::nullopt);
    if (one.objects.empty()) continue;
    for (std::size_t v = 0; v < one.ids.size(); ++v)
      if (one.ids[v]) out.ids[v] = o.id;
    out.objects.push_back({o.id, o.name, one.objects[0].voxels});
  }
  return out;
}

Scene crop(const Scene& scene, Coord lo, Coord hi, std::optional<Coord> keep) {
  const GridSpec& s = scene.spec();
  for (int a = 0; a < 3; ++a) {
    lo[a] = std::max(lo[a], 0);
    hi[a] = std::min(hi[a], s.dims[a] - 1);
    if (hi[a] < lo[a]) throw InvalidInput("crop: empty box");
  }
  GridSpec g;
  g.h = s.h;
  for (int a = 0; a < 3; ++a) g.dims[a] = hi[a] - lo[a] + 3;
  g.origin = s.world(Coord{lo.i - 1, lo.j - 1, lo.k - 1});
  Scene out;
  out.ids = IdGrid(g, 0);
  for (int k = lo.k; k <= hi.k; ++k)
    for (int j = lo.j; j <= hi.j; ++j)
      for (int i = lo.i; i <= hi.i; ++i)
        if (const ObjectId id = scene.ids.at({i, j, k}))
          out.ids.at({i - lo.i + 1, j - lo.j + 1, k - lo.k + 1}) = id;
  out.objects = scene.objects;
  out.recount();
  out.objects.erase(std::remove_if(out.objects.begin(), out.objects.end(),
                                   [](const auto& o) { return o.voxels == 0; }),
                    out.objects.end());
  if (!keep) return out;
  return normalize(out, Coord{keep->i - lo.i + 1, keep->j - lo.j + 1, keep->k - lo.k + 1});
}

std::vector<Coord> ray_until(const GridSpec& spec, Coord p, const Camera& camera, RayModel model,
                             Coord blocker) {
  const RayTarget target = camera.is_perspective()
                               ? RayTarget::toward_point(spec.index(camera.centre()))
                               : RayTarget::along(camera.to_viewer(spec.world(p)));
  RayOptions o;
  o.model = model;
  std::vector<Coord> out;
  for (Coord q : ray_voxels(p, target, spec.dims, o)) {
    out.push_back(q);
    if (q == blocker) break;
  }
  return out;
}

Witness shrink(const Witness& w0, const Camera& camera, const ShrinkOptions& options,
               ShrinkReport* report) {
  using Clock = std::chrono::steady_clock;
  const auto start = Clock::now();
  auto elapsed = [&] { return std::chrono::duration<double>(Clock::now() - start).count(); };
  ShrinkReport rep;
  auto voxels = [](const Scene& sc) {
    std::size_t n = 0;
    for (const auto& o : sc.objects) n += o.voxels;
    return n;
  };
  rep.voxels_before = voxels(w0.scene);
  Witness w = w0;

  // 1. Crop to the point, its two rays up to their decisions, and a margin.
  {
    const ClassifiedScene cs = classify(w.scene, Border::Six);
    const auto r = decide(cs, w.point, camera, options);
    if (!r) throw InvalidInput("shrink: the point is not a surface point");
    std::vector<Coord> box = ray_until(cs.spec(), w.point, camera, RayModel::Six, r->six.blocker);
    const auto b26 =
        ray_until(cs.spec(), w.point, camera, RayModel::TwentySix, r->twentysix.blocker);
    box.insert(box.end(), b26.begin(), b26.end());
    box.push_back(w.point);
    Coord lo = w.point, hi = w.point;
    for (const Coord& c : box)
      for (int a = 0; a < 3; ++a) lo[a] = std::min(lo[a], c[a]), hi[a] = std::max(hi[a], c[a]);
    // A visible ray runs to the grid's end: clip the box to the object's bounding box.
    const Coord olo = bbox_lo(w.scene), ohi = bbox_hi(w.scene);
    for (int a = 0; a < 3; ++a) lo[a] = std::max(lo[a], olo[a]), hi[a] = std::min(hi[a], ohi[a]);
    for (int m : {1, 2, 3, 4, 6}) {
      Witness t = w;
      const Coord l{lo.i - m, lo.j - m, lo.k - m}, h{hi.i + m, hi.j + m, hi.k + m};
      t.scene = crop(w.scene, l, h, w.point);
      const Coord lc{std::max(l.i, 0), std::max(l.j, 0), std::max(l.k, 0)};
      t.point = Coord{w.point.i - lc.i + 1, w.point.j - lc.j + 1, w.point.k - lc.k + 1};
      ++rep.trials;
      if (holds(t, camera, options)) {
        w = std::move(t);
        rep.cropped = true;
        break;
      }
    }
    if (!rep.cropped) {  // same object on its bounding box
      Witness t = w;
      t.scene = crop(w.scene, olo, ohi, w.point);
      t.point = Coord{w.point.i - olo.i + 1, w.point.j - olo.j + 1, w.point.k - olo.k + 1};
      w = std::move(t);
    }
  }

  // 2. Greedy removal, far voxels first, in halving chunks (delta debugging).
  auto candidates = [&](const Scene& s) {
    std::vector<std::pair<long, std::size_t>> c;
    for (std::size_t v = 0; v < s.ids.size(); ++v) {
      if (!s.ids[v]) continue;
      const Coord q = s.spec().coord(v);
      if (q == w.point) continue;
      const Coord d = q - w.point;
      c.push_back({-(static_cast<long>(d.i) * d.i + static_cast<long>(d.j) * d.j +
                     static_cast<long>(d.k) * d.k),
                   v});
    }
    std::sort(c.begin(), c.end());
    std::vector<std::size_t> out;
    for (const auto& [d, v] : c) out.push_back(v);
    return out;
  };
  std::vector<std::size_t> cand = candidates(w.scene);
  std::size_t chunk = std::max<std::size_t>(1, cand.size() / 4);
  bool out_of_budget = false;
  for (;;) {
    bool removed = false;
    for (std::size_t start = 0; start < cand.size(); start += chunk) {
      if (elapsed() > options.seconds || rep.trials >= options.max_trials) {
        out_of_budget = true;
        break;
      }
      Scene trial = w.scene;
      bool any = false;
      for (std::size_t n = start; n < std::min(cand.size(), start + chunk); ++n)
        if (trial.ids[cand[n]]) trial.ids[cand[n]] = 0, any = true;
      if (!any) continue;
      trial.recount();
      Witness t = w;
      t.scene = normalize(trial, w.point);
      ++rep.trials;
      if (holds(t, camera, options)) {
        w = std::move(t);
        removed = true;
      }
    }
    if (out_of_budget) break;
    cand = candidates(w.scene);
    if (chunk == 1 && !removed) {
      rep.complete = true;
      break;
    }
    if (chunk > 1) chunk = std::max<std::size_t>(1, chunk / 2);
    if (cand.empty()) {
      rep.complete = true;
      break;
    }
  }

  // 3. Final grid: the object's bounding box grown by one.
  const Coord lo = bbox_lo(w.scene), hi = bbox_hi(w.scene);
  Witness t = w;
  t.scene = crop(w.scene, lo, hi, w.point);
  t.point = Coord{w.point.i - lo.i + 1, w.point.j - lo.j + 1, w.point.k - lo.k + 1};
  rep.voxels_after = voxels(t.scene);
  if (report) *report = rep;
  return t;
}

// --- picture --------------------------------------------------------------------------------

void write_ray_png(const std::filesystem::path& path, const ClassifiedScene& cs, Coord p,
                   const std::vector<Coord>& ray6, const std::vector<Coord>& ray26,
                   const std::string& title) {
  const GridSpec& s = cs.spec();
  const int S = std::clamp(360 / std::max({s.dims[0], s.dims[1], s.dims[2]}), 4, 16);
  std::vector<RgbImage> panels;
  std::vector<std::string> captions;
  const char* names[3] = {"x", "y", "z"};
  for (int depth = 2; depth >= 0; --depth) {
    const int ua = depth == 0 ? 1 : 0, va = depth == 2 ? 1 : 2;
    const int W = s.dims[ua], H = s.dims[va];
    RgbImage im(W * S, H * S, {255, 255, 255});
    auto cell = [&](int u, int v, int x0, int y0, int x1, int y1, Rgb c) {
      const int px = u * S, py = (H - 1 - v) * S;
      for (int y = py + y0; y < py + y1; ++y)
        for (int x = px + x0; x < px + x1; ++x) im.set(x, y, c);
    };
    for (int v = 0; v < H; ++v)
      for (int u = 0; u < W; ++u) {
        bool surf = false, ins = false;
        for (int d = 0; d < s.dims[depth]; ++d) {
          Coord c;
          c[ua] = u, c[va] = v, c[depth] = d;
          const Label l = cs.labels.at(c);
          surf |= l == Label::Surface;
          ins |= l == Label::Inside;
        }
        const Rgb col = ins ? Rgb{110, 110, 110} : surf ? Rgb{200, 200, 200} : Rgb{255, 255, 255};
        cell(u, v, 0, 0, S, S, col);
        cell(u, v, 0, 0, S, 1, {235, 235, 235});
        cell(u, v, 0, 0, 1, S, {235, 235, 235});
      }
    const int in = std::max(1, S / 5);
    for (const Coord& c : ray6) cell(c[ua], c[va], in, in, S / 2, S - in, {40, 80, 230});
    for (const Coord& c : ray26) cell(c[ua], c[va], S / 2, in, S - in, S - in, {230, 40, 40});
    cell(p[ua], p[va], in, in, S - in, S - in, {30, 170, 60});
    auto outline = [&](const std::vector<Coord>& ray) {
      if (ray.empty()) return;
      const Coord b = ray.back();
      cell(b[ua], b[va], 0, 0, S, 1, {0, 0, 0});
      cell(b[ua], b[va], 0, S - 1, S, S, {0, 0, 0});
      cell(b[ua], b[va], 0, 0, 1, S, {0, 0, 0});
      cell(b[ua], b[va], S - 1, 0, S, S, {0, 0, 0});
    };
    outline(ray6);
    outline(ray26);
    panels.push_back(std::move(im));
    captions.push_back(std::string(names[ua]) + " right, " + names[va] + " up (along " +
                       names[depth] + ")");
  }
  const RgbImage body = compose_panels(panels, captions, 3, title);
  const std::string legend =
      "p green, 6-ray blue (left half), 26-ray red (right half), last "
      "voxel of each ray outlined";
  RgbImage im(std::max(body.width, text_width(legend) + 8), body.height + 14, {255, 255, 255});
  for (int y = 0; y < body.height; ++y)
    for (int x = 0; x < body.width; ++x) im.set(x, y, body.at(x, y));
  draw_text(im, 4, body.height + 3, legend, {0, 0, 0});
  write_png(path, im);
}

// --- symmetries -----------------------------------------------------------------------------

Scene transform(const Scene& scene, const std::array<int, 3>& perm,
                const std::array<bool, 3>& flip) {
  const GridSpec& s = scene.spec();
  GridSpec g = s;
  for (int a = 0; a < 3; ++a) g.dims[a] = s.dims[perm[a]];
  Scene out;
  out.ids = IdGrid(g, 0);
  for (std::size_t v = 0; v < scene.ids.size(); ++v) {
    if (!scene.ids[v]) continue;
    const Coord c = s.coord(v);
    Coord d;
    for (int a = 0; a < 3; ++a) {
      const int x = c[perm[a]];
      d[a] = flip[a] ? s.dims[perm[a]] - 1 - x : x;
    }
    out.ids.at(d) = scene.ids[v];
  }
  out.objects = scene.objects;
  out.recount();
  return out;
}

}  // namespace vox::conjecture
