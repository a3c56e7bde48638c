// SPDX-License-Identifier: GPL-3.0-or-later
// Experiment configs: every kind of schema error names the file, line and key; sweeps expand
// to the cartesian product, zipped axes pair element-wise; cell keys are stable.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <set>
#include <string>

#include "config.hpp"

namespace vox::harness {
namespace {

namespace fs = std::filesystem;

Config parse(const std::string& text) {
  return parse_config(text, "t.yaml", fs::temp_directory_path());
}

/// The message of the InvalidInput that parsing `text` throws ("" if none).
std::string error_of(const std::string& text) {
  try {
    parse(text);
  } catch (const InvalidInput& e) {
    return e.what();
  }
  return "";
}

#define EXPECT_ERROR(text, prefix, words)                 \
  do {                                                    \
    const std::string msg = error_of(text);               \
    EXPECT_EQ(msg.rfind(prefix, 0), 0u) << msg;           \
    EXPECT_NE(msg.find(words), std::string::npos) << msg; \
  } while (0)

const char* kBase = "scene: paper:two-spheres\n";

TEST(ConfigSchema, UnknownKeyGivesKeyAndLine) {
  EXPECT_ERROR(std::string(kBase) + "grid:\n  resolutoin: 32\n",
               "t.yaml:3: grid.resolutoin: ", "unknown key");
  EXPECT_ERROR(std::string(kBase) + "camras: []\n", "t.yaml:2: camras: ", "unknown key");
  EXPECT_ERROR(std::string(kBase) + "cameras:\n  - {ortho: [0, 0, -1], fob: 3}\n",
               "t.yaml:3: cameras[0].fob: ", "unknown key");
}

TEST(ConfigSchema, WrongTypeGivesKeyAndLine) {
  EXPECT_ERROR(std::string(kBase) + "grid:\n  resolution: abc\n",
               "t.yaml:3: grid.resolution: ", "expected an integer");
  EXPECT_ERROR(std::string(kBase) + "grid:\n  resolution: {a: 1}\n",
               "t.yaml:3: grid.resolution: ", "expected an integer");
  EXPECT_ERROR(std::string(kBase) + "cameras:\n  - ortho: [0, 0]\n",
               "t.yaml:3: cameras[0].ortho: ", "3 numbers");
  EXPECT_ERROR(std::string(kBase) + "cameras:\n  - {ortho: [0, 0, -1]}\nimages:\n  cells: maybe\n",
               "t.yaml:5: images.cells: ", "true or false");
  EXPECT_ERROR(std::string(kBase) + "grid: 5\n", "t.yaml:2: grid: ", "expected a mapping");
}

TEST(ConfigSchema, ImpossibleValueGivesKeyAndLine) {
  EXPECT_ERROR(std::string(kBase) + "grid:\n  resolution: 0\n",
               "t.yaml:3: grid.resolution: ", "must be in 1..32768");
  EXPECT_ERROR(std::string(kBase) + "grid:\n  resolution: [32, -4]\n",
               "t.yaml:3: grid.resolution[1]: ", "must be in");
  EXPECT_ERROR(std::string(kBase) + "surface: {border: 18}\n",
               "t.yaml:2: surface.border: ", "6 or 26");
  EXPECT_ERROR(std::string(kBase) + "grid: {voxel_size: 0}\n",
               "t.yaml:2: grid.voxel_size: ", "> 0");
  EXPECT_ERROR(std::string(kBase) + "cameras:\n  - {ortho: [0, 0, 0]}\n",
               "t.yaml:3: cameras[0]: ", "");
  EXPECT_ERROR(std::string(kBase) + "cameras:\n  - {persp: [0, 0, 3], fov: 190}\n",
               "t.yaml:3: cameras[0].fov: ", "(0, 180)");
  EXPECT_ERROR(
      std::string(kBase) + "cameras: [{ortho: [0, 0, -1]}]\ncriteria: [halfspace, bogus]\n",
      "t.yaml:3: criteria[1]: ", "bogus");
  EXPECT_ERROR(std::string(kBase) + "cameras: [{ortho: [0, 0, -1]}]\nrays: 7\n",
               "t.yaml:3: rays: ", "7");
  EXPECT_ERROR(std::string(kBase) + "normals: [tw, \"tw:r=x\"]\n", "t.yaml:2: normals[1]: ", "");
  EXPECT_ERROR(std::string(kBase) + "voxelizer: {method: magic}\n",
               "t.yaml:2: voxelizer.method: ", "stabbing");
  EXPECT_ERROR("scene: paper:three-spheres\n", "t.yaml:1: scene: ", "unknown built-in scene");
  EXPECT_ERROR(std::string(kBase) + "criteria: strict\n", "t.yaml:2: criteria: ", "needs cameras");
  EXPECT_ERROR(std::string(kBase) + "grid: {resolution: [32, 32]}\n",
               "t.yaml:2: grid.resolution: ", "duplicate");
}

TEST(ConfigSchema, MissingFileGivesKeyAndLine) {
  EXPECT_ERROR("scene:\n  solids:\n    - mesh: no/such/mesh.obj\n",
               "t.yaml:3: scene.solids[0].mesh: ", "file not found");
  EXPECT_ERROR("scene: no_such_volume.vol\n", "t.yaml:1: scene: ", "file not found");
  EXPECT_ERROR("name: x\n", "t.yaml:1: scene: ", "missing");
}

TEST(ConfigSchema, MissingOptionalMeshIsSkippedWithANote) {
  const Config c = parse(
      "scene:\n"
      "  - {name: ball, solids: [{ball: {radius: 1}}]}\n"
      "  - {name: gone, solids: [{mesh: no/such.obj, optional: true}]}\n");
  ASSERT_EQ(c.scenes.size(), 1u);
  EXPECT_EQ(c.scenes[0].name, "ball");
  ASSERT_EQ(c.notes.size(), 2u);
  EXPECT_NE(c.notes[0].find("no/such.obj"), std::string::npos);
}

TEST(ConfigSchema, DuplicateKeyGivesKeyAndBothLines) {
  EXPECT_ERROR(std::string(kBase) + "grid:\n  resolution: 32\n  resolution: 64\n",
               "t.yaml:4: grid.resolution: ", "duplicate key (first at line 3)");
  EXPECT_ERROR(std::string(kBase) + "scene: paper:two-cuboids\n",
               "t.yaml:2: scene: ", "duplicate key (first at line 1)");
  EXPECT_ERROR(std::string(kBase) +
                   "cameras:\n  - {ortho: [0, 0, -1]}\n  - {persp: [0, 0, 3], "
                   "fov: 30, fov: 40}\n",
               "t.yaml:4: cameras[1].fov: ", "duplicate key");
}

TEST(ConfigSchema, YamlSyntaxErrorGivesLine) {
  EXPECT_ERROR(std::string(kBase) + "grid: {resolution: [32, 64\n", "t.yaml:", "yaml");
}

TEST(ConfigSchema, ZipOfUnequalListsIsAnError) {
  EXPECT_ERROR(std::string(kBase) +
                   "cameras: [{ortho: [0, 0, -1]}]\ncriteria: [halfspace, strict, tangent]\n"
                   "rays: [26, 6]\nzip:\n  - [criteria, rays]\n",
               "t.yaml:6: zip[0]: ", "differ in length");
  EXPECT_ERROR(std::string(kBase) + "zip:\n  - [normals, bogus]\n",
               "t.yaml:3: zip[0]: ", "not a sweep axis");
}

TEST(ConfigSchema, RayPairs) {
  const std::string cams = std::string(kBase) + "cameras: [{ortho: [0, 0, -1]}]\n";
  EXPECT_FALSE(parse(cams + "rays: [26, 6]\n").ray_pairs.enabled);
  const Config on = parse(cams + "rays: [26, 6]\nray_pairs: true\n");
  EXPECT_TRUE(on.ray_pairs.enabled);
  EXPECT_EQ(on.ray_pairs.first, "26");
  EXPECT_EQ(on.ray_pairs.second, "6");
  EXPECT_EQ(on.ray_pairs.panel, "ray_pairs");
  const Config m =
      parse(cams + "rays: [6s, 26]\nray_pairs: {rays: [6s, 26], panel: p7, magnify: 2}\n");
  EXPECT_EQ(m.ray_pairs.first, "6s");
  EXPECT_EQ(m.ray_pairs.second, "26");
  EXPECT_EQ(m.ray_pairs.panel, "p7");
  EXPECT_EQ(m.ray_pairs.magnify, 2);
  EXPECT_FALSE(parse(cams + "ray_pairs: false\n").ray_pairs.enabled);
  EXPECT_ERROR(cams + "rays: 26\nray_pairs: true\n",
               "t.yaml:4: ray_pairs: ", "'6' is not a value of the rays axis");
  EXPECT_ERROR(cams + "rays: [26, 6]\nray_pairs: {rays: [26]}\n",
               "t.yaml:4: ray_pairs.rays: ", "list of 2");
  EXPECT_ERROR(cams + "rays: [26, 6]\nray_pairs: {rays: [26, 26]}\n",
               "t.yaml:4: ray_pairs.rays: ", "the same");
  EXPECT_ERROR(cams + "rays: [26, 6]\nray_pairs: {rays: [26, 7]}\n",
               "t.yaml:4: ray_pairs.rays[1]: ", "7");
  EXPECT_ERROR(cams + "rays: [26, 6]\nray_pairs: {panel: a/b}\n",
               "t.yaml:4: ray_pairs.panel: ", "letters");
  EXPECT_ERROR(cams + "rays: [26, 6]\nray_pairs: {bogus: 1}\n",
               "t.yaml:4: ray_pairs.bogus: ", "unknown key");
  EXPECT_ERROR(cams + "rays: [26, 6]\nray_pairs: maybe\n",
               "t.yaml:4: ray_pairs: ", "true or false");
  EXPECT_ERROR(std::string(kBase) + "ray_pairs: true\n", "t.yaml:", "needs cameras");
  EXPECT_ERROR(cams + "criteria: [halfspace, strict]\nrays: [26, 6]\nzip: [[criteria, rays]]\n" +
                   "ray_pairs: true\n",
               "t.yaml:6: ray_pairs: ", "not zipped");
}

TEST(ConfigSchema, PrimitivesAndTransformsParse) {
  const Config c = parse(
      "scene:\n"
      "  name: mix\n"
      "  solids:\n"
      "    - {ball: {centre: [0, 0, 0], radius: 1}}\n"
      "    - {box: {half: [1, 2, 3]}, rotate: {axis: [0, 0, 1], angle: 90}, translate: [5, 0, 0]}\n"
      "    - {ellipsoid: {radii: [1, 2, 3]}, translate: [0, 9, 0]}\n"
      "    - {torus: {major: 2, minor: 0.5, centre: [0, 0, 9]}}\n"
      "    - {cylinder: {radius: 1, half_height: 2, centre: [9, 9, 9]}, rotate: {random: 3}}\n");
  ASSERT_EQ(c.scenes.size(), 1u);
  ASSERT_EQ(c.scenes[0].solids.size(), 5u);
  EXPECT_EQ(c.scenes[0].solids[1].kind, SolidSpec::Kind::Box);
  EXPECT_NEAR(c.scenes[0].solids[1].rotation(1, 0), 1.0, 1e-12);
  EXPECT_EQ(c.scenes[0].solids[1].translate, Vec3(5, 0, 0));
  EXPECT_ERROR("scene:\n  solids:\n    - {torus: {major: 1, minor: 2}}\n",
               "t.yaml:3: scene.solids[0].torus.minor: ", "smaller than major");
  EXPECT_ERROR("scene:\n  solids:\n    - {ball: {radius: 1}, scale: 2}\n",
               "t.yaml:3: scene.solids[0].scale: ", "only meshes");
  EXPECT_ERROR("scene:\n  solids:\n    - {ball: {size: 1}}\n",
               "t.yaml:3: scene.solids[0].ball.size: ", "unknown key");
}

TEST(Sweep, CartesianProductCount) {
  const Config c = parse(
      "scene:\n"
      "  - paper:two-spheres\n"
      "  - paper:two-cuboids\n"
      "grid: {resolution: [16, 24, 32]}\n"
      "cameras: [{ortho: [0, 0, -1]}, {persp: [0.5, 0.5, 3]}]\n"
      "criteria: [halfspace, strict, tangent]\n"
      "rays: [26, 6]\n");
  const auto cells = expand(c);
  EXPECT_EQ(cells.size(), 2u * 3 * 2 * 3 * 2);
  // Last axis fastest; every combination once; keys distinct.
  EXPECT_EQ(cells[0].get("rays"), "26");
  EXPECT_EQ(cells[1].get("rays"), "6");
  EXPECT_EQ(cells[2].get("criterion"), "strict");
  std::set<std::string> keys, combos;
  for (const auto& cell : cells) {
    keys.insert(cell.key);
    std::string k;
    for (const auto& [a, v] : cell.params) k += a + "=" + v + ";";
    combos.insert(k);
  }
  EXPECT_EQ(keys.size(), cells.size());
  EXPECT_EQ(combos.size(), cells.size());
}

TEST(Sweep, ZipPairsListsElementWise) {
  const Config c = parse(std::string(kBase) +
                         "cameras: [{ortho: [0, 0, -1]}, {ortho: [0, 1, -1]}]\n"
                         "criteria: [halfspace, strict, tangent]\n"
                         "rays: [26, 6, mixed]\n"
                         "zip: [[criteria, rays]]\n");
  const auto cells = expand(c);
  ASSERT_EQ(cells.size(), 2u * 3);
  for (const auto& cell : cells) {
    const std::string& cr = cell.get("criterion");
    const std::string& r = cell.get("rays");
    EXPECT_TRUE((cr == "halfspace" && r == "26") || (cr == "strict" && r == "6") ||
                (cr == "tangent" && r == "mixed"))
        << cr << " " << r;
  }
  // Three zipped axes of two values each with a free axis of 3: 2 × 3.
  const Config d = parse(std::string(kBase) +
                         "grid: {resolution: [16, 32]}\n"
                         "normals: [zh, \"tw:r=2\"]\n"
                         "cameras: [{ortho: [0, 0, -1]}, {ortho: [0, 1, -1]}]\n"
                         "criteria: [halfspace, strict, tangent]\n"
                         "zip: [[grid.resolution, normals, cameras]]\n");
  EXPECT_EQ(expand(d).size(), 2u * 3);
}

TEST(Sweep, RandomCamerasAreDeterministic) {
  auto cams = [&](int seed) {
    return parse(std::string(kBase) + "cameras:\n  - random: {count: 5, seed: " +
                 std::to_string(seed) + "}\n  - {random: {count: 2, kind: persp, distance: 4}}\n")
        .cameras;
  };
  const auto a = cams(3), b = cams(3), c = cams(4);
  ASSERT_EQ(a.size(), 7u);
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].label, b[i].label);
    EXPECT_NEAR(a[i].vec.norm(), 1.0, 1e-12);
  }
  EXPECT_NE(a[0].label, c[0].label);
  EXPECT_TRUE(a[5].perspective);
  EXPECT_EQ(a[5].distance, 4.0);
}

TEST(Sweep, CellKeysDependOnlyOnParameters) {
  const auto a = expand(parse(std::string(kBase) + "normals: [zh, true]\n"));
  const auto b =
      expand(parse(std::string("# another comment\n") + kBase + "normals: [true, zh]\n"));
  ASSERT_EQ(a.size(), 2u);
  ASSERT_EQ(b.size(), 2u);
  EXPECT_EQ(a[0].key, b[1].key);
  EXPECT_EQ(a[1].key, b[0].key);
  EXPECT_EQ(a[0].get("normals"), "zh");  // canonical names
  EXPECT_EQ(a[0].key.size(), 16u);
}

TEST(Sweep, DefaultsForAPaperScene) {
  const Config c = parse(std::string(kBase) + "cameras: [{ortho: [0, 0, -1]}]\n");
  const auto cells = expand(c);
  ASSERT_EQ(cells.size(), 1u);
  EXPECT_EQ(cells[0].get("resolution"), "75");
  EXPECT_EQ(cells[0].get("criterion"), "halfspace");
  EXPECT_EQ(cells[0].get("rays"), "26");
  EXPECT_EQ(cells[0].get("reference"), "mesh");
  EXPECT_EQ(cells[0].get("normals"), "true");
  EXPECT_EQ(cells[0].get("border"), "6");
}

TEST(CanonicalConfigs, EveryEmbeddedConfigParses) {
  const auto names = embedded_config_names();
  for (const char* n : {"paper-fig6", "paper-fig7", "normals", "scaling"})
    EXPECT_NE(std::find(names.begin(), names.end(), n), names.end()) << n;
  for (const auto& n : names) {
    const Config c = load_config(n);
    EXPECT_EQ(c.name, n);
    EXPECT_FALSE(expand(c).empty()) << n;
  }
  EXPECT_EQ(expand(load_config("paper-fig6")).size(), 2u * 2 * 3);
  EXPECT_EQ(expand(load_config("paper-fig7")).size(), 3u * 2 * 2);  // cameras, rays, references
  const std::string text = embedded_config("paper-fig6");
  std::ifstream in(std::string(VOX_SOURCE_DIR) + "/experiments/configs/paper-fig6.yaml");
  const std::string file((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(text, file) << "the embedded copy is stale: re-run cmake";
}

TEST(CanonicalConfigs, UnknownNameListsTheKnownOnes) {
  try {
    load_config("no-such-experiment");
    FAIL();
  } catch (const IoError& e) {
    EXPECT_NE(std::string(e.what()).find("paper-fig6"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace vox::harness
