// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// \file Private (CGAL): the exact decision of one (triangle, column) pair, shared by the AABB
/// column stabbing and the triangle rasterizer, so that both make the same decision for every
/// pair and hence the same voxels. Index space: column (j, k) is the line {(x, j, k)}, voxel
/// centres lie at integer x.
///
/// Rules (docs/design-notes.md, Voxelization): the query point (j, k) is perturbed
/// symbolically to (j + ε, k + ε²), so that a column through an edge or vertex of the
/// projection is crossed by exactly one triangle per sheet; centres lying on a triangle (closed
/// set) are marked, also on triangles whose (y, z) projection is a segment.

#include <algorithm>
#include <cmath>

#include "detail/cgal_types.hpp"

namespace vox::detail {

inline int sign_of(CGAL::Orientation o) {
  return static_cast<int>(o);
}

/// An integral double as int, saturated far beyond any grid (no overflow for far-away meshes).
inline int to_int(double v) {
  return static_cast<int>(std::clamp(v, -1e9, 1e9));
}

/// Sign of the edge orientation orient(a, b, p) for the perturbed point
/// p = (j + ε, k + ε²) (y, z coordinates), ε → 0⁺. `exact` is the unperturbed sign. The
/// first-order term is −(b.z − a.z), the second-order term (b.y − a.y); both are exact
/// comparisons of doubles. \pre a ≠ b.
inline int perturbed_edge_sign(const Point2& a, const Point2& b, int exact) {
  if (exact != 0) return exact;
  if (b.y() != a.y()) return b.y() < a.y() ? 1 : -1;  // sign(−(b.z − a.z)), z stored in y()
  return b.x() > a.x() ? 1 : -1;                      // sign(b.y − a.y), y stored in x()
}

/// Columns a triangle can meet: j ∈ [jlo, jhi], k ∈ [klo, khi] (exact: integer j lies in the
/// closed y range iff ceil(ymin) ≤ j ≤ floor(ymax)); saturated, not clamped to a grid.
struct ColumnBox {
  int jlo, jhi, klo, khi;
};
inline ColumnBox column_box(const Triangle3& t) {
  return {to_int(std::ceil(std::min({t[0].y(), t[1].y(), t[2].y()}))),
          to_int(std::floor(std::max({t[0].y(), t[1].y(), t[2].y()}))),
          to_int(std::ceil(std::min({t[0].z(), t[1].z(), t[2].z()}))),
          to_int(std::floor(std::max({t[0].z(), t[1].z(), t[2].z()})))};
}

/// One crossing of a column by a triangle sheet.
struct Crossing {
  int first_after;  ///< first voxel i strictly beyond the crossing (nx if none)
  int winding;      ///< +1 entering, −1 leaving (ray in +x)
  bool operator<(const Crossing& o) const { return first_after < o.first_after; }
};

/// Smallest i ∈ [0, nx] with centre (i, j, k) strictly beyond the plane crossing x_t of t
/// along the column (nx if none). Calls mark(i) when centre i lies exactly on t.
/// Exact: sign(i − x_t) = orient3d(A, B, C, (i, j, k)) · o. The plane gives a guess, a
/// monotone walk with exact predicates corrects it (usually two evaluations).
template <class Mark>
int locate(const Triangle3& t, int o, int j, int k, int nx, Mark&& mark) {
  const Point3 &A = t[0], &B = t[1], &C = t[2];
  const auto side = [&](int i) { return sign_of(CGAL::orientation(A, B, C, Point3(i, j, k))) * o; };
  const double ux = B.x() - A.x(), uy = B.y() - A.y(), uz = B.z() - A.z();
  const double vx = C.x() - A.x(), vy = C.y() - A.y(), vz = C.z() - A.z();
  const double n_x = uy * vz - uz * vy, n_y = uz * vx - ux * vz, n_z = ux * vy - uy * vx;
  const double xmin = std::min({A.x(), B.x(), C.x()});
  const double xmax = std::max({A.x(), B.x(), C.x()});
  double x = A.x() - (n_y * (j - A.y()) + n_z * (k - A.z())) / n_x;
  if (!(x >= xmin)) x = xmin;  // also catches NaN
  if (x > xmax) x = xmax;
  int s = static_cast<int>(std::clamp(std::floor(x) + 1.0, 0.0, static_cast<double>(nx)));
  bool moved_down = false;
  while (s > 0) {
    const int r = side(s - 1);
    if (r > 0) {
      --s;
      moved_down = true;
    } else {
      if (r == 0) mark(s - 1);  // centre on the closed triangle
      break;
    }
  }
  if (!moved_down) {
    while (s < nx) {
      const int r = side(s);
      if (r > 0) break;
      if (r == 0) mark(s);
      ++s;
    }
  }
  return s;
}

/// A triangle whose (y, z) projection has zero area contains the x direction: it adds
/// nothing to the winding number, but centres of the column may lie on it (e.g. a box face
/// in the plane y = j). Test each centre within its x extent exactly.
template <class Mark>
void degenerate_projection(const Triangle3& t, const Point2& a, const Point2& b, const Point2& c,
                           const Point2& p, int j, int k, int nx, Mark&& mark) {
  // The projection is a segment (a point would mean a degenerate 3D triangle); (j, k) must
  // lie on its line (the caller checked the box).
  const Point2& q = a != b ? b : c;
  if (CGAL::orientation(a, q, p) != CGAL::COLLINEAR) return;
  const double xmin = std::min({t[0].x(), t[1].x(), t[2].x()});
  const double xmax = std::max({t[0].x(), t[1].x(), t[2].x()});
  const int ilo = static_cast<int>(std::clamp(std::ceil(xmin), 0.0, double(nx)));
  const int ihi = static_cast<int>(std::clamp(std::floor(xmax), -1.0, double(nx - 1)));
  for (int i = ilo; i <= ihi; ++i)
    if (t.has_on(Point3(i, j, k))) mark(i);
}

/// The decision for triangle t and column (j, k), where (j, k) lies in t's closed (y, z) box:
/// marks the centres of the column on t (mark(i), i ∈ [0, nx)) and returns true with *out set
/// when the perturbed column crosses t's sheet. \pre t is not degenerate (not collinear).
template <class Mark>
bool decide_column(const Triangle3& t, int j, int k, int nx, Mark&& mark, Crossing* out) {
  const Point2 p(j, k);
  const Point3 &A = t[0], &B = t[1], &C = t[2];
  const Point2 a(A.y(), A.z()), b(B.y(), B.z()), c(C.y(), C.z());
  const int o = sign_of(CGAL::orientation(a, b, c));  // = sign of the normal's x
  if (o == 0) {
    degenerate_projection(t, a, b, c, p, j, k, nx, mark);
    return false;
  }
  const int e0 = sign_of(CGAL::orientation(a, b, p));
  const int e1 = sign_of(CGAL::orientation(b, c, p));
  const int e2 = sign_of(CGAL::orientation(c, a, p));
  if (e0 == -o || e1 == -o || e2 == -o) return false;  // (j, k) outside the closed projection
  const bool crosses = perturbed_edge_sign(a, b, e0) == o && perturbed_edge_sign(b, c, e1) == o &&
                       perturbed_edge_sign(c, a, e2) == o;
  const int first_after = locate(t, o, j, k, nx, mark);
  // Entering crossing (normal x < 0) counts +1 for a ray travelling in +x.
  if (crosses) *out = {first_after, -o};
  return crosses;
}

/// Winding fill of one column from its crossings: fill(from, to) for every maximal range of
/// voxels [from, to) ⊂ [0, nx) with a non-zero winding number. Sorts `crossings`.
template <class Fill>
void fill_by_winding(Crossing* first, Crossing* last, int nx, Fill&& fill) {
  std::sort(first, last);
  int w = 0, from = 0;
  for (; first != last; ++first) {
    if (w != 0 && first->first_after > from) fill(from, first->first_after);
    w += first->winding;
    from = first->first_after;
  }
  if (w != 0 && nx > from) fill(from, nx);
}

}  // namespace vox::detail
