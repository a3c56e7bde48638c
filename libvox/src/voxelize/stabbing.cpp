// SPDX-License-Identifier: GPL-3.0-or-later
// The reference mesh voxelizers: exact column stabbing with a CGAL AABB tree (one plane query
// per k-slice), and the per-voxel Side_of_triangle_mesh oracle. The fast rasterizer is in
// raster.cpp; both share the (triangle, column) decision of column_crossing.hpp.
#include <CGAL/Side_of_triangle_mesh.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <string>
#include <vector>

#include "detail/cgal_types.hpp"
#include "vox/core/progress.hpp"
#include "vox/voxelize/voxelize.hpp"
#include "voxelize/column_crossing.hpp"
#include "voxelize/methods.hpp"

namespace vox {
namespace {

using detail::K;
using detail::Point3;
using detail::Triangle3;
using detail::TriangleList;
using detail::TriangleTree;

/// AABB-tree traversal for the slice plane z = k: a node is visited iff its box meets the plane,
/// exactly (the boxes hold the vertices' own doubles); leaves are kept iff the triangle's z range
/// contains k. One such query per k-slice replaces one line query per column: the slice's
/// triangles are then binned into their columns by their y range, and `Stabber` decides each
/// (triangle, column) pair exactly. Same candidates as a per-column line query (up to the exact
/// box filter), far fewer tree visits.
struct SliceQuery {
  double z;
};
class SliceTraversal {
 public:
  using Primitive = TriangleTree::Primitive;
  explicit SliceTraversal(std::vector<const Triangle3*>& out) : m_out(out) {}
  bool go_further() const { return true; }
  template <class Node>
  bool do_intersect(const SliceQuery& q, const Node& node) const {
    const CGAL::Bbox_3& b = node.bbox();
    return b.zmin() <= q.z && q.z <= b.zmax();
  }
  void intersection(const SliceQuery& q, const Primitive& p) {
    const Triangle3& t = *p.id();
    if (std::min({t[0].z(), t[1].z(), t[2].z()}) <= q.z &&
        q.z <= std::max({t[0].z(), t[1].z(), t[2].z()}))
      m_out.push_back(&t);
  }

 private:
  std::vector<const Triangle3*>& m_out;
};

/// Column stabbing over an index-space triangle soup. Build once, then `stab_slice` from
/// any number of threads (the tree is only read).
class Stabber {
 public:
  Stabber(const TriangleMesh& mesh_is, int nx) : m_nx(nx) {
    m_triangles.reserve(mesh_is.num_faces());
    for (Eigen::Index f = 0; f < mesh_is.F.rows(); ++f) {
      const Point3 a = detail::to_point(mesh_is.V.row(mesh_is.F(f, 0)));
      const Point3 b = detail::to_point(mesh_is.V.row(mesh_is.F(f, 1)));
      const Point3 c = detail::to_point(mesh_is.V.row(mesh_is.F(f, 2)));
      // A zero-area triangle bounds no volume; its points lie on the edges of its neighbours
      // in a closed mesh. CGAL's triangle predicates require non-degenerate triangles.
      if (CGAL::collinear(a, b, c)) continue;
      m_triangles.emplace_back(a, b, c);
    }
    if (m_triangles.empty()) return;
    m_tree.insert(m_triangles.begin(), m_triangles.end());
    m_tree.build();
    const auto bb = m_tree.bbox();
    m_jlo = detail::to_int(std::ceil(bb.ymin()));
    m_jhi = detail::to_int(std::floor(bb.ymax()));
    m_klo = detail::to_int(std::ceil(bb.zmin()));
    m_khi = detail::to_int(std::floor(bb.zmax()));
  }

  bool empty() const { return m_triangles.empty(); }
  /// Columns (j, k) that can meet a triangle: j ∈ [jlo, jhi], k ∈ [klo, khi].
  int jlo() const { return m_jlo; }
  int jhi() const { return m_jhi; }
  int klo() const { return m_klo; }
  int khi() const { return m_khi; }

  struct Scratch {
    std::vector<const Triangle3*> slice;     // triangles meeting the plane z = k
    std::vector<std::array<int, 2>> jrange;  // their column range [ja, jb]
    std::vector<std::size_t> offsets;        // column j's candidates: items[offsets[j − jlo] ..)
    std::vector<const Triangle3*> items;
    std::vector<detail::Crossing> crossings;
  };

  /// Occupancy of slice k for columns j ∈ [jlo, jhi]: slice[i + nx·j] = 1 iff centre (i, j, k)
  /// is inside or on the mesh. The slice must hold zeros.
  void stab_slice(int k, int jlo, int jhi, std::uint8_t* slice, Scratch& s) const {
    s.slice.clear();
    SliceTraversal traversal(s.slice);
    m_tree.traversal(SliceQuery{static_cast<double>(k)}, traversal);
    // Counting sort of the slice's triangles into the columns their y range covers (exact:
    // j ∈ [ymin, ymax] ⇔ j ∈ [ceil(ymin), floor(ymax)]).
    const std::size_t ncols = static_cast<std::size_t>(jhi - jlo + 1);
    s.offsets.assign(ncols + 1, 0);
    s.jrange.resize(s.slice.size());
    for (std::size_t n = 0; n < s.slice.size(); ++n) {
      const Triangle3& t = *s.slice[n];
      const double ylo = std::ceil(std::min({t[0].y(), t[1].y(), t[2].y()}));
      const double yhi = std::floor(std::max({t[0].y(), t[1].y(), t[2].y()}));
      const int ja = static_cast<int>(std::clamp(ylo, double(jlo), double(jhi) + 1.0));
      const int jb = static_cast<int>(std::clamp(yhi, double(jlo) - 1.0, double(jhi)));
      s.jrange[n] = {ja, jb};
      for (int j = ja; j <= jb; ++j) ++s.offsets[static_cast<std::size_t>(j - jlo) + 1];
    }
    for (std::size_t c = 0; c < ncols; ++c) s.offsets[c + 1] += s.offsets[c];
    s.items.resize(s.offsets[ncols]);
    for (std::size_t n = 0; n < s.slice.size(); ++n)
      for (int j = s.jrange[n][0]; j <= s.jrange[n][1]; ++j)
        s.items[s.offsets[static_cast<std::size_t>(j - jlo)]++] = s.slice[n];
    // offsets[c] now holds the end of column c, i.e. the start of column c + 1.
    std::size_t begin = 0;
    for (std::size_t c = 0; c < ncols; ++c) {
      const std::size_t end = s.offsets[c];
      const int j = jlo + static_cast<int>(c);
      if (end > begin)
        stab(j, k, s.items.data() + begin, s.items.data() + end,
             slice + static_cast<std::size_t>(m_nx) * j, s);
      begin = end;
    }
  }

 private:
  /// Occupancy of column (j, k) from its candidate triangles [first, last) (those whose
  /// (y, z) box contains (j, k)): row[i] = 1 iff centre (i, j, k) is inside or on the mesh.
  /// Each (triangle, column) pair is decided by detail::decide_column, as in the rasterizer.
  void stab(int j, int k, const Triangle3* const* first, const Triangle3* const* last,
            std::uint8_t* row, Scratch& s) const {
    s.crossings.clear();
    const auto mark = [row](int i) { row[i] = 1; };
    for (; first != last; ++first) {
      detail::Crossing x;
      if (detail::decide_column(**first, j, k, m_nx, mark, &x)) s.crossings.push_back(x);
    }
    detail::fill_by_winding(s.crossings.data(), s.crossings.data() + s.crossings.size(), m_nx,
                            [row](int from, int to) { std::fill(row + from, row + to, 1); });
  }

  int m_nx;
  TriangleList m_triangles;
  TriangleTree m_tree;
  int m_jlo = 0, m_jhi = -1, m_klo = 0, m_khi = -1;
};

Grid3<std::uint8_t> stab_all(const TriangleMesh& mesh_is, const GridSpec& spec) {
  Grid3<std::uint8_t> mask(spec, 0);
  const Stabber stabber(mesh_is, spec.dims[0]);
  if (stabber.empty()) return mask;
  const int jlo = std::max(0, stabber.jlo()), jhi = std::min(spec.dims[1] - 1, stabber.jhi());
  const int klo = std::max(0, stabber.klo()), khi = std::min(spec.dims[2] - 1, stabber.khi());
  if (jlo > jhi || klo > khi) return mask;
  // Each k-slice writes only its own voxels: the result does not depend on the thread count.
  ProgressScope progress("voxelize", static_cast<std::uint64_t>(khi - klo + 1));
  tbb::parallel_for(tbb::blocked_range<int>(klo, khi + 1), [&](const tbb::blocked_range<int>& r) {
    Stabber::Scratch scratch;
    for (int k = r.begin(); k != r.end(); ++k)
      stabber.stab_slice(k, jlo, jhi, &mask.at({0, 0, k}), scratch);
    progress.advance(r.size());
  });
  return mask;
}

Grid3<std::uint8_t> per_voxel(const TriangleMesh& mesh_is, const GridSpec& spec) {
  Grid3<std::uint8_t> mask(spec, 0);
  if (mesh_is.num_faces() == 0) return mask;
  detail::SurfaceMesh sm;
  if (const std::size_t skipped = detail::to_surface_mesh(mesh_is, sm); skipped > 0)
    throw InvalidInput("voxelize_mesh: " + std::to_string(skipped) +
                       " non-manifold faces (per-voxel method needs a closed manifold mesh)");
  const CGAL::Side_of_triangle_mesh<detail::SurfaceMesh, K> side(sm);
  (void)side(Point3(0, 0, 0));  // builds the tree before the parallel loop
  ProgressScope progress("voxelize", static_cast<std::uint64_t>(spec.dims[2]));
  tbb::parallel_for(tbb::blocked_range<int>(0, spec.dims[2]),
                    [&](const tbb::blocked_range<int>& r) {
                      for (int k = r.begin(); k != r.end(); ++k)
                        for (int j = 0; j < spec.dims[1]; ++j)
                          for (int i = 0; i < spec.dims[0]; ++i)
                            if (side(Point3(i, j, k)) != CGAL::ON_UNBOUNDED_SIDE)
                              mask.at({i, j, k}) = 1;
                      progress.advance(r.size());
                    });
  return mask;
}

}  // namespace

namespace detail {
Grid3<std::uint8_t> stab_mesh(const TriangleMesh& mesh_is, const GridSpec& spec) {
  return stab_all(mesh_is, spec);
}
Grid3<std::uint8_t> per_voxel_mesh(const TriangleMesh& mesh_is, const GridSpec& spec) {
  return per_voxel(mesh_is, spec);
}
}  // namespace detail

}  // namespace vox
