// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// \file One handle for the exact references (DESIGN.md, Exact references): the mesh reference
/// (the continuous solids) or the cube reference (the union of closed voxel cubes), chosen by
/// a value instead of an `if` at every use.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "vox/exact/exact.hpp"
#include "vox/scene/load.hpp"

namespace vox {

enum class ReferenceKind { Mesh, Cubes };
const char* to_string(ReferenceKind kind);               ///< "mesh", "cubes"
ReferenceKind parse_reference(const std::string& text);  ///< \throws InvalidInput

/// The exact reference of a loaded scene. Reads the scene's grid, points and dense form, so
/// the scene must outlive it (it may be moved meanwhile). Mesh: builds a MeshReference from
/// scene.geometry() (\throws InvalidInput when an object has no solid, e.g. a volume file).
/// Cubes: works on scene.dense(). The build is recorded as the scene's stage "reference".
/// Every const member may be called concurrently. LoadedScene::reference keeps one per kind
/// in the scene for the views that share it.
class ExactReference {
 public:
  ExactReference(const LoadedScene& scene, ReferenceKind kind,
                 const MeshReferenceOptions& options = {});
  ~ExactReference();
  ExactReference(ExactReference&&) noexcept;
  ExactReference& operator=(ExactReference&&) noexcept;

  ReferenceKind kind() const;
  /// 1 = exactly visible, per point of scene.points() (MeshReference::exact_visible or
  /// cube_visible). The mesh reference's camera-independent half (m(p) and N per point,
  /// MeshReference::closest_points) is computed by the first call and reused by the others
  /// (thread-safe), so each further view costs only the decisions and their shadow rays.
  std::vector<std::uint8_t> visible(const Camera& camera) const;
  /// Exact depth image (render_depth_mesh or render_depth_cubes).
  DepthImage depth(const Camera& camera, const ImageFrame& frame) const;
  /// The solids along segments (the intrusion metric).
  const ExactSolids& solids() const;
  /// The mesh reference, or null for the cube reference.
  const MeshReference* mesh() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> m_impl;
};

}  // namespace vox
