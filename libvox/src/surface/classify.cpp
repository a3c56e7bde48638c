// SPDX-License-Identifier: GPL-3.0-or-later
// Surface extraction (DESIGN.md, Definitions): S = border6 or border26 of each object, I = O − S.
#include <string>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "vox/core/error.hpp"
#include "vox/surface/surface.hpp"

namespace vox {

ClassifiedScene classify(Scene scene, Border border) {
  if (border != Border::Six && border != Border::TwentySix)
    throw InvalidInput("classify: border must be 6 or 26, got " +
                       std::to_string(static_cast<int>(border)));
  const GridSpec spec = scene.spec();
  Grid3<Label> labels(spec, Label::Empty);
  const int n = static_cast<int>(border);  // the first 6 / all 26 offsets
  const IdGrid& ids = scene.ids;
  // Each voxel's label depends only on the ids, so slices are independent (deterministic).
  tbb::parallel_for(
      tbb::blocked_range<int>(0, spec.dims[2]), [&](const tbb::blocked_range<int>& r) {
        for (int k = r.begin(); k != r.end(); ++k)
          for (int j = 0; j < spec.dims[1]; ++j)
            for (int i = 0; i < spec.dims[0]; ++i) {
              const Coord c{i, j, k};
              const ObjectId id = ids.at(c);
              if (id == 0) continue;
              bool is_surface = false;
              for (int q = 0; q < n && !is_surface; ++q)
                is_surface = ids.get(c + kOffsets26[q], ObjectId{0}) != id;  // out of grid: empty
              labels.at(c) = is_surface ? Label::Surface : Label::Inside;
            }
      });
  return ClassifiedScene{std::move(scene), std::move(labels), border};
}

}  // namespace vox
