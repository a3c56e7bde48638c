// SPDX-License-Identifier: GPL-3.0-or-later
// check_object on a packed scene (objects as bit boxes, labels in 2 bits per voxel): the named
// surface-topology checks of checks.cpp, on the object's bounding box grown by one.
#include <algorithm>
#include <bit>
#include <climits>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include <tbb/parallel_for.h>

#include "vox/core/error.hpp"
#include "vox/surface/surface.hpp"

namespace vox {
namespace {

std::string coord_str(Coord c) {
  std::string s = "(";
  s.append(std::to_string(c.i)).append(",").append(std::to_string(c.j)).append(",");
  s.append(std::to_string(c.k)).append(")");
  return s;
}

/// The object's tight bounding box [lo, hi] (scene coordinates) and voxel count.
struct Extent {
  Coord lo{INT_MAX, INT_MAX, INT_MAX}, hi{INT_MIN, INT_MIN, INT_MIN};
  std::size_t count = 0;
};

Extent tight_extent(const BoxBits& B) {
  const auto& d = B.dims();
  std::vector<Extent> slices(static_cast<std::size_t>(std::max(d[2], 0)));
  const std::size_t wpr = B.words_per_row();
  tbb::parallel_for(0, std::max(d[2], 0), [&](int k) {
    Extent& e = slices[static_cast<std::size_t>(k)];
    for (int j = 0; j < d[1]; ++j) {
      const std::uint64_t* r = B.row(j, k);
      for (std::size_t w = 0; w < wpr; ++w) {
        if (!r[w]) continue;
        e.count += static_cast<std::size_t>(std::popcount(r[w]));
        const int i0 = static_cast<int>(64 * w) + std::countr_zero(r[w]);
        const int i1 = static_cast<int>(64 * w) + 63 - std::countl_zero(r[w]);
        e.lo = {std::min(e.lo.i, i0), std::min(e.lo.j, j), std::min(e.lo.k, k)};
        e.hi = {std::max(e.hi.i, i1), std::max(e.hi.j, j), std::max(e.hi.k, k)};
      }
    }
  });
  Extent out;
  for (const Extent& e : slices) {
    if (!e.count) continue;
    out.count += e.count;
    out.lo = {std::min(out.lo.i, e.lo.i), std::min(out.lo.j, e.lo.j), std::min(out.lo.k, e.lo.k)};
    out.hi = {std::max(out.hi.i, e.hi.i), std::max(out.hi.j, e.hi.j), std::max(out.hi.k, e.hi.k)};
  }
  if (out.count) {
    out.lo = out.lo + B.lo();
    out.hi = out.hi + B.lo();
  }
  return out;
}

/// The checked object after the argument checks of the dense check_object (same messages).
struct Target {
  const BoxBits* bits = nullptr;
  Extent extent;
};

Target find_target(const PackedScene& scene, const LabelGrid2& labels, ObjectId object) {
  if (labels.spec().dims != scene.spec.dims)
    throw InvalidInput("check_object: labels grid does not match the scene grid");
  if (object == 0) throw InvalidInput("check_object: object id 0 is the empty label");
  Target t;
  for (const PackedObject& o : scene.objects)
    if (o.info.id == object) {
      t.bits = &o.bits;
      break;
    }
  if (t.bits) t.extent = tight_extent(*t.bits);
  if (!t.bits || t.extent.count == 0)
    throw InvalidInput("check_object: object " + std::to_string(object) + " has no voxels");
  if (!scene.spec.contains(t.extent.lo) || !scene.spec.contains(t.extent.hi))
    throw InvalidInput("check_object: object " + std::to_string(object) + " lies outside the grid");
  return t;
}

/// The dense classified scene of the object's tight bounding box (local coordinates: scene
/// coordinate = local + extent.lo), only this object's voxels and labels.
ClassifiedScene local_dense(const Target& t, const LabelGrid2& labels, ObjectId object) {
  const Extent& e = t.extent;
  GridSpec spec;
  spec.dims = {e.hi.i - e.lo.i + 1, e.hi.j - e.lo.j + 1, e.hi.k - e.lo.k + 1};
  ClassifiedScene cs;
  cs.scene.ids = IdGrid(spec, 0);
  cs.scene.objects.push_back({object, "", e.count});
  cs.labels = Grid3<Label>(spec, Label::Empty);
  const GridSpec& gs = labels.spec();
  for (int k = 0; k < spec.dims[2]; ++k)
    for (int j = 0; j < spec.dims[1]; ++j)
      for (int i = 0; i < spec.dims[0]; ++i) {
        const Coord c = Coord{i, j, k} + e.lo;
        if (!t.bits->get(c)) continue;
        const Label l = labels.label(gs.linear(c));
        if (l == Label::Empty)
          throw InvalidInput("check_object: voxel " + coord_str(c) + " of object " +
                             std::to_string(object) + " is labelled empty (classify first)");
        cs.scene.ids.at({i, j, k}) = object;
        cs.labels.at({i, j, k}) = l;
      }
  return cs;
}

}  // namespace

std::vector<CheckResult> check_object(const PackedScene& scene, const LabelGrid2& labels,
                                      ObjectId object, const CheckOptions& options) {
  const Target t = find_target(scene, labels, object);
  std::vector<CheckResult> out = check_object(local_dense(t, labels, object), object, options);
  for (CheckResult& r : out)
    for (Coord& c : r.examples) c = c + t.extent.lo;
  return out;
}

}  // namespace vox
