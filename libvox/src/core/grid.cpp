// SPDX-License-Identifier: GPL-3.0-or-later
#include "vox/core/grid.hpp"

#include <algorithm>
#include <cstdlib>
#include <map>

#include "vox/core/scene.hpp"

namespace vox {

const std::array<Coord, 26> kOffsets26 = {{
    // 6-neighbours
    {-1, 0, 0},
    {1, 0, 0},
    {0, -1, 0},
    {0, 1, 0},
    {0, 0, -1},
    {0, 0, 1},
    // remaining 18-neighbours (edge neighbours)
    {-1, -1, 0},
    {1, -1, 0},
    {-1, 1, 0},
    {1, 1, 0},
    {-1, 0, -1},
    {1, 0, -1},
    {-1, 0, 1},
    {1, 0, 1},
    {0, -1, -1},
    {0, 1, -1},
    {0, -1, 1},
    {0, 1, 1},
    // corner neighbours
    {-1, -1, -1},
    {1, -1, -1},
    {-1, 1, -1},
    {1, 1, -1},
    {-1, -1, 1},
    {1, -1, 1},
    {-1, 1, 1},
    {1, 1, 1},
}};

bool adjacent(Coord a, Coord b, Connectivity alpha) {
  const int di = std::abs(a.i - b.i), dj = std::abs(a.j - b.j), dk = std::abs(a.k - b.k);
  if (std::max({di, dj, dk}) != 1) return false;
  const int l1 = di + dj + dk;
  switch (alpha) {
    case Connectivity::Six:
      return l1 == 1;
    case Connectivity::Eighteen:
      return l1 <= 2;
    case Connectivity::TwentySix:
      return true;
  }
  return false;
}

void Scene::recount() {
  std::map<ObjectId, std::size_t> counts;
  for (ObjectId v : ids.data())
    if (v) ++counts[v];
  for (auto& o : objects) o.voxels = 0;
  for (const auto& entry : counts) {
    const ObjectId id = entry.first;  // a named variable: clang 14 cannot capture bindings
    const std::size_t n = entry.second;
    auto it = std::find_if(objects.begin(), objects.end(), [&](auto& o) { return o.id == id; });
    if (it == objects.end()) {
      objects.push_back({id, "object " + std::to_string(id), n});
    } else {
      it->voxels = n;
    }
  }
  std::sort(objects.begin(), objects.end(), [](auto& a, auto& b) { return a.id < b.id; });
}

}  // namespace vox
