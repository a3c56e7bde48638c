// SPDX-License-Identifier: GPL-3.0-or-later
// The scene layer: packed and dense storage give the same scene, points, normals, visibility
// and checks; the mesh policy, the memory check and volume sources behave as documented.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "support/process.hpp"
#include "vox/core/error.hpp"
#include "vox/io/volume.hpp"
#include "vox/mesh/primitive.hpp"
#include "vox/scene/load.hpp"
#include "vox/scene/reference.hpp"

namespace fs = std::filesystem;
using namespace vox;

namespace {

const fs::path kMeshes = VOX_SHARED_MESHES;

LoadedScene load(const std::vector<std::string>& src, Storage storage, int res = 0,
                 Border border = Border::Six) {
  LoadOptions o;
  o.resolution = res;
  o.storage = storage;
  o.border = border;
  return load_scene(src, o);
}

/// Same grid, objects, surface points and labels (the dense form of the packed scene).
void expect_same_scene(const LoadedScene& a, const LoadedScene& b, bool names = true) {
  ASSERT_EQ(a.spec(), b.spec());
  ASSERT_EQ(a.objects().size(), b.objects().size());
  for (std::size_t n = 0; n < a.objects().size(); ++n) {
    EXPECT_EQ(a.objects()[n].id, b.objects()[n].id);
    if (names) {
      EXPECT_EQ(a.objects()[n].name, b.objects()[n].name);
    }
    EXPECT_EQ(a.objects()[n].voxels, b.objects()[n].voxels);
  }
  EXPECT_EQ(a.points().points, b.points().points);
  EXPECT_EQ(a.points().objects, b.points().objects);
  EXPECT_EQ(a.inside_count(), b.inside_count());
  EXPECT_EQ(a.dense().scene.ids.data(), b.dense().scene.ids.data());
  EXPECT_EQ(a.dense().labels.data(), b.dense().labels.data());
}

}  // namespace

TEST(SceneLoad, BuiltInPackedByDefaultEqualsDense) {
  for (Border border : {Border::Six, Border::TwentySix}) {
    const LoadedScene p = load({"paper:two-spheres"}, Storage::Auto, 0, border);
    const LoadedScene d = load({"paper:two-spheres"}, Storage::Dense, 0, border);
    EXPECT_EQ(p.storage(), Storage::Packed);
    EXPECT_EQ(d.storage(), Storage::Dense);
    // Built-in default: 75 voxels along the longest axis.
    EXPECT_EQ(*std::max_element(p.spec().dims.begin(), p.spec().dims.end()), 75 + 2);
    expect_same_scene(p, d);
    // The inside count, independently: labels of the dense form.
    std::size_t inside = 0;
    for (Label l : d.dense().labels.data()) inside += l == Label::Inside;
    EXPECT_EQ(p.inside_count(), inside);
    EXPECT_EQ(p.description(), "paper:two-spheres");
  }
}

TEST(SceneLoad, NormalsVisibilityAndChecksAgreeAcrossStorage) {
  const LoadedScene p = load({"paper:two-cuboids"}, Storage::Packed, 40);
  const LoadedScene d = load({"paper:two-cuboids"}, Storage::Dense, 40);
  expect_same_scene(p, d);
  for (const char* n : {"tw", "zh", "true", "pca:r=2", "cd"}) {
    const NormalSpec spec = NormalSpec::parse(n);
    const auto np = p.normals(spec), nd = d.normals(spec);
    // Against the plain estimator on the dense scene.
    const auto ref = estimate_normals(d.dense(), d.points(), spec, &d.geometry());
    ASSERT_EQ(np.size(), ref.size()) << n;
    for (std::size_t i = 0; i < ref.size(); ++i) {
      EXPECT_EQ(np[i], ref[i]) << n << " point " << i;
      EXPECT_EQ(nd[i], ref[i]) << n << " point " << i;
    }
  }
  const auto normals = d.normals(NormalSpec::parse("tw"));
  for (const char* rays : {"26", "6", "mixed"}) {
    VisibilityOptions o;
    o.rays = parse_ray_options(rays);
    const Camera cam = Camera::orthographic(Vec3(0.3, -0.5, -1));
    VisibilityOptions plain = o;
    plain.reference = true;  // the plain walk
    const auto ref = compute_visibility(d.dense(), d.points(), normals, cam, plain);
    for (const LoadedScene* s : {&p, &d}) {
      const auto v = s->visibility(normals, cam, o);
      ASSERT_EQ(v.size(), ref.size());
      for (std::size_t i = 0; i < v.size(); ++i) {
        EXPECT_EQ(v[i].state, ref[i].state) << rays << " " << i;
        EXPECT_EQ(v[i].blocker, ref[i].blocker) << rays << " " << i;
        EXPECT_EQ(v[i].steps, ref[i].steps) << rays << " " << i;
      }
    }
  }
  for (const auto& o : p.objects()) {
    const auto cp = p.check(o.id), cd = check_object(d.dense(), o.id);
    ASSERT_EQ(cp.size(), cd.size());
    for (std::size_t i = 0; i < cp.size(); ++i) {
      EXPECT_EQ(cp[i].name, cd[i].name);
      EXPECT_EQ(cp[i].pass, cd[i].pass) << cp[i].name;
      EXPECT_EQ(cp[i].failed, cd[i].failed) << cp[i].name;
      EXPECT_EQ(cp[i].examples, cd[i].examples) << cp[i].name;
    }
  }
}

TEST(SceneLoad, ExactReferenceMatchesTheReferences) {
  const LoadedScene s = load({"paper:two-spheres"}, Storage::Auto, 40);
  const Camera cam = Camera::orthographic(Vec3(0.2, 0.1, -1));
  const ExactReference mesh(s, ReferenceKind::Mesh);
  EXPECT_EQ(mesh.visible(cam),
            MeshReference(s.geometry()).exact_visible(s.dense(), s.points(), cam));
  ASSERT_NE(mesh.mesh(), nullptr);
  const ExactReference cubes(s, parse_reference("cubes"));
  EXPECT_EQ(cubes.mesh(), nullptr);
  EXPECT_EQ(cubes.visible(cam), cube_visible(s.dense(), s.points(), cam));
  const ImageFrame frame = default_frame(s.spec(), cam);
  const DepthImage a = cubes.depth(cam, frame), b = render_depth_cubes(s.dense().scene, cam, frame);
  EXPECT_EQ(a.depth, b.depth);
  EXPECT_EQ(a.object, b.object);
  EXPECT_THROW(parse_reference("exact"), InvalidInput);
}

TEST(SceneLoad, VolumeSourceRoundTripsAndHasNoMeshReference) {
  const LoadedScene s = load({"paper:two-cuboids"}, Storage::Dense, 30);
  vox::test::TempDir dir("scene_load");
  const fs::path vol = dir.path() / "scene.vol";
  write_volume(vol, s.dense().scene);
  const LoadedScene v = load({vol.string()}, Storage::Auto);
  EXPECT_EQ(v.storage(), Storage::Dense);
  expect_same_scene(v, s, false);  // .vol stores ids, not names
  const LoadedScene vp = load({vol.string()}, Storage::Packed);
  EXPECT_EQ(vp.storage(), Storage::Packed);
  expect_same_scene(vp, s, false);
  try {
    ExactReference r(v, ReferenceKind::Mesh);
    FAIL() << "a volume has no mesh reference";
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("scene.vol"), std::string::npos) << e.what();
  }
  // A volume cannot be combined with other sources.
  EXPECT_THROW(load({vol.string(), "paper:two-spheres"}, Storage::Auto), InvalidInput);
}

TEST(SceneLoad, MemoryEstimateIsCheckedBeforeAllocating) {
  LoadOptions o;
  o.resolution = 4096;
  o.memory_limit = std::size_t{64} << 20;
  try {
    load_scene(std::vector<std::string>{"paper:two-spheres"}, o);
    FAIL() << "expected a refusal";
  } catch (const InvalidInput& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("--res"), std::string::npos) << m;
    EXPECT_NE(m.find("GiB"), std::string::npos) << m;
  }
  const GridSpec g = fit_grid(Eigen::AlignedBox3d(Vec3::Zero(), Vec3::Ones()), {.resolution = 400});
  EXPECT_GT(estimate_memory(g, Storage::Dense), 3 * g.size());
  EXPECT_LT(estimate_memory(g, Storage::Packed), g.size());
}

TEST(SceneLoad, MeshPolicyRefusesAndAllowsWithNotes) {
  if (!fs::exists(kMeshes)) GTEST_SKIP() << "no shared meshes";
  const std::string open = (kMeshes / "bad_open_cube_no_bottom.obj").string();
  try {
    load({open}, Storage::Auto, 16);
    FAIL() << "open mesh accepted";
  } catch (const InvalidInput& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("bad_open_cube_no_bottom.obj"), std::string::npos) << m;
    EXPECT_NE(m.find("allow-open"), std::string::npos) << m;
  }
  LoadOptions o;
  o.resolution = 16;
  o.mesh.allow_open = true;
  const LoadedScene s = load_scene(std::vector<std::string>{open}, o);
  ASSERT_FALSE(s.notes().empty());
  EXPECT_NE(s.notes()[0].find("allow-open"), std::string::npos) << s.notes()[0];
  const std::string loop = (kMeshes / "bad_self_intersecting_loop.obj").string();
  EXPECT_THROW(load({loop}, Storage::Auto, 16), InvalidInput);
  // In-memory solids go through the same policy.
  std::vector<SceneInput> in{{"cube", read_mesh(kMeshes / "cube.obj")}};
  const LoadedScene c = load_scene(in, {.resolution = 12});
  EXPECT_EQ(c.objects().size(), 1u);
  EXPECT_EQ(c.description(), "cube");
  EXPECT_EQ(c.storage(), Storage::Packed);
  EXPECT_THROW(load_scene(std::vector<SceneInput>{}, {}), InvalidInput);
  EXPECT_THROW(load({"paper:nothing"}, Storage::Auto), Error);
}

TEST(SceneLoad, VoxelScenesInMemory) {
  const LoadedScene d = load({"paper:two-cuboids"}, Storage::Dense, 24);
  for (Storage st : {Storage::Auto, Storage::Packed}) {
    LoadOptions o;
    o.storage = st;
    const LoadedScene v = load_scene(d.dense().scene, d.geometry(), o);
    EXPECT_EQ(v.storage(), st == Storage::Auto ? Storage::Dense : Storage::Packed);
    expect_same_scene(v, d);
    const NormalSpec tn = NormalSpec::parse("true");
    EXPECT_EQ(v.normals(tn), d.normals(tn));
  }
  EXPECT_THROW(load_scene(Scene{}, SceneGeometry{}), InvalidInput);
}
