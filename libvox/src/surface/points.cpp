// SPDX-License-Identifier: GPL-3.0-or-later
// Surface points (the order of every per-point array) of dense and packed classified scenes.
#include <tbb/parallel_for.h>

#include <algorithm>
#include <bit>
#include <cstdint>
#include <string>
#include <vector>

#include "vox/core/error.hpp"
#include "vox/surface/surface.hpp"

namespace vox {
namespace {

std::string coord_str(Coord c) {
  return "(" + std::to_string(c.i) + "," + std::to_string(c.j) + "," + std::to_string(c.k) + ")";
}

}  // namespace

SurfacePoints surface_points(const ClassifiedScene& scene) {
  const GridSpec& spec = scene.spec();
  if (scene.labels.spec() != spec)
    throw InvalidInput("surface_points: label grid and id grid have different geometry");
  SurfacePoints out;
  const auto& labels = scene.labels.data();
  const auto& ids = scene.scene.ids.data();
  for (std::size_t v = 0; v < labels.size(); ++v)
    if (labels[v] == Label::Surface) {
      out.points.push_back(spec.coord(v));
      out.objects.push_back(ids[v]);
    }
  return out;
}

SurfacePoints surface_points(const PackedScene& scene, const LabelGrid2& labels) {
  const GridSpec& spec = scene.spec;
  if (labels.spec() != spec)
    throw InvalidInput("surface_points: label grid and scene grid have different geometry");
  const int nx = spec.dims[0], ny = spec.dims[1], nz = spec.dims[2];
  const std::size_t sxy = static_cast<std::size_t>(nx) * ny;
  const auto& words = labels.words();
  std::vector<SurfacePoints> per_slice(static_cast<std::size_t>(std::max(nz, 0)));
  tbb::parallel_for(0, nz, [&](int k) {
    // Objects whose box meets slice k (usually a few).
    std::vector<const PackedObject*> here;
    for (const PackedObject& o : scene.objects)
      if (o.bits.lo().k <= k && k < o.bits.hi().k) here.push_back(&o);
    SurfacePoints& out = per_slice[k];
    const std::size_t v0 = sxy * k, v1 = sxy * (k + 1);
    for (std::size_t w = v0 / 32; w <= (v1 - 1) / 32; ++w) {
      std::uint64_t x = words[w];
      // Surface = code 01: low bit set, high bit clear.
      std::uint64_t s = x & ~(x >> 1) & 0x5555555555555555ull;
      while (s) {
        const std::size_t v = w * 32 + static_cast<std::size_t>(std::countr_zero(s)) / 2;
        s &= s - 1;
        if (v < v0 || v >= v1) continue;
        const Coord c = spec.coord(v);
        ObjectId id = 0;
        for (const PackedObject* o : here)
          if (o->bits.get(c)) {
            id = o->info.id;
            break;
          }
        if (id == 0)
          throw InvalidInput("surface_points: surface voxel " + coord_str(c) +
                             " belongs to no object");
        out.points.push_back(c);
        out.objects.push_back(id);
      }
    }
  });
  SurfacePoints all;
  std::size_t total = 0;
  for (const auto& s : per_slice) total += s.size();
  all.points.reserve(total);
  all.objects.reserve(total);
  for (auto& s : per_slice) {
    all.points.insert(all.points.end(), s.points.begin(), s.points.end());
    all.objects.insert(all.objects.end(), s.objects.begin(), s.objects.end());
    SurfacePoints().points.swap(s.points);
    std::vector<ObjectId>().swap(s.objects);
  }
  return all;
}

}  // namespace vox
