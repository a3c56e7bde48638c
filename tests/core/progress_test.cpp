// SPDX-License-Identifier: GPL-3.0-or-later
// Progress of the long stages (vox/core/progress.hpp): a recording sink sees every stage as
// begin, non-decreasing advances ending at the total, end; nothing is reported without a sink;
// the results do not depend on whether a sink listens.

#include <gtest/gtest.h>

#include <tbb/parallel_for.h>

#include <filesystem>
#include <map>
#include <mutex>
#include <set>
#include <string>
#include <vector>

#include "support/files.hpp"
#include "vox/camera/camera.hpp"
#include "vox/core/progress.hpp"
#include "vox/exact/exact.hpp"
#include "vox/io/volume.hpp"
#include "vox/normals/normals.hpp"
#include "vox/scene/load.hpp"
#include "vox/scene/reference.hpp"
#include "vox/visibility/visibility.hpp"

namespace vox {
namespace {

namespace fs = std::filesystem;

struct Event {
  char kind;  // 'b' begin, 'a' advance, 'e' end
  std::string stage;
  std::uint64_t done, total;
};

/// Records every call, in order.
class Recorder : public ProgressSink {
 public:
  void begin(std::string_view stage, std::uint64_t total) override {
    const std::lock_guard lock(m);
    events.push_back({'b', std::string(stage), 0, total});
  }
  void advance(std::string_view stage, std::uint64_t done, std::uint64_t total) override {
    const std::lock_guard lock(m);
    events.push_back({'a', std::string(stage), done, total});
  }
  void end(std::string_view stage) override {
    const std::lock_guard lock(m);
    events.push_back({'e', std::string(stage), 0, 0});
  }
  std::mutex m;
  std::vector<Event> events;
};

/// Installs a sink for the test's scope.
struct Installed {
  explicit Installed(ProgressSink* s) { set_progress_sink(s); }
  ~Installed() { set_progress_sink(nullptr); }
};

/// Every stage well formed (the callers here run stages one after another, nested at most):
/// begin, advances with strictly increasing done ≤ total, the last one at the total (when the
/// total is not 0), end; at most 257 advances per stage. Returns the stages seen.
std::multiset<std::string> check_well_formed(const std::vector<Event>& events) {
  struct Open {
    std::string stage;
    std::uint64_t total, done = 0;
    int advances = 0;
  };
  std::vector<Open> open;
  std::multiset<std::string> seen;
  for (const Event& e : events) {
    if (e.kind == 'b') {
      open.push_back({e.stage, e.total});
      continue;
    }
    EXPECT_FALSE(open.empty()) << e.kind << " " << e.stage << " outside a stage";
    if (open.empty()) continue;
    Open& o = open.back();
    EXPECT_EQ(e.stage, o.stage);
    if (e.kind == 'a') {
      EXPECT_EQ(e.total, o.total) << e.stage;
      EXPECT_GT(e.done, o.done) << e.stage << ": not increasing";
      EXPECT_LE(e.done, o.total) << e.stage;
      o.done = e.done;
      ++o.advances;
    } else {
      EXPECT_EQ(o.done, o.total) << e.stage << ": ended at " << o.done << " of " << o.total;
      EXPECT_LE(o.advances, 257) << e.stage;
      seen.insert(o.stage);
      open.pop_back();
    }
  }
  EXPECT_TRUE(open.empty()) << open.size() << " stages not ended";
  return seen;
}

TEST(Progress, ScopeReportsStepsInOrderUpToTheTotal) {
  Recorder rec;
  const Installed on(&rec);
  {
    ProgressScope scope("work", 100000);
    tbb::parallel_for(0, 100000, [&](int) { scope.advance(); });
  }
  const auto seen = check_well_formed(rec.events);
  EXPECT_EQ(seen, std::multiset<std::string>{"work"});
  // At most one call per 1/256 of the total (390 units) plus the last: 257 advances.
  EXPECT_GE(rec.events.size(), 3u);
  EXPECT_LE(rec.events.size(), 259u);
}

TEST(Progress, CountBeyondTheTotalIsClampedAndReportedOnce) {
  Recorder rec;
  const Installed on(&rec);
  {
    ProgressScope scope("work", 10);
    scope.advance(4);
    scope.advance(20);
    scope.advance(3);
  }
  ASSERT_EQ(rec.events.size(), 4u);
  EXPECT_EQ(rec.events[1].done, 4u);
  EXPECT_EQ(rec.events[2].done, 10u);
  EXPECT_EQ(rec.events[3].kind, 'e');
}

TEST(Progress, EmptyStageIsBeginAndEnd) {
  Recorder rec;
  const Installed on(&rec);
  { ProgressScope scope("nothing", 0); }
  ASSERT_EQ(rec.events.size(), 2u);
  EXPECT_EQ(rec.events[0].kind, 'b');
  EXPECT_EQ(rec.events[1].kind, 'e');
}

TEST(Progress, EndIsReportedWhenAStageThrows) {
  Recorder rec;
  const Installed on(&rec);
  EXPECT_THROW(
      {
        ProgressScope scope("failing", 5);
        scope.advance(2);
        throw InvalidInput("stop");
      },
      InvalidInput);
  ASSERT_EQ(rec.events.size(), 3u);
  EXPECT_EQ(rec.events.back().kind, 'e');
}

/// What the pipeline computes, to compare runs with and without a sink.
struct Outputs {
  std::vector<Coord> points;
  std::vector<Vec3> normals_tw, normals_true;
  std::vector<PointState> states;
  std::vector<std::pair<std::string, std::size_t>> checks;  // name, failed
  std::vector<std::uint8_t> mesh_visible, cube_visible;
  std::vector<float> depth;
  std::string vol_packed, vol_dense, nrrd;
  std::size_t read_voxels = 0;
};

/// voxelize, classify, check, normals (tw, true), visibility, both exact references, a depth
/// image, write_vol (packed and dense), write_volume and read_volume on two spheres at 32^3.
Outputs run_pipeline(Storage storage) {
  const test::TempDir dir;
  LoadOptions o;
  o.resolution = 32;
  o.storage = storage;
  const LoadedScene ls = load_scene(std::vector<std::string>{"paper:two-spheres"}, o);
  Outputs out;
  out.points = ls.points().points;
  for (const ObjectInfo& obj : ls.objects())
    for (const CheckResult& r : ls.check(obj.id)) out.checks.emplace_back(r.name, r.failed);
  out.normals_tw = ls.normals(NormalSpec::parse("tw"));
  out.normals_true = ls.normals(NormalSpec::parse("true"));
  const Camera cam = Camera::orthographic(Vec3(1, 0.5, 2));
  for (const PointVisibility& v : ls.visibility(out.normals_tw, cam, {}))
    out.states.push_back(v.state);
  const ExactReference mesh(ls, ReferenceKind::Mesh), cubes(ls, ReferenceKind::Cubes);
  out.mesh_visible = mesh.visible(cam);
  out.cube_visible = cubes.visible(cam);
  out.depth = mesh.depth(cam, default_frame(ls.spec(), cam, 2.0)).depth;
  if (storage == Storage::Packed) {
    write_vol(dir / "p.vol", ls.packed(), {.compress = true});
    out.vol_packed = test::slurp(dir / "p.vol");
  }
  write_vol(dir / "d.vol", ls.dense().scene, {.compress = false});
  out.vol_dense = test::slurp(dir / "d.vol");
  write_volume(dir / "d.nrrd", ls.dense().scene, {});
  out.nrrd = test::slurp(dir / "d.nrrd");
  out.read_voxels = read_volume(dir / "d.vol").scene.ids.size();
  return out;
}

void expect_same(const Outputs& a, const Outputs& b) {
  EXPECT_EQ(a.points, b.points);
  EXPECT_EQ(a.normals_tw, b.normals_tw);
  EXPECT_EQ(a.normals_true, b.normals_true);
  EXPECT_EQ(a.states, b.states);
  EXPECT_EQ(a.checks, b.checks);
  EXPECT_EQ(a.mesh_visible, b.mesh_visible);
  EXPECT_EQ(a.cube_visible, b.cube_visible);
  EXPECT_EQ(a.depth, b.depth);
  EXPECT_EQ(a.vol_packed, b.vol_packed);
  EXPECT_EQ(a.vol_dense, b.vol_dense);
  EXPECT_EQ(a.nrrd, b.nrrd);
  EXPECT_EQ(a.read_voxels, b.read_voxels);
}

TEST(Progress, EveryLongStageReportsOnPackedAndDenseScenes) {
  for (const Storage storage : {Storage::Packed, Storage::Dense}) {
    SCOPED_TRACE(to_string(storage));
    Recorder rec;
    Outputs with;
    {
      const Installed on(&rec);
      with = run_pipeline(storage);
    }
    const auto seen = check_well_formed(rec.events);
    // Two solids: two voxelizations; two objects: two checks; two normal estimations.
    EXPECT_EQ(seen.count("voxelize"), 2u);
    EXPECT_GE(seen.count("classify"), 1u);  // packed: also the dense form the cubes need
    EXPECT_EQ(seen.count("check"), 2u);
    EXPECT_EQ(seen.count("normals"), 2u);
    EXPECT_EQ(seen.count("visibility"), 1u);
    EXPECT_EQ(seen.count("exact reference"), 2u);  // mesh and cubes
    EXPECT_EQ(seen.count("depth image"), 1u);
    EXPECT_EQ(seen.count("write volume"), storage == Storage::Packed ? 3u : 2u);
    EXPECT_EQ(seen.count("read volume"), 1u);
    // Totals: the voxelizer's slabs or slices, the points for normals / visibility / exact.
    const std::size_t npoints = with.points.size();
    for (const Event& e : rec.events) {
      if (e.kind != 'b') continue;
      if (e.stage == "normals" || e.stage == "visibility" || e.stage == "exact reference")
        EXPECT_EQ(e.total, npoints) << e.stage;
      else
        EXPECT_GT(e.total, 0u) << e.stage;
    }
    Outputs without = run_pipeline(storage);
    expect_same(with, without);
  }
}

TEST(Progress, NothingIsReportedWithoutASink) {
  Recorder rec;
  { const Installed on(&rec); }  // installed and removed again
  EXPECT_EQ(progress_sink(), nullptr);
  (void)run_pipeline(Storage::Packed);
  EXPECT_TRUE(rec.events.empty());
}

}  // namespace
}  // namespace vox
