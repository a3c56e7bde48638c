// SPDX-License-Identifier: GPL-3.0-or-later
// voxelize_mesh: exact column stabbing with a CGAL AABB tree, and the per-voxel
// Side_of_triangle_mesh oracle. The only CGAL translation unit of the voxelize module.
#include <CGAL/Side_of_triangle_mesh.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <string>
#include <vector>

#include "detail/cgal_types.hpp"
#include "vox/voxelize/voxelize.hpp"

namespace vox {
namespace {

using detail::K;
using detail::Point2;
using detail::Point3;
using detail::Triangle3;
using detail::TriangleList;
using detail::TriangleTree;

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

/// The mesh in index space: p_is = (p_ws − origin) / h, in double (the contract of
/// voxelize_mesh; both methods see exactly these coordinates).
TriangleMesh to_index_space(const TriangleMesh& mesh, const GridSpec& spec) {
  TriangleMesh out;
  out.F = mesh.F;
  out.V.resize(mesh.V.rows(), 3);
  for (Eigen::Index v = 0; v < mesh.V.rows(); ++v)
    for (int a = 0; a < 3; ++a) out.V(v, a) = (mesh.V(v, a) - spec.origin[a]) / spec.h;
  return out;
}

int sign_of(CGAL::Orientation o) {
  return static_cast<int>(o);
}

/// An integral double as int, saturated far beyond any grid (no overflow for far-away meshes).
int to_int(double v) {
  return static_cast<int>(std::clamp(v, -1e9, 1e9));
}

/// Sign of the edge orientation orient(a, b, p) for the perturbed point
/// p = (j + ε, k + ε²) (y, z coordinates), ε → 0⁺. `exact` is the unperturbed sign. The
/// first-order term is −(b.z − a.z), the second-order term (b.y − a.y); both are exact
/// comparisons of doubles. \pre a ≠ b.
int perturbed_edge_sign(const Point2& a, const Point2& b, int exact) {
  if (exact != 0) return exact;
  if (b.y() != a.y()) return b.y() < a.y() ? 1 : -1;  // sign(−(b.z − a.z)), z stored in y()
  return b.x() > a.x() ? 1 : -1;                      // sign(b.y − a.y), y stored in x()
}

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
    m_jlo = to_int(std::ceil(bb.ymin()));
    m_jhi = to_int(std::floor(bb.ymax()));
    m_klo = to_int(std::ceil(bb.zmin()));
    m_khi = to_int(std::floor(bb.zmax()));
  }

  bool empty() const { return m_triangles.empty(); }
  /// Columns (j, k) that can meet a triangle: j ∈ [jlo, jhi], k ∈ [klo, khi].
  int jlo() const { return m_jlo; }
  int jhi() const { return m_jhi; }
  int klo() const { return m_klo; }
  int khi() const { return m_khi; }

  struct Crossing {
    int first_after;  ///< first voxel i strictly beyond the crossing
    int winding;      ///< +1 entering, −1 leaving (ray in +x)
    bool operator<(const Crossing& o) const { return first_after < o.first_after; }
  };
  struct Scratch {
    std::vector<const Triangle3*> slice;     // triangles meeting the plane z = k
    std::vector<std::array<int, 2>> jrange;  // their column range [ja, jb]
    std::vector<std::size_t> offsets;        // column j's candidates: items[offsets[j − jlo] ..)
    std::vector<const Triangle3*> items;
    std::vector<Crossing> crossings;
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
  void stab(int j, int k, const Triangle3* const* first, const Triangle3* const* last,
            std::uint8_t* row, Scratch& s) const {
    s.crossings.clear();
    const Point2 p(j, k);
    for (; first != last; ++first) {
      const Triangle3& t = **first;
      const Point3 &A = t[0], &B = t[1], &C = t[2];
      const Point2 a(A.y(), A.z()), b(B.y(), B.z()), c(C.y(), C.z());
      const int o = sign_of(CGAL::orientation(a, b, c));  // = sign of the normal's x
      if (o == 0) {
        degenerate_projection(t, a, b, c, p, j, k, row);
        continue;
      }
      const int e0 = sign_of(CGAL::orientation(a, b, p));
      const int e1 = sign_of(CGAL::orientation(b, c, p));
      const int e2 = sign_of(CGAL::orientation(c, a, p));
      if (e0 == -o || e1 == -o || e2 == -o) continue;  // (j, k) outside the closed projection
      const bool crosses = perturbed_edge_sign(a, b, e0) == o &&
                           perturbed_edge_sign(b, c, e1) == o && perturbed_edge_sign(c, a, e2) == o;
      const int first_after = locate(t, o, j, k, row);
      // Entering crossing (normal x < 0) counts +1 for a ray travelling in +x.
      if (crosses) s.crossings.push_back({first_after, -o});
    }
    // Voxel i's winding number is the sum over crossings with first_after ≤ i.
    std::sort(s.crossings.begin(), s.crossings.end());
    int w = 0, from = 0;
    for (const Crossing& x : s.crossings) {
      if (w != 0) std::fill(row + from, row + x.first_after, std::uint8_t{1});
      w += x.winding;
      from = x.first_after;
    }
    if (w != 0) std::fill(row + from, row + m_nx, std::uint8_t{1});
  }

  /// Smallest i ∈ [0, nx] with centre (i, j, k) strictly beyond the plane crossing x_t of t
  /// along the column (nx if none). Marks row[i] when centre i lies exactly on t.
  /// Exact: sign(i − x_t) = orient3d(A, B, C, (i, j, k)) · o. The plane gives a guess, a
  /// monotone walk with exact predicates corrects it (usually two evaluations).
  int locate(const Triangle3& t, int o, int j, int k, std::uint8_t* row) const {
    const Point3 &A = t[0], &B = t[1], &C = t[2];
    const auto side = [&](int i) {
      return sign_of(CGAL::orientation(A, B, C, Point3(i, j, k))) * o;
    };
    const double ux = B.x() - A.x(), uy = B.y() - A.y(), uz = B.z() - A.z();
    const double vx = C.x() - A.x(), vy = C.y() - A.y(), vz = C.z() - A.z();
    const double nx = uy * vz - uz * vy, ny = uz * vx - ux * vz, nz = ux * vy - uy * vx;
    const double xmin = std::min({A.x(), B.x(), C.x()});
    const double xmax = std::max({A.x(), B.x(), C.x()});
    double x = A.x() - (ny * (j - A.y()) + nz * (k - A.z())) / nx;
    if (!(x >= xmin)) x = xmin;  // also catches NaN
    if (x > xmax) x = xmax;
    int s = static_cast<int>(std::clamp(std::floor(x) + 1.0, 0.0, static_cast<double>(m_nx)));
    bool moved_down = false;
    while (s > 0) {
      const int r = side(s - 1);
      if (r > 0) {
        --s;
        moved_down = true;
      } else {
        if (r == 0) row[s - 1] = 1;  // centre on the closed triangle
        break;
      }
    }
    if (!moved_down) {
      while (s < m_nx) {
        const int r = side(s);
        if (r > 0) break;
        if (r == 0) row[s] = 1;
        ++s;
      }
    }
    return s;
  }

  /// A triangle whose (y, z) projection has zero area contains the x direction: it adds
  /// nothing to the winding number, but centres of the column may lie on it (e.g. a box face
  /// in the plane y = j). Test each centre within its x extent exactly.
  void degenerate_projection(const Triangle3& t, const Point2& a, const Point2& b, const Point2& c,
                             const Point2& p, int j, int k, std::uint8_t* row) const {
    // The projection is a segment (a point would mean a degenerate 3D triangle); (j, k) must
    // lie on its line (the caller checked the box).
    const Point2& q = a != b ? b : c;
    if (CGAL::orientation(a, q, p) != CGAL::COLLINEAR) return;
    const double xmin = std::min({t[0].x(), t[1].x(), t[2].x()});
    const double xmax = std::max({t[0].x(), t[1].x(), t[2].x()});
    const int ilo = static_cast<int>(std::clamp(std::ceil(xmin), 0.0, double(m_nx)));
    const int ihi = static_cast<int>(std::clamp(std::floor(xmax), -1.0, double(m_nx - 1)));
    for (int i = ilo; i <= ihi; ++i)
      if (!row[i] && t.has_on(Point3(i, j, k))) row[i] = 1;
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
  tbb::parallel_for(tbb::blocked_range<int>(klo, khi + 1), [&](const tbb::blocked_range<int>& r) {
    Stabber::Scratch scratch;
    for (int k = r.begin(); k != r.end(); ++k)
      stabber.stab_slice(k, jlo, jhi, &mask.at({0, 0, k}), scratch);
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
  tbb::parallel_for(tbb::blocked_range<int>(0, spec.dims[2]),
                    [&](const tbb::blocked_range<int>& r) {
                      for (int k = r.begin(); k != r.end(); ++k)
                        for (int j = 0; j < spec.dims[1]; ++j)
                          for (int i = 0; i < spec.dims[0]; ++i)
                            if (side(Point3(i, j, k)) != CGAL::ON_UNBOUNDED_SIDE)
                              mask.at({i, j, k}) = 1;
                    });
  return mask;
}

}  // namespace

Grid3<std::uint8_t> voxelize_mesh(const TriangleMesh& mesh, const GridSpec& spec,
                                  VoxelizeMethod method) {
  if (!(spec.h > 0.0) || !std::isfinite(spec.h) || !spec.origin.allFinite())
    throw InvalidInput("voxelize_mesh: grid needs a finite voxel size h > 0 and a finite origin");
  if (spec.dims[0] < 0 || spec.dims[1] < 0 || spec.dims[2] < 0)
    throw InvalidInput("voxelize_mesh: negative grid dimensions");
  check_mesh(mesh);
  const TriangleMesh mesh_is = to_index_space(mesh, spec);
  if (spec.size() == 0) return Grid3<std::uint8_t>(spec, 0);
  switch (method) {
    case VoxelizeMethod::Stabbing:
      return stab_all(mesh_is, spec);
    case VoxelizeMethod::PerVoxel:
      return per_voxel(mesh_is, spec);
  }
  throw InvalidInput("voxelize_mesh: unknown method");
}

}  // namespace vox
