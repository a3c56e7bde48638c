// SPDX-License-Identifier: GPL-3.0-or-later
// check_object on packed scenes (bit boxes + 2-bit labels) against the dense check_object on
// classify(to_scene(packed)): every field of every check, on random scenes (blobs, objects
// touching each other and the grid border, hollow shells with cavities, thin plates, tunnels,
// noise) with rows around one and two 64-bit words, both borders, 1 and 2 threads, and on
// shared meshes voxelized with voxelize_scene<PackedScene>. The dense form is itself checked
// against brute-force oracles in checks_test.cpp.
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <array>
#include <cmath>
#include <filesystem>
#include <map>
#include <random>
#include <string>
#include <vector>

#include "support/shared_meshes.hpp"
#include "support/surface_oracles.hpp"
#include "vox/core/error.hpp"
#include "vox/mesh/mesh.hpp"
#include "vox/surface/surface.hpp"
#include "vox/voxelize/voxelize.hpp"

namespace vox {
namespace {

/// Failures seen over all comparisons, per check name (to show the comparisons are not
/// vacuous: every check fails somewhere).
std::map<std::string, std::size_t>& failures_seen() {
  static std::map<std::string, std::size_t> seen;
  return seen;
}

::testing::AssertionResult same_results(const std::vector<CheckResult>& got,
                                        const std::vector<CheckResult>& want) {
  if (got.size() != want.size())
    return ::testing::AssertionFailure() << got.size() << " results, want " << want.size();
  for (std::size_t n = 0; n < want.size(); ++n) {
    const CheckResult &g = got[n], &w = want[n];
    auto fail = [&](const char* field) {
      return ::testing::AssertionFailure()
             << "check " << n << " (" << w.name << "): " << field << " differs; got detail '"
             << g.detail << "', want '" << w.detail << "'";
    };
    if (g.name != w.name) return fail("name");
    if (g.pass != w.pass) return fail("pass");
    if (g.tested != w.tested) return fail("tested");
    if (g.failed != w.failed) return fail("failed");
    if (g.fraction != w.fraction) return fail("fraction");
    if (g.examples != w.examples) return fail("examples");
    if (g.histogram != w.histogram) return fail("histogram");
    if (g.detail != w.detail) return fail("detail");
  }
  return ::testing::AssertionSuccess();
}

/// Packed (default and reference, 1 and 2 threads) vs dense (default and reference) for every
/// object of `scene` with voxels, border `b`, max_examples `max_ex`.
void expect_packed_equals_dense(const PackedScene& packed, Border b, int max_ex,
                                const std::string& what) {
  const ClassifiedScene dense = classify(to_scene(packed), b);
  const LabelGrid2 labels = classify_packed(packed, b);
  for (const PackedObject& o : packed.objects) {
    if (o.info.voxels == 0) continue;
    SCOPED_TRACE(what + " border " + std::to_string(static_cast<int>(b)) + " object " +
                 std::to_string(o.info.id) + " max_examples " + std::to_string(max_ex));
    const auto want = check_object(dense, o.info.id, {.max_examples = max_ex});
    for (const CheckResult& r : want) failures_seen()[r.name] += r.failed;
    for (int threads : {1, 2}) {
      const tbb::global_control limit(tbb::global_control::max_allowed_parallelism,
                                      static_cast<std::size_t>(threads));
      EXPECT_TRUE(
          same_results(check_object(packed, labels, o.info.id, {.max_examples = max_ex}), want))
          << "threads " << threads;
    }
  }
}

void expect_packed_equals_dense(const Scene& scene, const std::string& what,
                                std::initializer_list<int> max_examples = {5}) {
  const PackedScene packed = to_packed(scene);
  for (Border b : {Border::Six, Border::TwentySix})
    for (int m : max_examples) expect_packed_equals_dense(packed, b, m, what);
}

/// Random blobs of several objects touching each other and the grid boundary, plus noise.
Scene blobs(std::array<int, 3> dims, unsigned seed, int objects, double noise) {
  std::mt19937 g(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  struct Blob {
    Vec3 c;
    double r;
  };
  std::vector<Blob> bl;
  const double scale = std::min({dims[0], dims[1], dims[2]});
  for (int n = 0; n < objects; ++n)
    bl.push_back(
        {Vec3(u(g) * dims[0], u(g) * dims[1], u(g) * dims[2]), (0.3 + 0.5 * u(g)) * scale});
  std::bernoulli_distribution flip(noise);
  return test::make_scene(dims, [&](Coord p) {
    int best = -1;
    double bd = 1e300;
    for (int n = 0; n < objects; ++n) {
      const double d = (p.vec() - bl[n].c).norm() / bl[n].r;
      if (d < 1.0 && d < bd) {
        bd = d;
        best = n;
      }
    }
    ObjectId id = best < 0 ? 0 : static_cast<ObjectId>(best + 1);
    if (flip(g)) id = id ? 0 : static_cast<ObjectId>(1 + (p.i + p.j + p.k) % objects);
    return id;
  });
}

TEST(PackedChecks, EqualDenseOnRandomBlobs) {
  unsigned seed = 1000;
  for (const auto& dims : {std::array<int, 3>{23, 17, 19}, std::array<int, 3>{40, 12, 11},
                           std::array<int, 3>{1, 5, 7}, std::array<int, 3>{33, 33, 33}})
    for (int objects : {1, 3})
      for (double noise : {0.0, 0.03}) {
        ++seed;
        expect_packed_equals_dense(blobs(dims, seed, objects, noise),
                                   "blobs seed " + std::to_string(seed), {0, 1, 5, 100000});
      }
}

TEST(PackedChecks, EqualDenseOnRowsOfOneToThreeWordsTouchingTheGridBorder) {
  // Boxes whose rows (bounding box grown by one) are just under, at and over one and two words;
  // the blobs reach the grid's faces, so the grown box sticks out of the grid.
  unsigned seed = 2000;
  for (int w : {61, 62, 63, 64, 65, 66, 126, 127, 128, 130})
    for (int objects : {1, 2})
      expect_packed_equals_dense(blobs({w, 9, 7}, ++seed, objects, 0.05),
                                 "width " + std::to_string(w), {3, 100000});
}

TEST(PackedChecks, EqualDenseOnObjectsTouchingEachOther) {
  // Voronoi cells of a ball: every voxel of the ball belongs to the nearest of a few centres,
  // so the objects share faces everywhere (each one's voxels next to another are its surface).
  for (unsigned seed = 1; seed <= 6; ++seed) {
    std::mt19937 g(seed);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    const int n = 26 + static_cast<int>(seed) * 7;
    std::vector<Vec3> centres;
    for (int c = 0; c < 2 + static_cast<int>(seed % 4); ++c)
      centres.push_back(Vec3(u(g) * n, u(g) * n, u(g) * n));
    const Vec3 mid(n / 2.0, n / 2.0, n / 2.0);
    const Scene scene = test::make_scene({n, n, n}, [&](Coord p) {
      if ((p.vec() - mid).norm() > 0.55 * n) return ObjectId(0);
      int best = 0;
      for (int c = 1; c < static_cast<int>(centres.size()); ++c)
        if ((p.vec() - centres[c]).norm() < (p.vec() - centres[best]).norm()) best = c;
      return static_cast<ObjectId>(best + 1);
    });
    expect_packed_equals_dense(scene, "cells seed " + std::to_string(seed), {4, 100000});
  }
}

TEST(PackedChecks, EqualDenseOnHollowShellsWithCavities) {
  // Nested shells separated by empty layers (several S-components, a long component graph),
  // random spherical cavities and, for odd seeds, noise.
  for (unsigned seed = 1; seed <= 8; ++seed) {
    std::mt19937 g(seed);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    const int n = 30 + static_cast<int>(seed) * 5;
    const Vec3 c(n / 2.0 - 0.5 + u(g), n / 2.0 - 0.7 + u(g), n / 2.0 - 0.3 + u(g));
    std::vector<double> radii;
    for (double r = n / 2.0 - 1.5; r > 1.0; r -= 2.5 + 2.5 * u(g)) radii.push_back(r);
    std::vector<std::pair<Vec3, double>> holes;
    for (int h = 0; h < static_cast<int>(seed % 4); ++h)
      holes.push_back(
          {Vec3(4 + (n - 8) * u(g), 4 + (n - 8) * u(g), 4 + (n - 8) * u(g)), 0.8 + 2.0 * u(g)});
    std::bernoulli_distribution flip(seed % 2 ? 0.004 : 0.0);
    const Scene scene = test::make_scene({n, n, n}, [&](Coord p) {
      const double d = (p.vec() - c).norm();
      int layer = 0;
      while (layer < static_cast<int>(radii.size()) && d <= radii[layer]) ++layer;
      bool in = layer % 2 == 1;
      for (auto& [hc, hr] : holes) in = in && (p.vec() - hc).norm() > hr;
      if (flip(g)) in = !in;
      return ObjectId(in ? 1 : 0);
    });
    expect_packed_equals_dense(scene, "shells seed " + std::to_string(seed), {5, 100000});
  }
}

TEST(PackedChecks, EqualDenseOnThinPlates) {
  // Tilted plates of thickness t ∈ {0.5, 0.9, 1.5} (one voxel thick: tunnels, mr failures)
  // with round holes, some reaching the grid border; two plates crossing for odd seeds.
  for (unsigned seed = 1; seed <= 9; ++seed) {
    std::mt19937 g(seed);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    const int nx = 50 + 7 * static_cast<int>(seed), ny = 37, nz = 29;
    const double t = seed % 3 == 0 ? 0.5 : (seed % 3 == 1 ? 0.9 : 1.5);
    Vec3 nrm[2] = {Vec3(0.3 * u(g), 0.4 * u(g), 1.0).normalized(),
                   Vec3(1.0, 0.3 * u(g), 0.4 * u(g)).normalized()};
    const Vec3 c(nx / 2.0 + 3 * u(g), ny / 2.0 + 3 * u(g), nz / 2.0 + 3 * u(g));
    std::vector<std::pair<Vec3, double>> holes;
    for (int h = 0; h < 4; ++h)
      holes.push_back({Vec3(nx / 2.0 + nx / 2.5 * u(g), ny / 2.0 + ny / 2.5 * u(g), nz / 2.0),
                       2.0 + 1.5 * u(g)});
    const int plates = seed % 2 ? 2 : 1;
    const Scene scene = test::make_scene({nx, ny, nz}, [&](Coord p) {
      for (int q = 0; q < plates; ++q) {
        if (std::abs((p.vec() - c).dot(nrm[q])) > t) continue;
        bool hole = false;
        for (auto& [hc, hr] : holes)
          hole = hole || Vec3(p.vec().x() - hc.x(), p.vec().y() - hc.y(), 0).norm() < hr;
        if (!hole) return static_cast<ObjectId>(q + 1);
      }
      return ObjectId(0);
    });
    expect_packed_equals_dense(scene, "plates seed " + std::to_string(seed), {5, 100000});
  }
}

TEST(PackedChecks, EqualDenseOnTunnelsAndNoise) {
  // Dense random noise (many components, every kind of local configuration, 26-tunnels
  // through O and I), thin tori, and a checkerboard of diagonal bridges.
  for (unsigned seed = 1; seed <= 6; ++seed) {
    std::mt19937 g(seed);
    std::bernoulli_distribution bit(0.25 + 0.08 * seed);
    const Scene noise = test::make_scene({20 + 9 * static_cast<int>(seed), 13, 11},
                                         [&](Coord) { return ObjectId(bit(g) ? 1 : 0); });
    expect_packed_equals_dense(noise, "noise seed " + std::to_string(seed), {5, 100000});
  }
  for (double r : {0.6, 0.9, 1.3}) {
    const Scene torus = test::make_scene({40, 40, 12}, [&](Coord p) {
      const double x = p.i - 19.3, y = p.j - 19.6, z = p.k - 5.4;
      const double d = std::hypot(std::hypot(x, y) - 13.0, z);
      return ObjectId(d <= r ? 1 : 0);
    });
    expect_packed_equals_dense(torus, "torus r " + std::to_string(r), {5, 100000});
  }
  const Scene bridges = test::make_scene({70, 20, 6}, [](Coord p) {
    if (p.k == 2) return ObjectId((p.i + p.j) % 2 ? 1 : 0);
    if (p.k == 3) return ObjectId((p.i + p.j) % 2 ? 0 : (p.i % 4 == 0 ? 1 : 0));
    return ObjectId(p.k < 2 && p.i % 5 == 0 ? 1 : 0);
  });
  expect_packed_equals_dense(bridges, "bridges", {5, 100000});
}

TEST(PackedChecks, BoxLargerThanTheObjectAndObjectsInAnyOrder) {
  // A BoxBits larger than the object's bounding box (allowed by PackedScene): the checks work
  // on the tight box. Objects listed out of id order.
  const Scene scene = blobs({45, 30, 20}, 77, 2, 0.02);
  PackedScene packed = to_packed(scene);
  std::swap(packed.objects[0], packed.objects[1]);
  for (PackedObject& o : packed.objects) {
    BoxBits big(o.bits.lo() - Coord{1, 0, 2},
                {o.bits.dims()[0] + 71, o.bits.dims()[1] + 1, o.bits.dims()[2] + 2});
    for (int k = 0; k < o.bits.dims()[2]; ++k)
      for (int j = 0; j < o.bits.dims()[1]; ++j)
        for (int i = 0; i < o.bits.dims()[0]; ++i)
          if (o.bits.test_local(i, j, k)) big.set(o.bits.lo() + Coord{i, j, k});
    o.bits = std::move(big);
  }
  // The enlarged boxes stick out of the grid; only the objects' voxels must lie inside.
  const ClassifiedScene dense = classify(scene, Border::Six);
  const LabelGrid2 labels = classify_packed(to_packed(scene), Border::Six);
  for (const ObjectInfo& o : scene.objects) {
    const auto want = check_object(dense, o.id, {.max_examples = 50});
    EXPECT_TRUE(same_results(check_object(packed, labels, o.id, {.max_examples = 50}), want));
    EXPECT_TRUE(same_results(
        check_object(packed, labels, o.id, {.max_examples = 50, .reference = true}), want));
  }
}

TEST(PackedChecks, ReferenceOptionEqualsDenseReference) {
  unsigned seed = 3000;
  for (const auto& dims : {std::array<int, 3>{21, 18, 16}, std::array<int, 3>{66, 12, 11}}) {
    const Scene scene = blobs(dims, ++seed, 2, 0.03);
    const PackedScene packed = to_packed(scene);
    for (Border b : {Border::Six, Border::TwentySix}) {
      const ClassifiedScene dense = classify(scene, b);
      const LabelGrid2 labels = classify_packed(packed, b);
      for (const ObjectInfo& o : scene.objects) {
        if (!o.voxels) continue;
        const auto want = check_object(dense, o.id, {.max_examples = 6, .reference = true});
        EXPECT_TRUE(same_results(
            check_object(packed, labels, o.id, {.max_examples = 6, .reference = true}), want));
        EXPECT_TRUE(same_results(check_object(packed, labels, o.id, {.max_examples = 6}), want));
      }
    }
  }
}

TEST(PackedChecks, ThrowsLikeTheDenseForm) {
  const Scene scene = test::make_scene(
      {8, 6, 5}, [](Coord p) { return ObjectId(p.i < 4 ? 1 : (p.i > 5 ? 2 : 0)); });
  const PackedScene packed = to_packed(scene);
  const LabelGrid2 labels = classify_packed(packed);
  EXPECT_THROW(check_object(packed, labels, 0), InvalidInput);
  EXPECT_THROW(check_object(packed, labels, 7), InvalidInput);
  EXPECT_THROW(check_object(packed, LabelGrid2(GridSpec{{8, 6, 4}, Vec3::Zero(), 1.0}), 1),
               InvalidInput);
  // Unclassified: the object's voxels are labelled empty; the message names the first one.
  try {
    check_object(packed, LabelGrid2(packed.spec), 1);
    ADD_FAILURE() << "no exception";
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("(0,0,0)"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("labelled empty"), std::string::npos) << e.what();
  }
  // An object box outside the grid.
  PackedScene out = packed;
  out.objects[0].bits = BoxBits({6, 0, 0}, {4, 1, 1});
  out.objects[0].bits.set({9, 0, 0});
  EXPECT_THROW(check_object(out, labels, 1), InvalidInput);
  // An object without voxels.
  PackedScene none = packed;
  none.objects[0].bits = BoxBits({0, 0, 0}, {2, 2, 2});
  EXPECT_THROW(check_object(none, labels, 1), InvalidInput);
}

TEST(PackedChecks, EqualDenseOnSharedMeshes) {
  if (!test::have_shared_meshes())
    GTEST_SKIP() << "shared meshes not found at " << VOX_SHARED_MESHES;
  const std::filesystem::path dir = VOX_SHARED_MESHES;
  struct Case {
    const char* file;
    int res;
  };
  for (const Case& c : {Case{"bunny.obj", 72}, Case{"torus.obj", 64}, Case{"thin_tube.stl", 80},
                        Case{"plate_holes.stl", 96}, Case{"spot.obj", 50},
                        Case{"armadillo.obj", 60}, Case{"thin_tray_plate.stl", 70}}) {
    const std::filesystem::path p = dir / c.file;
    if (!std::filesystem::exists(p)) continue;
    const std::vector<SceneInput> in{{c.file, read_mesh(p)}};
    const GridSpec spec = fit_grid(bounds(in), {.resolution = c.res});
    const PackedScene packed = voxelize_scene<PackedScene>(in, spec).scene;
    for (Border b : {Border::Six, Border::TwentySix})
      expect_packed_equals_dense(packed, b, 8, std::string(c.file));
  }
}

TEST(PackedChecks, ComparisonsAreNotVacuous) {
  // Runs after the comparisons above (same binary, declaration order): every check failed
  // somewhere, so every failure path of the packed code was compared.
  if (failures_seen().empty()) GTEST_SKIP() << "run with the other PackedChecks tests";
  for (const char* name :
       {"o6_connected", "s26_touches_inside", "s6_touches_inside", "separating(6)",
        "separating(26)", "mr(26,6)", "mr(6,26)", "mba_class(26,6)", "mba_class(6,26)",
        "simple(26,6)", "simple(6,26)", "well_composed(O)", "well_composed(I)", "tunnels26",
        "separating_components(6)", "separating_components(26)", "i_tunnels26"}) {
    EXPECT_GT(failures_seen()[name], 0u) << name;
    RecordProperty(name, static_cast<int>(failures_seen()[name]));
  }
}

}  // namespace
}  // namespace vox
