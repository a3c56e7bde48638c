// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Shared by the reference walk (visibility.cpp) and the fast path (fast.cpp): the same input
// checks, the reference entry point and the same floating-point expression for the half-space test,
// so that both paths take bit-identical decisions.

#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include "vox/visibility/visibility.hpp"

namespace vox::detail {

inline void check_inputs(const SurfacePoints& points, const std::vector<Vec3>& normals,
                         const VisibilityOptions& options) {
  if (normals.size() != points.size())
    throw InvalidInput("visibility: " + std::to_string(normals.size()) + " normals for " +
                       std::to_string(points.size()) + " surface points");
  if (!(options.parallel_eps >= 0.0)) throw InvalidInput("visibility: parallel_eps must be >= 0");
}

/// Sect. 3.3-3.4: plane T contains the projection ray r̃_p and is orthogonal to the plane
/// spanned by r̃_p and N_q; its normal in that plane is N⊥. q occludes p unless p's projection
/// ray passes strictly on the outer side of q's local surface, i.e. unless q − p lies strictly
/// on the side opposite to N⊥.
inline bool halfspace_occludes(const Vec3& nq, const Vec3& r, Coord q, Coord p, double eps2) {
  const Vec3 nperp = nq - nq.dot(r) * r;
  return nperp.squaredNorm() <= eps2 || nperp.dot((q - p).vec()) >= 0.0;
}

/// Every voxel whose closed cube contains the perspective centre c_is (index space), or none
/// when c lies outside the grid's closed box [-1, dims]; `object_at(q)` returns a non-empty
/// description (for the message) when q is an object voxel. \throws InvalidInput.
template <class ObjectAt>
void check_camera_with(const GridSpec& spec, const Camera& camera, const ObjectAt& object_at) {
  if (!camera.is_perspective()) return;
  const Vec3 c_is = spec.index(camera.centre());
  if (!c_is.allFinite()) throw InvalidInput("camera centre is not finite");
  // The centre lies in the closed cube of voxel round(c_is); it must not be an object voxel
  // (nor on the boundary of one: check every voxel whose closed cube contains c).
  for (int a = 0; a < 3; ++a)
    if (c_is[a] < -1.0 || c_is[a] > spec.dims[a]) return;  // outside the grid
  Coord lo{}, hi{};
  for (int a = 0; a < 3; ++a) {
    lo[a] = static_cast<int>(std::ceil(c_is[a] - 0.5));
    hi[a] = static_cast<int>(std::floor(c_is[a] + 0.5));
  }
  for (int k = lo.k; k <= hi.k; ++k)
    for (int j = lo.j; j <= hi.j; ++j)
      for (int i = lo.i; i <= hi.i; ++i) {
        const Coord q{i, j, k};
        if (!spec.contains(q)) continue;
        if (const std::string what = object_at(q); !what.empty()) {
          std::ostringstream msg;
          msg << "camera centre (" << camera.centre().x() << "," << camera.centre().y() << ","
              << camera.centre().z() << ") lies inside " << what << " (voxel " << i << "," << j
              << "," << k << ")";
          throw InvalidInput(msg.str());
        }
      }
}

/// compute_visibility with options.reference (visibility.cpp): point_visibility for every
/// point, parallel over points.
std::vector<PointVisibility> reference_visibility(const ClassifiedScene& scene,
                                                  const SurfacePoints& points,
                                                  const std::vector<Vec3>& normals,
                                                  const Camera& camera,
                                                  const VisibilityOptions& options);

/// The reference is only there for a ClassifiedScene. \throws InvalidInput otherwise.
inline void check_no_reference(const VisibilityOptions& options, const char* form) {
  if (options.reference)
    throw InvalidInput(std::string("visibility: the reference walk needs a ClassifiedScene, not ") +
                       form);
}

inline void check_camera(const ClassifiedScene& scene, const Camera& camera) {
  check_camera_with(scene.spec(), camera, [&](Coord q) -> std::string {
    const ObjectId id = scene.scene.ids.at(q);
    return id != 0 ? "object " + std::to_string(id) : std::string();
  });
}

}  // namespace vox::detail
