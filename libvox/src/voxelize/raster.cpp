// SPDX-License-Identifier: GPL-3.0-or-later
// voxelize_mesh: the fast triangle rasterizer (default) and the dispatch to the reference
// methods of stabbing.cpp. Each triangle is visited once per k-slab it meets and decided
// exactly on every column (j, k) of its (y, z) bounding box by detail::decide_column (the same
// decision the AABB stabbing makes for that pair); the crossings of the slab are then sorted by
// column and the columns filled by winding. O(F + columns + voxels written), no tree.
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include "detail/cgal_types.hpp"
#include "vox/core/progress.hpp"
#include "vox/voxelize/voxelize.hpp"
#include "voxelize/bit_sink.hpp"
#include "voxelize/column_crossing.hpp"
#include "voxelize/methods.hpp"

namespace vox {
namespace {

using detail::Crossing;
using detail::Point3;
using detail::Triangle3;

/// Rejects what would make the predicates meaningless (cheap checks only; topology is the
/// caller's job, see validate()).
void check_mesh(const TriangleMesh& mesh) {
  if (mesh.V.cols() != 3 || (mesh.F.rows() > 0 && mesh.F.cols() != 3))
    throw InvalidInput("voxelize_mesh: V must be #V by 3 and F #F by 3");
  if (!mesh.V.allFinite()) throw InvalidInput("voxelize_mesh: mesh has non-finite vertices");
  const Eigen::Index nv = mesh.V.rows();
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f)
    for (int c = 0; c < 3; ++c)
      if (mesh.F(f, c) < 0 || mesh.F(f, c) >= nv)
        throw InvalidInput("voxelize_mesh: face " + std::to_string(f) + " has vertex index " +
                           std::to_string(mesh.F(f, c)) + " out of range");
}

void check_spec(const GridSpec& spec) {
  if (!(spec.h > 0.0) || !std::isfinite(spec.h) || !spec.origin.allFinite())
    throw InvalidInput("voxelize_mesh: grid needs a finite voxel size h > 0 and a finite origin");
  if (spec.dims[0] < 0 || spec.dims[1] < 0 || spec.dims[2] < 0)
    throw InvalidInput("voxelize_mesh: negative grid dimensions");
}

/// The mesh in index space: p_is = (p_ws − origin) / h, in double (the contract of
/// voxelize_mesh; every method sees exactly these coordinates).
TriangleMesh to_index_space(const TriangleMesh& mesh, const GridSpec& spec) {
  TriangleMesh out;
  out.F = mesh.F;
  out.V.resize(mesh.V.rows(), 3);
  for (Eigen::Index v = 0; v < mesh.V.rows(); ++v)
    for (int a = 0; a < 3; ++a) out.V(v, a) = (mesh.V(v, a) - spec.origin[a]) / spec.h;
  return out;
}

/// Writes into a dense byte mask (slabs own disjoint bytes).
struct ByteSink {
  std::uint8_t* data;
  void set(std::size_t v) { data[v] = 1; }
  void fill(std::size_t a, std::size_t b) { std::memset(data + a, 1, b - a); }
};

constexpr int kSlab = 8;  ///< k-slices per task

/// The rasterizer over an index-space mesh. `make_sink(k0, k1)` returns the writer for slices
/// [k0, k1] (linear indices nx·ny·k0 .. nx·ny·(k1 + 1)).
template <class MakeSink>
void rasterize_mesh(const TriangleMesh& mesh_is, const GridSpec& spec, MakeSink&& make_sink) {
  const int nx = spec.dims[0], ny = spec.dims[1], nz = spec.dims[2];
  if (nx == 0 || ny == 0 || nz == 0) return;
  std::vector<Triangle3> tris;
  std::vector<detail::ColumnBox> boxes;
  tris.reserve(mesh_is.num_faces());
  boxes.reserve(mesh_is.num_faces());
  for (Eigen::Index f = 0; f < mesh_is.F.rows(); ++f) {
    const Point3 a = detail::to_point(mesh_is.V.row(mesh_is.F(f, 0)));
    const Point3 b = detail::to_point(mesh_is.V.row(mesh_is.F(f, 1)));
    const Point3 c = detail::to_point(mesh_is.V.row(mesh_is.F(f, 2)));
    // A zero-area triangle bounds no volume (as in the stabbing: same triangles, same pairs).
    if (CGAL::collinear(a, b, c)) continue;
    const Triangle3 t(a, b, c);
    detail::ColumnBox box = detail::column_box(t);
    box.jlo = std::max(box.jlo, 0);
    box.jhi = std::min(box.jhi, ny - 1);
    box.klo = std::max(box.klo, 0);
    box.khi = std::min(box.khi, nz - 1);
    if (box.jlo > box.jhi || box.klo > box.khi) continue;
    tris.push_back(t);
    boxes.push_back(box);
  }
  if (tris.empty()) return;
  // Counting sort of the triangles into the slabs their k range meets.
  const int nslabs = (nz + kSlab - 1) / kSlab;
  std::vector<std::size_t> start(static_cast<std::size_t>(nslabs) + 1, 0);
  for (const auto& b : boxes)
    for (int s = b.klo / kSlab; s <= b.khi / kSlab; ++s) ++start[static_cast<std::size_t>(s) + 1];
  for (int s = 0; s < nslabs; ++s) start[s + 1] += start[s];
  std::vector<std::uint32_t> items(start[nslabs]);
  {
    std::vector<std::size_t> pos(start.begin(), start.end() - 1);
    for (std::size_t t = 0; t < boxes.size(); ++t)
      for (int s = boxes[t].klo / kSlab; s <= boxes[t].khi / kSlab; ++s)
        items[pos[s]++] = static_cast<std::uint32_t>(t);
  }
  struct ColumnCrossing {
    std::uint32_t column;  // j + ny·(k − k0)
    Crossing x;
  };
  const std::size_t sx = static_cast<std::size_t>(nx);
  const std::size_t sxy = sx * static_cast<std::size_t>(ny);
  // Each slab writes only the voxels of its own slices: the result does not depend on the
  // thread count or the schedule.
  ProgressScope progress("voxelize", static_cast<std::uint64_t>(nslabs));
  tbb::parallel_for(tbb::blocked_range<int>(0, nslabs, 1), [&](const tbb::blocked_range<int>& r) {
    std::vector<ColumnCrossing> xs;
    std::vector<Crossing> sorted;
    std::vector<std::uint32_t> offsets;
    for (int s = r.begin(); s != r.end(); ++s) {
      if (start[s] == start[s + 1]) continue;
      const int k0 = s * kSlab, k1 = std::min(nz - 1, k0 + kSlab - 1);
      auto sink = make_sink(k0, k1);
      xs.clear();
      for (std::size_t n = start[s]; n != start[s + 1]; ++n) {
        const Triangle3& t = tris[items[n]];
        const detail::ColumnBox& b = boxes[items[n]];
        for (int k = std::max(b.klo, k0); k <= std::min(b.khi, k1); ++k)
          for (int j = b.jlo; j <= b.jhi; ++j) {
            const std::size_t row = sx * static_cast<std::size_t>(j) + sxy * k;
            Crossing x;
            if (detail::decide_column(
                    t, j, k, nx, [&](int i) { sink.set(row + i); }, &x))
              xs.push_back({static_cast<std::uint32_t>(j + ny * (k - k0)), x});
          }
      }
      if (xs.empty()) continue;
      // Counting sort by column, then each column's winding fill.
      const std::size_t ncols = static_cast<std::size_t>(ny) * (k1 - k0 + 1);
      offsets.assign(ncols + 1, 0);
      for (const auto& c : xs) ++offsets[c.column + 1];
      for (std::size_t c = 0; c < ncols; ++c) offsets[c + 1] += offsets[c];
      sorted.resize(xs.size());
      for (const auto& c : xs) sorted[offsets[c.column]++] = c.x;
      std::uint32_t begin = 0;
      for (std::size_t c = 0; c < ncols; ++c) {
        const std::uint32_t end = offsets[c];  // now the end of column c
        if (end > begin) {
          const int j = static_cast<int>(c % ny), k = k0 + static_cast<int>(c / ny);
          const std::size_t row = sx * static_cast<std::size_t>(j) + sxy * k;
          detail::fill_by_winding(sorted.data() + begin, sorted.data() + end, nx,
                                  [&](int from, int to) { sink.fill(row + from, row + to); });
        }
        begin = end;
      }
    }
    progress.advance(r.size());
  });
}

BitGrid pack(const Grid3<std::uint8_t>& mask) {
  BitGrid bits(mask.spec());
  for (std::size_t v = 0; v < mask.size(); ++v)
    if (mask[v]) bits.set(v);
  return bits;
}

}  // namespace

Grid3<std::uint8_t> voxelize_mesh(const TriangleMesh& mesh, const GridSpec& spec,
                                  VoxelizeMethod method) {
  check_spec(spec);
  check_mesh(mesh);
  const TriangleMesh mesh_is = to_index_space(mesh, spec);
  if (spec.size() == 0) return Grid3<std::uint8_t>(spec, 0);
  switch (method) {
    case VoxelizeMethod::Fast: {
      Grid3<std::uint8_t> mask(spec, 0);
      rasterize_mesh(mesh_is, spec, [&](int, int) { return ByteSink{mask.data().data()}; });
      return mask;
    }
    case VoxelizeMethod::Stabbing:
      return detail::stab_mesh(mesh_is, spec);
    case VoxelizeMethod::PerVoxel:
      return detail::per_voxel_mesh(mesh_is, spec);
  }
  throw InvalidInput("voxelize_mesh: unknown method");
}

BitGrid voxelize_mesh_bits(const TriangleMesh& mesh, const GridSpec& spec, VoxelizeMethod method) {
  if (method != VoxelizeMethod::Fast) return pack(voxelize_mesh(mesh, spec, method));
  check_spec(spec);
  check_mesh(mesh);
  const TriangleMesh mesh_is = to_index_space(mesh, spec);
  BitGrid bits(spec);
  if (spec.size() == 0) return bits;
  const std::size_t sxy = static_cast<std::size_t>(spec.dims[0]) * spec.dims[1];
  rasterize_mesh(mesh_is, spec, [&](int k0, int k1) {
    return detail::SlabBitWriter(bits.words().data(), sxy * k0, sxy * (k1 + 1));
  });
  return bits;
}

}  // namespace vox
