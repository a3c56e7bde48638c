// SPDX-License-Identifier: GPL-3.0-or-later
// Bit-packed voxelization for large grids: 6-components on row runs (union-find, no per-voxel
// label grid) and the packed scene assembly (voxelize_scene's semantics with objects stored as
// bit boxes). Primitives into bits: primitive_raster.cpp.
#include "voxelize/methods.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <bit>
#include <climits>
#include <cmath>
#include <limits>
#include <numeric>
#include <string>
#include <vector>

#include "vox/voxelize/voxelize.hpp"
#include "voxelize/bit_sink.hpp"

namespace vox {
namespace {

std::string coord_string(Coord c) {
  return "(" + std::to_string(c.i) + "," + std::to_string(c.j) + "," + std::to_string(c.k) + ")";
}

/// A maximal run of set bits [i0, i1) in row (j, k).
struct Run {
  std::int32_t i0, i1;
};

/// Runs of a bit grid, row by row in linear order: row r = j + ny·k holds runs
/// [row_start[r], row_start[r + 1]).
struct Runs {
  std::vector<Run> runs;
  std::vector<std::uint64_t> row_start;
};

/// Calls f(i0, i1) for every maximal run of set bits among bits [b0, b0 + n) of `bits`.
template <class F>
void for_each_run(const BitGrid& bits, std::size_t b0, int n, F&& f) {
  int i = 0;
  int open = -1;  // start of the run in progress
  while (i < n) {
    const int len = std::min(64, n - i);
    std::uint64_t w = bits.bits64(b0 + static_cast<std::size_t>(i));
    if (len < 64) w &= (std::uint64_t{1} << len) - 1;
    int pos = 0;
    while (pos < len) {
      if (open < 0) {
        const std::uint64_t rest = w >> pos;
        if (rest == 0) break;
        pos += std::countr_zero(rest);
        open = i + pos;
      } else {
        // ~w has ones beyond len: a run reaching the end of the chunk continues.
        const int z = std::countr_zero(~w >> pos);
        if (pos + z >= len) break;
        pos += z;
        f(open, i + pos);
        open = -1;
      }
    }
    i += len;
  }
  if (open >= 0) f(open, n);
}

Runs extract_runs(const BitGrid& mask) {
  const GridSpec& spec = mask.spec();
  const int nx = spec.dims[0], ny = spec.dims[1], nz = spec.dims[2];
  const std::size_t rows = static_cast<std::size_t>(ny) * nz;
  std::vector<std::vector<Run>> per_slice(nz);
  std::vector<std::uint32_t> count(rows, 0);
  tbb::parallel_for(0, nz, [&](int k) {
    for (int j = 0; j < ny; ++j) {
      const std::size_t r = static_cast<std::size_t>(j) + static_cast<std::size_t>(ny) * k;
      for_each_run(mask, r * nx, nx, [&](int a, int b) {
        per_slice[k].push_back({a, b});
        ++count[r];
      });
    }
  });
  Runs out;
  out.row_start.assign(rows + 1, 0);
  for (std::size_t r = 0; r < rows; ++r) out.row_start[r + 1] = out.row_start[r] + count[r];
  out.runs.reserve(out.row_start[rows]);
  for (auto& s : per_slice) {
    out.runs.insert(out.runs.end(), s.begin(), s.end());
    std::vector<Run>().swap(s);
  }
  return out;
}

std::uint32_t find(std::vector<std::uint32_t>& parent, std::uint32_t x) {
  while (parent[x] != x) {
    parent[x] = parent[parent[x]];
    x = parent[x];
  }
  return x;
}

void unite(std::vector<std::uint32_t>& parent, std::uint32_t a, std::uint32_t b) {
  a = find(parent, a);
  b = find(parent, b);
  if (a == b) return;
  if (a < b) std::swap(a, b);
  parent[a] = b;  // the smaller index (earlier run) stays the root
}

/// Unites the overlapping runs of two rows (6-adjacent rows: overlapping i ranges).
void unite_rows(const Runs& R, std::vector<std::uint32_t>& parent, std::size_t ra, std::size_t rb) {
  std::uint64_t a = R.row_start[ra], ae = R.row_start[ra + 1];
  std::uint64_t b = R.row_start[rb], be = R.row_start[rb + 1];
  while (a < ae && b < be) {
    const Run &x = R.runs[a], &y = R.runs[b];
    if (x.i0 < y.i1 && y.i0 < x.i1)
      unite(parent, static_cast<std::uint32_t>(a), static_cast<std::uint32_t>(b));
    if (x.i1 < y.i1)
      ++a;
    else
      ++b;
  }
}

}  // namespace

std::vector<PackedObject> components6_packed(const BitGrid& mask) {
  const GridSpec& spec = mask.spec();
  const int ny = spec.dims[1], nz = spec.dims[2];
  const Runs R = extract_runs(mask);
  if (R.runs.size() >= std::numeric_limits<std::uint32_t>::max())
    throw InvalidInput("components6_packed: more than 2^32 - 1 runs");
  std::vector<std::uint32_t> parent(R.runs.size());
  std::iota(parent.begin(), parent.end(), 0u);
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j) {
      const std::size_t r = static_cast<std::size_t>(j) + static_cast<std::size_t>(ny) * k;
      if (j > 0) unite_rows(R, parent, r - 1, r);
      if (k > 0) unite_rows(R, parent, r - ny, r);
    }
  // Component numbers in order of the first run (= first voxel in linear order).
  std::vector<std::uint32_t> comp(R.runs.size());
  struct Extent {
    Coord lo{INT_MAX, INT_MAX, INT_MAX}, hi{INT_MIN, INT_MIN, INT_MIN};
    std::size_t voxels = 0;
  };
  std::vector<Extent> ext;
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j) {
      const std::size_t r = static_cast<std::size_t>(j) + static_cast<std::size_t>(ny) * k;
      for (std::uint64_t n = R.row_start[r]; n < R.row_start[r + 1]; ++n) {
        const std::uint32_t root = find(parent, static_cast<std::uint32_t>(n));
        std::uint32_t c;
        if (root == n) {  // roots are the first run of their component
          c = static_cast<std::uint32_t>(ext.size());
          ext.emplace_back();
        } else {
          c = comp[root];
        }
        comp[n] = c;
        Extent& e = ext[c];
        const Run& run = R.runs[n];
        e.lo = {std::min(e.lo.i, run.i0), std::min(e.lo.j, j), std::min(e.lo.k, k)};
        e.hi = {std::max(e.hi.i, run.i1 - 1), std::max(e.hi.j, j), std::max(e.hi.k, k)};
        e.voxels += static_cast<std::size_t>(run.i1 - run.i0);
      }
    }
  std::vector<PackedObject> out(ext.size());
  for (std::size_t c = 0; c < ext.size(); ++c) {
    const Extent& e = ext[c];
    out[c].info.voxels = e.voxels;
    out[c].bits = BoxBits(e.lo, {e.hi.i - e.lo.i + 1, e.hi.j - e.lo.j + 1, e.hi.k - e.lo.k + 1});
  }
  // Rows of one component are written by one slice task at a time: parallel over k.
  tbb::parallel_for(0, nz, [&](int k) {
    for (int j = 0; j < ny; ++j) {
      const std::size_t r = static_cast<std::size_t>(j) + static_cast<std::size_t>(ny) * k;
      for (std::uint64_t n = R.row_start[r]; n < R.row_start[r + 1]; ++n) {
        BoxBits& b = out[comp[n]].bits;
        const Run& run = R.runs[n];
        b.fill_row(j - b.lo().j, k - b.lo().k, run.i0 - b.lo().i, run.i1 - b.lo().i);
      }
    }
  });
  return out;
}

static PackedScene voxelize_packed(const std::vector<SceneInput>& inputs, const GridSpec& spec,
                                   const SceneOptions& options, VoxelizeReport* report) {
  if (inputs.empty()) throw InvalidInput("voxelize_scene: the scene has no inputs");
  PackedScene scene;
  scene.spec = spec;
  // Union of the earlier inputs' full masks (before the component policy, as voxelize_scene),
  // and every component of each input (kept or not) to name the owner of an overlap.
  BitGrid occupied(spec);
  std::vector<std::vector<BoxBits>> input_parts;  // dropped components, per input
  std::vector<std::size_t> object_input;          // input of each scene object
  VoxelizeReport rep;
  std::uint32_t next_id = 1;
  constexpr std::uint32_t kMaxId = std::numeric_limits<ObjectId>::max();
  for (std::size_t n = 0; n < inputs.size(); ++n) {
    const SceneInput& in = inputs[n];
    const BitGrid mask =
        std::holds_alternative<TriangleMesh>(in.solid)
            ? voxelize_mesh_bits(std::get<TriangleMesh>(in.solid), spec, options.method)
            : rasterize_bits(std::get<Primitive>(in.solid), spec);
    InputReport ir;
    ir.name = in.name;
    ir.voxels = mask.count();
    // First shared voxel in linear order.
    const auto& mw = mask.words();
    auto& ow = occupied.words();
    for (std::size_t w = 0; w < mw.size(); ++w) {
      const std::uint64_t both = mw[w] & ow[w];
      if (!both) continue;
      const std::size_t v = w * 64 + static_cast<std::size_t>(std::countr_zero(both));
      const Coord c = spec.coord(v);
      std::size_t owner = 0;
      for (std::size_t o = 0; o < scene.objects.size(); ++o)
        if (scene.objects[o].bits.get(c)) owner = object_input[o];
      for (std::size_t m = 0; m < input_parts.size(); ++m)
        for (const BoxBits& b : input_parts[m])
          if (b.get(c)) owner = m;
      throw InvalidInput("inputs '" + inputs[owner].name + "' and '" + in.name +
                         "' overlap at voxel " + coord_string(c));
    }
    if (ir.voxels == 0) throw InvalidInput(in.name + ": no voxel centre inside (grid too coarse?)");
    if (n + 1 < inputs.size())
      for (std::size_t w = 0; w < mw.size(); ++w) ow[w] |= mw[w];
    std::vector<PackedObject> comps = components6_packed(mask);
    const std::size_t ncomp = comps.size();
    ir.components = ncomp;
    std::vector<bool> keep(ncomp, false);
    std::vector<std::string> names(ncomp);
    switch (options.components) {
      case ComponentPolicy::KeepAll:
        for (std::size_t c = 0; c < ncomp; ++c) {
          keep[c] = true;
          names[c] = c == 0 ? in.name : in.name + "#" + std::to_string(c + 1);
        }
        break;
      case ComponentPolicy::KeepLargest: {
        std::size_t best = 0;  // the first of the largest in linear order
        for (std::size_t c = 1; c < ncomp; ++c)
          if (comps[c].info.voxels > comps[best].info.voxels) best = c;
        keep[best] = true;
        names[best] = in.name;
        ir.dropped_voxels = ir.voxels - comps[best].info.voxels;
        break;
      }
      case ComponentPolicy::Fail:
        if (ncomp > 1)
          throw InvalidInput(in.name + ": " + std::to_string(ncomp) +
                             " 6-components (the component policy requires one)");
        keep[0] = true;
        names[0] = in.name;
        break;
    }
    std::vector<BoxBits> parts;
    for (std::size_t c = 0; c < ncomp; ++c) {
      if (!keep[c]) {
        if (n + 1 < inputs.size()) parts.push_back(std::move(comps[c].bits));
        continue;
      }
      if (next_id > kMaxId)
        throw InvalidInput("voxelize_scene: more than " + std::to_string(kMaxId) + " objects (at " +
                           in.name + ")");
      PackedObject obj;
      obj.info = {static_cast<ObjectId>(next_id), names[c], comps[c].info.voxels};
      obj.bits = std::move(comps[c].bits);
      ir.objects.push_back(static_cast<ObjectId>(next_id));
      ++next_id;
      scene.objects.push_back(std::move(obj));
      object_input.push_back(n);
    }
    input_parts.push_back(std::move(parts));
    rep.inputs.push_back(std::move(ir));
  }
  if (report) *report = std::move(rep);
  return scene;
}

template <>
Voxelized<PackedScene> voxelize_scene<PackedScene>(const std::vector<SceneInput>& inputs,
                                                   const GridSpec& spec,
                                                   const SceneOptions& options) {
  Voxelized<PackedScene> out;
  out.scene = voxelize_packed(inputs, spec, options, &out.report);
  return out;
}

Scene to_scene(const PackedScene& packed) {
  Scene s;
  s.ids = IdGrid(packed.spec, 0);
  for (const PackedObject& o : packed.objects) {
    s.objects.push_back(o.info);
    const Coord lo = o.bits.lo();
    const auto& d = o.bits.dims();
    for (int k = 0; k < d[2]; ++k)
      for (int j = 0; j < d[1]; ++j)
        for (int i = 0; i < d[0]; ++i)
          if (o.bits.test_local(i, j, k)) s.ids.at(lo + Coord{i, j, k}) = o.info.id;
  }
  return s;
}

PackedScene to_packed(const Scene& scene) {
  const GridSpec& spec = scene.spec();
  PackedScene out;
  out.spec = spec;
  std::vector<int> index(65536, -1);
  struct Extent {
    Coord lo{INT_MAX, INT_MAX, INT_MAX}, hi{INT_MIN, INT_MIN, INT_MIN};
    std::size_t voxels = 0;
  };
  std::vector<Extent> ext(scene.objects.size());
  for (std::size_t n = 0; n < scene.objects.size(); ++n)
    index[scene.objects[n].id] = static_cast<int>(n);
  for (std::size_t v = 0; v < scene.ids.size(); ++v) {
    const ObjectId id = scene.ids[v];
    if (id == 0) continue;
    if (index[id] < 0)
      throw InvalidInput("to_packed: voxel id " + std::to_string(id) + " is not a scene object");
    Extent& e = ext[index[id]];
    const Coord c = spec.coord(v);
    e.lo = {std::min(e.lo.i, c.i), std::min(e.lo.j, c.j), std::min(e.lo.k, c.k)};
    e.hi = {std::max(e.hi.i, c.i), std::max(e.hi.j, c.j), std::max(e.hi.k, c.k)};
    ++e.voxels;
  }
  for (std::size_t n = 0; n < scene.objects.size(); ++n) {
    PackedObject o;
    o.info = scene.objects[n];
    o.info.voxels = ext[n].voxels;
    if (ext[n].voxels)
      o.bits = BoxBits(ext[n].lo, {ext[n].hi.i - ext[n].lo.i + 1, ext[n].hi.j - ext[n].lo.j + 1,
                                   ext[n].hi.k - ext[n].lo.k + 1});
    out.objects.push_back(std::move(o));
  }
  for (std::size_t v = 0; v < scene.ids.size(); ++v)
    if (scene.ids[v]) out.objects[index[scene.ids[v]]].bits.set(spec.coord(v));
  return out;
}

}  // namespace vox
