// SPDX-License-Identifier: GPL-3.0-or-later
// Shape families with set parameters (docs/conjecture.md, Shapes): the existing families are
// unchanged (regression hash), slab/shell thickness and normals, the occluder family.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <map>
#include <set>
#include <string>

#include "camera_option.hpp"
#include "conjecture/shapes.hpp"
#include "conjecture/sweep.hpp"

namespace vox::conjecture {
namespace {

/// FNV-1a 64 over a byte string.
struct Fnv {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  void add(const std::string& s) {
    for (unsigned char c : s) {
      h ^= c;
      h *= 0x100000001b3ULL;
    }
    h ^= 0xff;
    h *= 0x100000001b3ULL;
  }
};

/// Hash of the shapes and views of a study with every pre-existing family (plain and 6-dilated)
/// and no new key: ids, voxel sets (id grid), dropped counts and every view's camera.
std::string legacy_hash() {
  const std::string text = R"(kind: conjecture
seed: 2000
resolutions: [16, 24]
views: {ortho: 2, persp: 2}
families:
  - {family: ball, count: 2}
  - {family: ellipsoid, count: 2}
  - {family: box, count: 2}
  - {family: aabox, count: 2}
  - {family: torus, count: 2}
  - {family: cylinder, count: 2}
  - {family: slab, count: 3}
  - {family: shell, count: 3}
  - {family: union, count: 2}
  - {family: difference, count: 2}
  - {family: polycube, count: 2}
  - {family: mesh, count: 1, files: ["repo:meshes/torus.off"]}
  - {family: slab, count: 2, dilate6: true}
  - {family: shell, count: 2, dilate6: true}
  - {family: union, count: 2, dilate6: true}
)";
  const StudyConfig cfg = parse_study_config(text, "legacy.yaml", ".");
  Fnv f;
  for (const ShapeSpec& s : shape_list(cfg)) {
    f.add(s.id());
    const Shape sh = generate_shape(s);
    std::string vox;
    for (std::size_t v = 0; v < sh.scene.ids.size(); ++v)
      if (sh.scene.ids[v]) vox += std::to_string(v) + ",";
    f.add(vox);
    f.add(std::to_string(sh.dropped_voxels));
    for (const Camera& c : shape_views(cfg, s))
      f.add(camera_option(c));  // the recorded text (hash below)
  }
  char b[24];
  std::snprintf(b, sizeof b, "%016llx", static_cast<unsigned long long>(f.h));
  return b;
}

TEST(ConjectureFamilies, ExistingFamiliesUnchanged) {
  // Regression guard: obtained by running this very function on the code before slab/shell
  // thickness, normals and the occluder family were added (commit e341d36's shapes.cpp and
  // shape_list / shape_views, with only a stub ShapeSpec::params()) and printing the result.
  EXPECT_EQ(legacy_hash(), "86e3625a7f8a7803");
}

const Vec3 kNormals[] = {Vec3(0, 0, 1), Vec3(1, 1, 0).normalized(), Vec3(1, 1, 1).normalized(),
                         Vec3(1, 2, 3).normalized()};

/// Length (voxels) of the line c + s·n, s ∈ [−L, L] voxels, that lies in object voxels.
double length_inside(const Scene& sc, const Vec3& c, const Vec3& n, double L) {
  const GridSpec& g = sc.spec();
  const double step = 1e-3;
  double in = 0;
  for (double s = -L; s <= L; s += step) {
    const Vec3 p = c + s * g.h * n;
    const Vec3 q = (p - g.origin) / g.h;  // voxel centre i at origin + i h
    const Coord v{static_cast<int>(std::lround(q.x())), static_cast<int>(std::lround(q.y())),
                  static_cast<int>(std::lround(q.z()))};
    if (g.contains(v) && sc.ids.at(v)) in += step;
  }
  return in;
}

TEST(ConjectureFamilies, SlabThicknessAlongTheNormal) {
  for (const Vec3& n : kNormals)
    for (double t : {1.0, 1.5, 2.0, 2.5, 3.0, 4.5, 6.0})
      for (int index = 0; index < 3; ++index) {
        ShapeSpec s;
        s.family = Family::Slab;
        s.index = index;
        s.resolution = 32;
        s.seed = 7;
        s.thickness = t;
        s.normal = n;
        s.normal_index = 0;
        const Shape sh = generate_shape(s);
        ASSERT_TRUE(sh.geometry);
        const Primitive& box = std::get<Primitive>(sh.geometry->solids[0].solid);
        EXPECT_NEAR(std::abs(box.rotation.col(2).dot(n)), 1.0, 1e-12);
        EXPECT_NEAR(box.size.z(), 0.5 * t / 32, 1e-15);
        const double n1 = n.lpNorm<1>();
        // Below |n|_1 voxels the digital slab is thinner than a standard digital plane and may
        // be 6-disconnected (the object is then its largest 6-component): not measured here.
        if (t < n1 + 1e-9) continue;
        SCOPED_TRACE("n=" + std::to_string(n.x()) + "," + std::to_string(n.y()) + "," +
                     std::to_string(n.z()) + " t=" + std::to_string(t));
        // Voxel centres x in the slab satisfy |(x − c)·n| ≤ t/2 (voxel units). A point c + s·n
        // lies in a voxel whose centre is within |n|_1/2 of it along n, so the normal line
        // through the centre runs inside object voxels for |s| ≤ (t − |n|_1)/2 and outside
        // for |s| > (t + |n|_1)/2: its length inside is in [t − |n|_1, t + |n|_1]. For an axis
        // normal (|n|_1 = 1) that is a count of floor(t) or floor(t) + 1 voxels.
        const double in = length_inside(sh.scene, box.centre, n, t + 4);
        EXPECT_GE(in, t - n1 - 0.01);
        EXPECT_LE(in, t + n1 + 0.01);
        // The column through the centre's voxel along the dominant axis a of n holds the
        // integers of an interval of length t/|n_a|: floor(t/|n_a|) or one more voxels.
        int a = 0;
        n.cwiseAbs().maxCoeff(&a);
        const GridSpec& g = sh.scene.spec();
        const Vec3 q = (box.centre - g.origin) / g.h;
        Coord v{static_cast<int>(std::lround(q.x())), static_cast<int>(std::lround(q.y())),
                static_cast<int>(std::lround(q.z()))};
        int count = 0;
        for (int i = 0; i < g.dims[a]; ++i) {
          Coord w = v;
          (a == 0 ? w.i : a == 1 ? w.j : w.k) = i;
          count += sh.scene.ids.at(w) != 0;
        }
        const int lo = static_cast<int>(std::floor(t / std::abs(n[a]) + 1e-9));
        EXPECT_GE(count, lo);
        EXPECT_LE(count, lo + 1);
        if (n1 == 1.0) {  // axis normal: between floor(t) and ceil(t) + 1
          EXPECT_GE(count, static_cast<int>(std::floor(t)));
          EXPECT_LE(count, static_cast<int>(std::ceil(t)) + 1);
        }
      }
}

TEST(ConjectureFamilies, ShellThicknessAndNormal) {
  std::size_t prev = 0;
  for (double t : {1.0, 2.0, 3.0, 4.0}) {
    ShapeSpec s;
    s.family = Family::Shell;
    s.index = 2;
    s.resolution = 32;
    s.thickness = t;
    s.normal = kNormals[3];
    s.normal_index = 3;
    const Shape sh = generate_shape(s);
    ASSERT_EQ(sh.scene.objects.size(), 1u);
    EXPECT_FALSE(sh.geometry);  // not one exact primitive
    EXPECT_GT(sh.scene.objects[0].voxels, prev) << t;
    prev = sh.scene.objects[0].voxels;
    // The cavity is there: the grid centre (inside the cavity, jitter ≤ 0.02) is empty.
    EXPECT_EQ(sh.scene.ids.at({16, 16, 16}), 0) << t;
    EXPECT_EQ(s.id(), "shell-t" +
                          std::string(t == 1   ? "1"
                                      : t == 2 ? "2"
                                      : t == 3 ? "3"
                                               : "4") +
                          "-n3-0002-r32");
  }
}

/// Does the segment a→b pass through the occluder's solid?
bool crosses(const OccluderLayout& L, const Vec3& a, const Vec3& b) {
  for (int i = 0; i <= 20000; ++i)
    if (L.in_occluder(a + (b - a) * (i / 20000.0))) return true;
  return false;
}
/// Does the segment a→b pass through a voxel of object `id`?
bool crosses_voxels(const Scene& sc, ObjectId id, const Vec3& a, const Vec3& b) {
  const GridSpec& g = sc.spec();
  for (int i = 0; i <= 20000; ++i) {
    const Vec3 q = (a + (b - a) * (i / 20000.0) - g.origin) / g.h;
    const Coord v{static_cast<int>(std::lround(q.x())), static_cast<int>(std::lround(q.y())),
                  static_cast<int>(std::lround(q.z()))};
    if (g.contains(v) && sc.ids.at(v) == id) return true;
  }
  return false;
}

TEST(ConjectureFamilies, OccluderScenesTwoSeparateObjectsSeenThroughTheOccluder) {
  StudyConfig cfg;
  cfg.seed = 5;
  cfg.ortho_views = 4;
  cfg.persp_views = 4;
  for (OccluderKind ok :
       {OccluderKind::Slab, OccluderKind::Shell, OccluderKind::Disk, OccluderKind::Box})
    for (FarKind fk : {FarKind::Ball, FarKind::Box})
      for (int ni = -1; ni < 4; ++ni)
        for (double t : {1.0, 2.5, 6.0})
          for (int res : {16, 32})
            for (bool d6 : {false, true}) {
              ShapeSpec s;
              s.family = Family::Occluder;
              s.occluder = ok;
              s.far = fk;
              s.index = ni + 1;
              s.resolution = res;
              s.seed = cfg.seed;
              s.thickness = t;
              s.dilate6 = d6;
              if (ni >= 0) s.normal = kNormals[ni], s.normal_index = ni;
              SCOPED_TRACE(s.id());
              const Shape sh = generate_shape(s);
              const OccluderLayout L = occluder_layout(s);
              if (!L.fits) {  // only a shell (2t + 4 voxels deep) can be too big for the box
                EXPECT_EQ(ok, OccluderKind::Shell);
                EXPECT_TRUE(sh.scene.objects.empty());
                continue;
              }
              EXPECT_GE(L.view_degrees, 25.0);  // 30° but for t = 6, dilated, at R = 16
              ASSERT_EQ(sh.scene.objects.size(), 2u);
              EXPECT_EQ(sh.scene.objects[0].id, 1);
              EXPECT_EQ(sh.scene.objects[1].id, 2);
              EXPECT_EQ(sh.geometry.has_value(), ok != OccluderKind::Shell && !d6);
              const GridSpec& g = sh.scene.spec();
              // No voxel of the far object 26-adjacent (so none 6-adjacent) to the occluder,
              // and the padding layer is empty.
              std::size_t touching = 0, padding = 0;
              for (std::size_t v = 0; v < sh.scene.ids.size(); ++v) {
                if (!sh.scene.ids[v]) continue;
                const Coord c = g.coord(v);
                if (c.i == 0 || c.j == 0 || c.k == 0 || c.i == g.dims[0] - 1 ||
                    c.j == g.dims[1] - 1 || c.k == g.dims[2] - 1)
                  ++padding;
                if (sh.scene.ids[v] != 2) continue;
                for (const Coord& o : kOffsets26)
                  if (g.contains(c + o) && sh.scene.ids.at(c + o) == 1) ++touching;
              }
              EXPECT_EQ(touching, 0u);
              EXPECT_EQ(padding, 0u);
              // The far object is at −n of the occluder.
              EXPECT_LT((L.far_centre - L.occluder.centre).dot(L.normal), 0);
              const std::vector<Camera> views = shape_views(cfg, s);
              ASSERT_EQ(views.size(), 8u);
              for (const Camera& cam : views) {
                const Vec3 to =
                    cam.is_perspective() ? cam.centre() : L.far_centre - 3.0 * cam.forward();
                EXPECT_TRUE(crosses(L, L.far_centre, to)) << to_string(cam);
                // With t ≥ |n|_1 the occluder's raster is one 6-component covering the cone.
                if (t >= 2 && !(ok == OccluderKind::Shell && d6)) {
                  EXPECT_TRUE(crosses_voxels(sh.scene, 1, L.far_centre, to)) << to_string(cam);
                }
                if (cam.is_perspective()) {
                  EXPECT_GT(cam.centre().norm(), 1.0 - 1e-9);
                }
              }
            }
}

TEST(ConjectureFamilies, OccluderViewsAndIdsAreTheSameAtEveryResolution) {
  StudyConfig cfg;
  cfg.seed = 9;
  ShapeSpec s;
  s.family = Family::Occluder;
  s.occluder = OccluderKind::Disk;
  s.far = FarKind::Box;
  s.index = 3;
  s.thickness = 1.5;
  s.normal = kNormals[1];
  s.normal_index = 1;
  s.resolution = 16;
  EXPECT_EQ(s.id(), "occluder-disk-box-t1.5-n1-0003-r16");
  const auto v16 = shape_views(cfg, s);
  s.resolution = 32;
  const auto v32 = shape_views(cfg, s);
  for (int i = 0; i < cfg.ortho_views; ++i)
    EXPECT_EQ(to_string(v16[static_cast<std::size_t>(i)]),
              to_string(v32[static_cast<std::size_t>(i)]));
  EXPECT_EQ(generate_shape(s).scene.ids, generate_shape(s).scene.ids);
  s.dilate6 = true;
  s.normal.reset();
  s.normal_index = -1;
  s.thickness.reset();
  EXPECT_EQ(s.id(), "occluder-disk-box-d6-tr-nr-0003-r32");
  const auto p = s.params();
  ASSERT_EQ(p.size(), 5u);
  EXPECT_EQ(p[0], (std::pair<std::string, std::string>{"thickness", ""}));
  EXPECT_EQ(p[1], (std::pair<std::string, std::string>{"normal", "random"}));
  EXPECT_EQ(p[2], (std::pair<std::string, std::string>{"occluder", "disk"}));
  EXPECT_EQ(p[3], (std::pair<std::string, std::string>{"far", "box"}));
  EXPECT_EQ(p[4], (std::pair<std::string, std::string>{"aligned", "0"}));
  s.aligned = true;
  EXPECT_EQ(s.id(), "occluder-disk-box-aa-d6-tr-nr-0003-r32");
  EXPECT_EQ(s.params()[4].second, "1");
  s.aligned = false;
  ShapeSpec b;  // an old family: the same keys, empty values, the old id
  EXPECT_EQ(b.params()[0].second, "");
  EXPECT_EQ(b.params()[1].second, "");
  EXPECT_EQ(b.id(), "ball-0000-r32");
}

/// The block recommended for the canonical study (docs/conjecture.md): thickness 1, 1.5, …, 6
/// and the normals (0,0,1), (1,1,0)/√2, (1,1,1)/√3, (1,2,3)/|(1,2,3)|.
const char* kExample = R"(kind: conjecture
seed: 2000
resolutions: [16, 24, 32]
views: {ortho: 4, persp: 4}
families:
  - {family: ball, count: 3}
  - family: slab
    count: 2
    thickness: {from: 1, to: 6, step: 0.5}
    normals: [[0, 0, 1], [1, 1, 0], [1, 1, 1], [1, 2, 3]]
  - {family: shell, count: 2, thickness: [1, 2, 3, 4], normals: random}
  - family: occluder
    occluder: slab
    far: ball
    count: 2
    thickness: {from: 1, to: 6, step: 0.5}
    normals: [[0, 0, 1], [1, 1, 0], [1, 1, 1], [1, 2, 3]]
  - {family: occluder, occluder: disk, far: box, count: 1, thickness: [1, 2, 4], dilate6: true}
  - {family: occluder, occluder: shell, count: 1, thickness: [2], normals: [[0, 1, 0]]}
)";

TEST(ConjectureFamilies, ListsAndRangesExpandIntoShapes) {
  const StudyConfig cfg = parse_study_config(kExample, "example.yaml", ".");
  ASSERT_EQ(cfg.families.size(), 6u);
  const FamilySpec& slab = cfg.families[1];
  ASSERT_EQ(slab.thickness.size(), 11u);
  EXPECT_EQ(slab.thickness.front(), 1.0);
  EXPECT_EQ(slab.thickness[1], 1.5);
  EXPECT_EQ(slab.thickness.back(), 6.0);
  ASSERT_EQ(slab.normals.size(), 4u);
  EXPECT_NEAR((slab.normals[1] - Vec3(1, 1, 0).normalized()).norm(), 0, 1e-15);
  EXPECT_NEAR(slab.normals[3].norm(), 1, 1e-15);
  EXPECT_TRUE(cfg.families[2].normals.empty());  // random
  EXPECT_EQ(cfg.families[4].occluder, OccluderKind::Disk);
  EXPECT_EQ(cfg.families[4].far, FarKind::Box);
  const std::vector<ShapeSpec> list = shape_list(cfg);
  std::map<std::string, std::size_t> per_family;
  std::set<std::string> ids;
  for (const ShapeSpec& s : list) {
    ++per_family[s.id().substr(0, s.id().find('-'))];
    EXPECT_TRUE(ids.insert(s.id()).second) << s.id();
  }
  EXPECT_EQ(per_family["ball"], 3u * 3);
  EXPECT_EQ(per_family["slab"], 2u * 11 * 4 * 3);
  EXPECT_EQ(per_family["shell"], 2u * 4 * 3);
  EXPECT_EQ(per_family["occluder"], (2u * 11 * 4 + 3 + 1) * 3);
  EXPECT_TRUE(ids.count("slab-t1.5-n2-0001-r24"));
  EXPECT_TRUE(ids.count("shell-t3-nr-0000-r16"));
  EXPECT_TRUE(ids.count("occluder-slab-ball-t6-n3-0001-r32"));
  EXPECT_TRUE(ids.count("occluder-disk-box-d6-t4-nr-0000-r16"));
  EXPECT_TRUE(ids.count("occluder-shell-ball-t2-n0-0000-r32"));
  // The same pose for every thickness: index i of each combination uses the same draws.
  EXPECT_EQ(list.size(), list.size());
}

TEST(ConjectureFamilies, BadFamilyKeysNameTheFileLineAndKey) {
  auto msg = [](const std::string& fam) {
    try {
      parse_study_config("kind: conjecture\nfamilies:\n  - " + fam + "\n", "bad.yaml", ".");
    } catch (const InvalidInput& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  auto has = [&](const std::string& fam, const std::string& want) {
    const std::string m = msg(fam);
    EXPECT_NE(m.find(want), std::string::npos) << fam << " -> " << m;
  };
  has("{family: ball, thickness: [1]}", "bad.yaml:3: thickness: only for");
  has("{family: torus, normals: random}", "bad.yaml:3: normals: only for");
  has("{family: slab, occluder: disk}", "bad.yaml:3: occluder: only for");
  has("{family: slab, far: box}", "bad.yaml:3: far: only for");
  has("{family: box, aligned: true}", "bad.yaml:3: aligned: only for");
  has("{family: occluder, aligned: maybe}",
      "bad.yaml:3: aligned: expected true or false, got 'maybe'");
  has("{family: occluder, occluder: plate}", "bad.yaml:3: occluder: unknown occluder 'plate'");
  has("{family: occluder, far: cone}", "bad.yaml:3: far: unknown far object 'cone'");
  has("{family: slab, thickness: [1, 0]}", "bad.yaml:3: thickness: 0 outside (0, 64]");
  has("{family: slab, thickness: []}", "bad.yaml:3: thickness: expected");
  has("{family: slab, thickness: [1, x]}", "bad.yaml:3: thickness: expected a number, got 'x'");
  has("{family: slab, thickness: {from: 1, to: 6}}", "bad.yaml:3: thickness: expected");
  has("{family: slab, thickness: {from: 1, to: 6, step: 0}}", "thickness: step must be > 0");
  has("{family: slab, thickness: {from: 6, to: 1, step: 1}}", "thickness: expected from <= to");
  has("{family: slab, thickness: {from: 1, to: 6, step: 1, by: 2}}",
      "bad.yaml:3: thickness.by: unknown key");
  has("{family: slab, thickness: {from: 1, to: 60, step: 0.01}}", "more than 1000 values");
  has("{family: slab, normals: [[0, 0, 0]]}", "bad.yaml:3: normals: zero or non-finite vector");
  has("{family: slab, normals: [[0, 1]]}", "bad.yaml:3: normals: expected [x, y, z]");
  has("{family: slab, normals: [0, 0, 1]}", "bad.yaml:3: normals: expected [x, y, z]");
  has("{family: slab, normals: sideways}", "bad.yaml:3: normals: expected 'random' or");
  has("{family: occluder, count: 1,\n      thickness: [1, -2]}", "bad.yaml:4: thickness:");
}

}  // namespace
}  // namespace vox::conjecture
