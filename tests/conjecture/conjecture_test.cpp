// SPDX-License-Identifier: GPL-3.0-or-later
// The conjecture study: predicates and hypotheses are a function of the voxel set (48 cube
// symmetries), the paper's Fig. 2(a) thin part leaks and is in no claimed hypothesis, leak kinds
// are attributed as defined on hand-made rays, the shrinker keeps the disagreement and the
// hypotheses (and its output is 1-minimal by brute force), sweeps are deterministic and shards
// merge to the unsharded result, and witness files are exactly what `vox visible` writes.

#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "../harness/runner.hpp"
#include "conjecture/shapes.hpp"
#include "conjecture/study.hpp"
#include "conjecture/sweep.hpp"
#include "support/files.hpp"
#include "vox/io/points.hpp"
#include "vox/io/volume.hpp"

namespace vox::conjecture {
namespace {

namespace fs = std::filesystem;

using test::slurp;
using test::TempDir;

Scene make_scene(std::array<int, 3> dims, const std::function<bool(int, int, int)>& in) {
  GridSpec g;
  g.dims = dims;
  Scene s;
  s.ids = IdGrid(g, 0);
  for (int k = 0; k < dims[2]; ++k)
    for (int j = 0; j < dims[1]; ++j)
      for (int i = 0; i < dims[0]; ++i)
        if (in(i, j, k)) s.ids.at({i, j, k}) = 1;
  s.recount();
  return s;
}

/// Fig. 2(a) as one object: a two-voxel digital plane c <= x+y+z <= c+1 in front of a block,
/// joined to it by a bar (so that the object is 6-connected). Viewed along −(1,1,1), 26-rays of
/// block points with x+y+z ≡ c+2 (mod 3) step over the plane.
Scene fig2a() {
  const int c = 36;
  return make_scene({30, 30, 30}, [&](int i, int j, int k) {
    const int s = i + j + k;
    if (i >= 2 && j >= 2 && k >= 2 && i < 28 && j < 28 && k < 28 && s >= c && s <= c + 1)
      return true;
    if (i >= 3 && j >= 3 && k >= 3 && i <= 8 && j <= 8 && k <= 8) return true;
    return j == 8 && k == 8 && i >= 8 && s <= c;  // the bar
  });
}

struct Prepared {
  ClassifiedScene cs;
  SurfacePoints pts;
  std::vector<Vec3> normals;
};
Prepared prepare(const Scene& s, const NormalSpec& n = {}) {
  Prepared p{classify(s, Border::Six), {}, {}};
  p.pts = surface_points(p.cs);
  p.normals = estimate_normals(p.cs, p.pts, n);
  return p;
}

std::set<std::string> hyps(const Topology& t) {
  std::set<std::string> out;
  std::istringstream in(hypotheses_of(t));
  for (std::string w; in >> w;) out.insert(w);
  return out;
}

TEST(ConjectureHypotheses, Fig2aThinPartLeaksAndIsNotClaimed) {
  const Prepared f = prepare(fig2a());
  const Topology t = topology(f.cs);
  EXPECT_GT(t.tunnels26, 0u);
  const std::set<std::string> h = hyps(t);
  for (const auto& c : hypotheses())
    if (c.claimed) {
      EXPECT_FALSE(h.count(c.name)) << c.name;
    }
  EXPECT_FALSE(h.count("O26free"));
  EXPECT_TRUE(h.count("all"));
  const Camera cam = Camera::orthographic(-Vec3(1, 1, 1));
  const ViewRuns r = run_view(f.cs, f.pts, f.normals, cam);
  int leaks = 0;
  for (std::size_t n = 0; n < f.pts.size(); ++n) {
    const Coord p = f.pts.points[n];
    // Block points in the plane's shadow on the slipping residue: 26 visible, 6 blocked.
    if (p.i <= 8 && p.j <= 8 && p.k <= 8 && (p.i + p.j + p.k - 38) % 3 == 0 &&
        r.twentysix[n].state == PointState::Visible && r.six[n].state != PointState::Visible) {
      // Either the 6-ray is stopped on the two-voxel plane (every plane voxel is a surface
      // point: it has an empty 6-neighbour on one side), far from p: grazing_surface; or at the
      // block's own corner, next to p: first_step.
      const Coord b = r.six[n].blocker;
      const Kind k = disagreement(r.six[n], r.twentysix[n], p);
      if (b.i + b.j + b.k == 36 || b.i + b.j + b.k == 37) {
        EXPECT_EQ(k, Kind::GrazingSurface);
        ++leaks;
      } else {
        EXPECT_LE(std::max({std::abs(b.i - p.i), std::abs(b.j - p.j), std::abs(b.k - p.k)}), 1);
        EXPECT_EQ(k, Kind::FirstStep);
      }
    }
  }
  EXPECT_GT(leaks, 0);
}

TEST(ConjectureKinds, AttributionOnHandMadeRays) {
  // The kinds read only the two states and the 6-blocker's position relative to p.
  const Coord p{5, 5, 5};
  auto pv = [](PointState s, Coord b) {
    PointVisibility v;
    v.state = s;
    v.blocker = b;
    return v;
  };
  const PointVisibility vis = pv(PointState::Visible, {-1, -1, -1});
  const PointVisibility back = pv(PointState::BackFacing, {-1, -1, -1});
  // Blocker in p's 3×3×3 block (a corner, then a face neighbour): first step, inside or not.
  EXPECT_EQ(disagreement(pv(PointState::OccludedInside, {6, 6, 6}), vis, p), Kind::FirstStep);
  EXPECT_EQ(disagreement(pv(PointState::OccludedSurface, {5, 4, 5}), vis, p), Kind::FirstStep);
  // Beyond the block: by the blocker's label.
  EXPECT_EQ(disagreement(pv(PointState::OccludedInside, {7, 5, 5}), vis, p), Kind::ThroughInside);
  EXPECT_EQ(disagreement(pv(PointState::OccludedSurface, {5, 5, 3}), vis, p), Kind::GrazingSurface);
  // 26 occluded, 6 visible (whatever stops the 26-ray).
  EXPECT_EQ(disagreement(vis, pv(PointState::OccludedInside, {6, 5, 5}), p), Kind::Blocked26);
  EXPECT_EQ(disagreement(vis, pv(PointState::OccludedSurface, {9, 9, 9}), p), Kind::Blocked26);
  // Agreement, and back-facing points, are no disagreement.
  EXPECT_EQ(disagreement(vis, vis, p), Kind::None);
  EXPECT_EQ(disagreement(back, back, p), Kind::None);
  EXPECT_EQ(disagreement(pv(PointState::OccludedInside, {7, 5, 5}),
                         pv(PointState::OccludedSurface, {6, 5, 5}), p),
            Kind::None);
  // Opportunities: what the 6-ray alone made possible.
  EXPECT_EQ(opportunity(vis, p), Kind::Blocked26);
  EXPECT_EQ(opportunity(back, p), Kind::None);
  EXPECT_EQ(opportunity(pv(PointState::OccludedInside, {4, 4, 4}), p), Kind::FirstStep);
  EXPECT_EQ(opportunity(pv(PointState::OccludedInside, {5, 8, 5}), p), Kind::ThroughInside);
  EXPECT_EQ(opportunity(pv(PointState::OccludedSurface, {3, 5, 5}), p), Kind::GrazingSurface);
  for (int k = 0; k < kKinds; ++k)
    EXPECT_EQ(parse_kind(to_string(static_cast<Kind>(k))), static_cast<Kind>(k));
  EXPECT_THROW(parse_kind("leak_inside"), InvalidInput);
}

TEST(ConjectureKinds, ThroughInsideOpportunityOnARealScene) {
  // A wall x in [6, 6 + thick) in front of a block, viewed along +x (the rays run toward −x).
  // With the tangent criterion surface points never stop a ray, so the 6-ray of a block point
  // runs on until the wall's inside: a four-voxel wall has inside points (x = 7, 8), a
  // two-voxel wall has none. The 26-ray has one voxel per x-slice (x drives), so it cannot
  // skip the two inside slices either: no through_inside disagreement.
  for (int thick : {2, 4}) {
    const Scene s = make_scene({20, 16, 16}, [&](int i, int j, int k) {
      const bool wall = i >= 6 && i < 6 + thick && j >= 1 && j <= 14 && k >= 1 && k <= 14;
      const bool block = i >= 12 && i <= 16 && j >= 5 && j <= 10 && k >= 5 && k <= 10;
      return wall || block;
    });
    const Prepared f = prepare(s);
    const ViewRuns r = run_view(f.cs, f.pts, f.normals, Camera::orthographic(Vec3(1, 0.05, 0.03)),
                                Criterion::parse("tangent"));
    std::size_t through = 0, possible = 0, front = 0;
    for (std::size_t n = 0; n < f.pts.size(); ++n) {
      const Coord p = f.pts.points[n];
      if (p.i != 12 || p.j < 6 || p.j > 9 || p.k < 6 || p.k > 9) continue;
      ++front;  // the block's front face, interior part
      through += disagreement(r.six[n], r.twentysix[n], p) == Kind::ThroughInside;
      possible += opportunity(r.six[n], p) == Kind::ThroughInside;
    }
    ASSERT_EQ(front, 16u);
    EXPECT_EQ(through, 0u);
    EXPECT_EQ(possible, thick == 2 ? 0u : 16u) << "wall thickness " << thick;
  }
}

TEST(ConjectureHypotheses, KnownShapes) {
  // A thick cube's 6-border: (6,26) surface (design reference), no tunnels, well composed; it
  // fails mr(26,6) and s6_touches_inside at its edges, so neither dt(26,6) nor the paper's.
  const Scene cube = make_scene({12, 12, 12}, [](int i, int j, int k) {
    return i >= 2 && j >= 2 && k >= 2 && i <= 9 && j <= 9 && k <= 9;
  });
  const Topology t = topology(classify(cube, Border::Six));
  EXPECT_EQ(t.mr6_26_failed, 0u);
  EXPECT_GT(t.mr26_6_failed, 0u);
  EXPECT_EQ(t.tunnels26, 0u);
  EXPECT_EQ(t.i_tunnels26, 0u);
  EXPECT_TRUE(t.well_composed());
  EXPECT_FALSE(t.s6_touches_inside);
  const std::set<std::string> h = hyps(t);
  EXPECT_TRUE(h.count("dt(6,26)"));
  EXPECT_TRUE(h.count("dt(6,26)+wc"));
  EXPECT_FALSE(h.count("dt(26,6)"));
  EXPECT_FALSE(h.count("paper"));
  // Its 6-dilation without the edges and corners (a cube "rounded" by 6-dilating a smaller
  // one): every border point is 6-adjacent to the inside, and S separates: the paper's.
  const Scene round = make_scene({14, 14, 14}, [](int i, int j, int k) {
    const int out = (i < 4 || i > 9) + (j < 4 || j > 9) + (k < 4 || k > 9);
    const bool in_big = i >= 3 && j >= 3 && k >= 3 && i <= 10 && j <= 10 && k <= 10;
    return in_big && out <= 1;
  });
  const Topology tr = topology(classify(round, Border::Six));
  EXPECT_TRUE(tr.s6_touches_inside);
  EXPECT_TRUE(tr.sep_components6);
  EXPECT_TRUE(hyps(tr).count("paper"));
  // A one-voxel plate has no inside point and does not separate: in no claimed hypothesis.
  const Scene plate = make_scene({12, 12, 5}, [](int i, int j, int k) {
    return k == 2 && i >= 2 && j >= 2 && i <= 9 && j <= 9;
  });
  for (const auto& c : hypotheses())
    if (c.claimed) {
      EXPECT_FALSE(hyps(topology(classify(plate, Border::Six))).count(c.name)) << c.name;
    }
  // Two cubes sharing only an edge, joined by a face elsewhere: the edge contact is a critical
  // configuration.
  const Scene l = make_scene({14, 14, 14}, [](int i, int j, int k) {
    const bool a = i >= 2 && i <= 5 && j >= 2 && j <= 5 && k >= 2 && k <= 11;
    const bool b = i >= 6 && i <= 9 && j >= 6 && j <= 9 && k >= 2 && k <= 5;
    const bool bridge =
        i >= 2 && i <= 9 && j >= 2 && j <= 9 && k >= 8 && k <= 11 && (i <= 5 || j >= 6);
    return a || b || bridge;
  });
  EXPECT_FALSE(topology(classify(l, Border::Six)).well_composed());
  EXPECT_FALSE(hyps(topology(classify(l, Border::Six))).count("well-composed"));
  // Two objects: the predicates hold for the scene only when they hold for both.
  Scene two = cube;
  const Scene shifted = make_scene({12, 12, 12}, [](int i, int j, int k) {
    return k == 11 && i >= 2 && j >= 2 && i <= 9 && j <= 9;
  });
  for (std::size_t v = 0; v < two.ids.size(); ++v)
    if (shifted.ids[v]) two.ids[v] = 2;
  two.objects.push_back({2, "plate", 0});
  two.recount();
  const Topology t2 = topology(classify(two, Border::Six));
  EXPECT_EQ(t2.objects, 2u);
  EXPECT_FALSE(hyps(t2).count("dt(6,26)"));
  EXPECT_EQ(t2.surface, t.surface + 64u);
}

TEST(ConjectureHypotheses, InvariantUnderTheFortyEightCubeSymmetries) {
  std::vector<Scene> scenes;
  for (Family f :
       {Family::Torus, Family::Polycube, Family::Slab, Family::Difference, Family::Ellipsoid}) {
    ShapeSpec s;
    s.family = f;
    s.index = 3;
    s.resolution = 16;
    s.seed = 7;
    scenes.push_back(generate_shape(s).scene);
  }
  scenes.push_back(fig2a());
  std::set<std::string> classes;
  for (const Scene& s : scenes) {
    const Topology ref = topology(classify(s, Border::Six));
    classes.insert(hypotheses_of(ref));
    const std::array<std::array<int, 3>, 6> perms = {
        {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}}};
    for (const auto& perm : perms)
      for (int m = 0; m < 8; ++m) {
        const std::array<bool, 3> flip = {(m & 1) != 0, (m & 2) != 0, (m & 4) != 0};
        const Scene t = transform(s, perm, flip);
        ASSERT_EQ(t.objects[0].voxels, s.objects[0].voxels);
        const Topology q = topology(classify(t, Border::Six));
        const std::string where = "perm " + std::to_string(perm[0]) + std::to_string(perm[1]) +
                                  std::to_string(perm[2]) + " flip " + std::to_string(m);
        EXPECT_EQ(q.o6_connected, ref.o6_connected) << where;
        EXPECT_EQ(q.s6_touches_inside, ref.s6_touches_inside) << where;
        EXPECT_EQ(q.separating6, ref.separating6) << where;
        EXPECT_EQ(q.separating26, ref.separating26) << where;
        EXPECT_EQ(q.sep_components6, ref.sep_components6) << where;
        EXPECT_EQ(q.sep_components26, ref.sep_components26) << where;
        EXPECT_EQ(q.mr26_6_failed, ref.mr26_6_failed) << where;
        EXPECT_EQ(q.mr6_26_failed, ref.mr6_26_failed) << where;
        EXPECT_EQ(q.tunnels26, ref.tunnels26) << where;
        EXPECT_EQ(q.i_tunnels26, ref.i_tunnels26) << where;
        EXPECT_EQ(q.critical_O, ref.critical_O) << where;
        EXPECT_EQ(q.critical_I, ref.critical_I) << where;
        EXPECT_EQ(hypotheses_of(q), hypotheses_of(ref)) << where;
      }
  }
  EXPECT_GE(classes.size(), 2u) << "the shapes should span several hypothesis sets";
}

TEST(ConjectureShapes, DeterministicFromTheSeed) {
  for (Family f : {Family::Ball, Family::Shell, Family::Union, Family::Polycube}) {
    ShapeSpec s;
    s.family = f;
    s.index = 5;
    s.resolution = 20;
    s.seed = 11;
    const Shape a = generate_shape(s), b = generate_shape(s);
    EXPECT_EQ(a.scene.ids, b.scene.ids) << to_string(f);
    ASSERT_EQ(a.scene.objects.size(), 1u) << to_string(f);
    s.seed = 12;
    EXPECT_NE(generate_shape(s).scene.ids, a.scene.ids) << to_string(f);
  }
}

/// A disagreement of `kind` other than None in the scene under the camera, or nullopt.
std::optional<std::pair<Coord, Kind>> first_disagreement(const Scene& s, const Camera& cam) {
  const Prepared f = prepare(s);
  const ViewRuns r = run_view(f.cs, f.pts, f.normals, cam);
  for (std::size_t n = 0; n < f.pts.size(); ++n) {
    const Kind k = disagreement(r.six[n], r.twentysix[n], f.pts.points[n]);
    if (k != Kind::None) return std::make_pair(f.pts.points[n], k);
  }
  return std::nullopt;
}

void check_shrink(const Scene& scene, const Camera& cam) {
  const auto d = first_disagreement(scene, cam);
  ASSERT_TRUE(d);
  std::vector<std::string> keep;
  for (const auto& h : hyps(topology(classify(scene, Border::Six))))
    if (h != "all") keep.push_back(h);
  Witness w{scene, d->first, d->second, keep};
  ShrinkOptions so;
  so.seconds = 60;
  ASSERT_TRUE(holds(w, cam, so));
  ShrinkReport rep;
  const Witness s = shrink(w, cam, so, &rep);
  EXPECT_LT(rep.voxels_after, rep.voxels_before);
  EXPECT_EQ(s.scene.objects[0].voxels, rep.voxels_after);
  EXPECT_EQ(s.hypotheses, keep);
  EXPECT_EQ(s.kind, w.kind);
  // Independent re-check with the full-scene path: classification and compute_visibility.
  const Prepared f = prepare(s.scene);
  for (const auto& h : keep) EXPECT_TRUE(hyps(topology(f.cs)).count(h)) << h;
  const ViewRuns r = run_view(f.cs, f.pts, f.normals, cam);
  bool found = false;
  for (std::size_t n = 0; n < f.pts.size(); ++n)
    if (f.pts.points[n] == s.point) {
      found = true;
      EXPECT_EQ(disagreement(r.six[n], r.twentysix[n], s.point), w.kind);
    }
  EXPECT_TRUE(found);
  // World position of the point is kept (the camera is unchanged).
  EXPECT_TRUE(s.scene.spec().world(s.point).isApprox(scene.spec().world(d->first)));
  // 1-minimal: removing any single voxel (other than p) loses the property.
  if (rep.complete && rep.voxels_after <= 400) {
    for (std::size_t v = 0; v < s.scene.ids.size(); ++v) {
      if (!s.scene.ids[v] || s.scene.spec().coord(v) == s.point) continue;
      Scene trial = s.scene;
      trial.ids[v] = 0;
      trial.recount();
      Witness t = s;
      t.scene = normalize(trial, s.point);
      EXPECT_FALSE(holds(t, cam, so)) << "voxel " << v << " was removable";
    }
  }
}

TEST(ConjectureShrink, KeepsTheDisagreementAndTheHypothesesThinPart) {
  check_shrink(fig2a(), Camera::orthographic(-Vec3(1, 1, 1)));
}

TEST(ConjectureShrink, KeepsTheDisagreementAndTheHypothesesGeneratedShape) {
  // The first generated shape with a disagreement (deterministic search).
  for (int i = 0; i < 40; ++i) {
    ShapeSpec s;
    s.family = i % 2 ? Family::Box : Family::Ellipsoid;
    s.index = i;
    s.resolution = 16;
    const Shape sh = generate_shape(s);
    for (Vec3 d : {Vec3(0.3, -0.5, -0.8), Vec3(-0.7, 0.2, 0.4), Vec3(0.1, 0.9, -0.2)}) {
      const Camera cam = Camera::orthographic(d);
      if (first_disagreement(sh.scene, cam)) {
        SCOPED_TRACE(s.id());
        check_shrink(sh.scene, cam);
        return;
      }
    }
  }
  GTEST_SKIP() << "no disagreement among the searched shapes";
}

StudyConfig tiny_config(const std::string& witness_classes) {
  const std::string text = R"(kind: conjecture
name: tiny
seed: 5
resolutions: [16]
views: {ortho: 2, persp: 2}
mesh_reference: {enabled: true, detail: 3}
witnesses: {per_kind: 1, shrink_seconds: 60, max_trials: 300, classes: )" +
                           witness_classes + R"(}
families:
  - {family: slab, count: 2}
  - {family: ball, count: 1}
  - {family: polycube, count: 2}
)";
  return parse_study_config(text, "tiny.yaml", ".");
}

harness::Table without_time(const fs::path& p) {
  harness::Table t = harness::read_csv(p);
  const int c = t.column("time_s");
  if (c >= 0)
    for (auto& r : t.rows) r[static_cast<std::size_t>(c)].clear();
  return t;
}

TEST(ConjectureSweep, DeterministicForASeedAndShardsMergeToTheSameResult) {
  const StudyConfig cfg = tiny_config("all");
  TempDir a, b, s0, s1, m;
  StudyOptions o;
  o.progress = false;
  o.out = a.path();
  const StudyReport ra = run_study(cfg, o);
  EXPECT_EQ(ra.cases, 5u * 4u);
  EXPECT_GT(ra.witnesses, 0u);
  o.out = b.path();
  run_study(cfg, o);
  for (const char* f : {"shapes.csv", "cases.csv", "disagreements.csv", "witnesses.csv"})
    EXPECT_EQ(without_time(a / f).rows, without_time(b / f).rows) << f;
  for (const auto& e : fs::directory_iterator(a / "witnesses"))
    EXPECT_EQ(slurp(e.path() / "scene.vol"),
              slurp(b / "witnesses" / e.path().filename().string() / "scene.vol"));
  // Resume: a second run in the same folder computes nothing.
  o.out = a.path();
  EXPECT_EQ(run_study(cfg, o).computed, 0u);
  // Shards + merge.
  o.shard_count = 2;
  o.shard_index = 0, o.out = s0.path();
  run_study(cfg, o);
  o.shard_index = 1, o.out = s1.path();
  run_study(cfg, o);
  EXPECT_THROW(merge_study(cfg, m.path(), {s0.path()}), InvalidInput);
  merge_study(cfg, m.path(), {s0.path(), s1.path()});
  for (const char* f : {"shapes.csv", "cases.csv", "disagreements.csv", "witnesses.csv"})
    EXPECT_EQ(without_time(a / f).rows, without_time(m / f).rows) << f;
  // Different seed, different shapes.
  StudyConfig other = cfg;
  other.seed = 6;
  EXPECT_NE(shape_list(other)[0].id(), "");
  TempDir c;
  o.shard_count = 1, o.shard_index = 0, o.out = c.path();
  run_study(other, o);
  EXPECT_NE(without_time(a / "cases.csv").rows, without_time(c / "cases.csv").rows);
}

TEST(ConjectureSweep, BadConfigsNameTheFileAndTheKey) {
  auto msg = [](const std::string& text) {
    try {
      parse_study_config(text, "bad.yaml", ".");
    } catch (const InvalidInput& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(msg("kind: run\nfamilies: [{family: ball}]\n").find("bad.yaml:1: kind"),
            std::string::npos);
  EXPECT_NE(msg("kind: conjecture\nfamilies: [{family: blob}]\n").find("unknown shape family"),
            std::string::npos);
  EXPECT_NE(msg("kind: conjecture\nfoo: 1\nfamilies: [{family: ball}]\n").find("foo: unknown key"),
            std::string::npos);
  EXPECT_NE(msg("kind: conjecture\nnormals: true\nfamilies: [{family: ball}]\n").find("normals"),
            std::string::npos);
  // Duplicate keys (yaml-cpp would keep the first silently), at the top and in a family.
  EXPECT_EQ(msg("kind: conjecture\nseed: 1\nseed: 2\nfamilies: [{family: ball}]\n"),
            "bad.yaml:3: seed: duplicate key (first at line 2)");
  EXPECT_EQ(msg("kind: conjecture\nfamilies:\n  - {family: ball, count: 2, count: 3}\n"),
            "bad.yaml:3: families[0].count: duplicate key (first at line 3)");
}

int run(const std::string& cmd) {
  const int raw = std::system(cmd.c_str());
  return WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
}

TEST(ConjectureSweep, MetaJsonHasTheKeysOfVoxRun) {
  const StudyConfig cfg = tiny_config("claimed");
  TempDir d;
  StudyOptions o;
  o.progress = false;
  o.out = d.path();
  o.shard_index = 1, o.shard_count = 400;  // a shard of few shapes: no witness pass
  run_study(cfg, o);
  const nlohmann::json m = nlohmann::json::parse(slurp(d / "meta.json"));
  for (const char* k : {"name", "kind", "description", "config_source", "config_hash", "cells",
                        "shard", "git_revision", "build", "versions", "machine", "config", "date"})
    EXPECT_TRUE(m.contains(k)) << k;
  EXPECT_EQ(m["kind"], "conjecture");
  EXPECT_EQ(m["cells"], shape_list(cfg).size());
  EXPECT_EQ(m["shard"], "1/400");
  EXPECT_EQ(m["config"], cfg.text);
}

TEST(ConjectureSweep, CliRejectsDuplicateKeysAndBadShards) {
  TempDir d;
  std::ofstream(d / "dup.yaml")
      << "kind: conjecture\nname: dup\nname: dup2\nfamilies: [{family: ball}]\n";
  std::ofstream(d / "ok.yaml") << "kind: conjecture\nname: ok\nfamilies: [{family: ball}]\n";
  const std::string log = (d / "log").string();
  EXPECT_EQ(run(std::string(VOX_CLI) + " conjecture " + (d / "dup.yaml").string() + " --out " +
                (d / "out").string() + " --quiet > " + log + " 2>&1"),
            1);
  EXPECT_NE(slurp(log).find((d / "dup.yaml").string() + ":3: name: duplicate key"),
            std::string::npos)
      << slurp(log);
  for (const char* bad : {"2/2", "x/2", "1", "-1/2", "0/0", "1/2/3"}) {
    EXPECT_NE(run(std::string(VOX_CLI) + " conjecture " + (d / "ok.yaml").string() + " --shard " +
                  bad + " --out " + (d / "out").string() + " --quiet > " + log + " 2>&1"),
              0)
        << bad;
    const std::string err = slurp(log);
    EXPECT_NE(err.find("--shard"), std::string::npos) << err;
    EXPECT_NE(err.find(std::string("'") + bad + "'"), std::string::npos) << err;
    EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;  // one line: the error
  }
  EXPECT_FALSE(fs::exists(d / "out"));
}

TEST(ConjectureWitness, FilesAreWhatVoxVisibleWrites) {
  TempDir d;
  const std::string cfg = R"(kind: conjecture
name: tiny
seed: 5
resolutions: [16]
views: {ortho: 2, persp: 2}
witnesses: {per_kind: 1, shrink_seconds: 60, max_trials: 200, classes: all}
families:
  - {family: slab, count: 2}
)";
  std::ofstream(d / "tiny.yaml") << cfg;
  ASSERT_EQ(run(std::string(VOX_CLI) + " conjecture " + (d / "tiny.yaml").string() + " --out " +
                (d / "out").string() + " --quiet > " + (d / "log").string() + " 2>&1"),
            0)
      << slurp(d / "log");
  int checked = 0;
  for (const auto& e : fs::directory_iterator(d / "out" / "witnesses")) {
    const fs::path w = e.path();
    const nlohmann::json json = nlohmann::json::parse(slurp(w / "witness.json"));
    const std::string camera = json.at("camera"), normals = json.at("normals"),
                      crit = json.at("criterion");
    // The keys witness.json has always had, each of its type.
    for (const char* k :
         {"id", "scene", "camera", "criterion", "normals", "kind", "state6", "state26"})
      EXPECT_TRUE(json.at(k).is_string()) << k;
    for (const char* k : {"point", "point_world", "blocker6", "blocker26", "kept_hypotheses",
                          "hypotheses", "recheck"})
      EXPECT_TRUE(json.at(k).is_array()) << k;
    for (const char* k : {"checks", "shrink", "source"}) EXPECT_TRUE(json.at(k).is_object()) << k;
    EXPECT_EQ(json.at("border"), 6);
    EXPECT_EQ(json.at("scene"), "scene.vol");
    EXPECT_EQ(json.at("recheck").size(), 2u);
    EXPECT_EQ(json.at("checks").at("objects"), json.at("objects"));
    ASSERT_FALSE(camera.empty());
    for (const char* rays : {"6", "26"}) {
      const std::string out = (d / (std::string("x") + rays + ".ply")).string();
      ASSERT_EQ(run("cd " + w.string() + " && " + VOX_CLI + " visible scene.vol " + camera +
                    " --criterion " + crit + " --rays " + rays + " --normals " + normals + " -o " +
                    out + " > /dev/null"),
                0);
      EXPECT_EQ(slurp(out), slurp(w / (std::string("rays") + rays + ".ply")))
          << w << " rays " << rays;
    }
    // The point's states in the two files differ as witness.json says.
    const PointsPly p6 = read_points_ply(w / "rays6.ply"), p26 = read_points_ply(w / "rays26.ply");
    ASSERT_EQ(json.at("point").size(), 3u);
    const Coord p{json["point"][0].get<int>(), json["point"][1].get<int>(),
                  json["point"][2].get<int>()};
    bool found = false;
    for (std::size_t n = 0; n < p6.points.size(); ++n)
      if (p6.points.points[n] == p) {
        found = true;
        EXPECT_EQ(to_string(disagreement(p6.visibility[n], p26.visibility[n], p)),
                  json.at("kind").get<std::string>());
      }
    EXPECT_TRUE(found);
    EXPECT_TRUE(fs::is_regular_file(w / "ray.png"));
    ++checked;
  }
  EXPECT_GT(checked, 0);
}

}  // namespace
}  // namespace vox::conjecture
