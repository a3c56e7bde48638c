// SPDX-License-Identifier: GPL-3.0-or-later
// ExactReference (vox/scene/reference.hpp): the mesh or the cube reference behind one handle.
#include "vox/scene/reference.hpp"

#include <mutex>

#include "vox/core/error.hpp"
#include "vox/core/stopwatch.hpp"

namespace vox {

const char* to_string(ReferenceKind kind) {
  return kind == ReferenceKind::Mesh ? "mesh" : "cubes";
}

ReferenceKind parse_reference(const std::string& text) {
  if (text == "mesh") return ReferenceKind::Mesh;
  if (text == "cubes") return ReferenceKind::Cubes;
  throw InvalidInput("unknown exact reference '" + text + "' (expected mesh or cubes)");
}

struct ExactReference::Impl {
  // The scene's parts it reads (in the scene's heap state, so they stay put when the
  // LoadedScene is moved: LoadedScene::reference keeps references inside the scene).
  const GridSpec* spec = nullptr;
  const SurfacePoints* points = nullptr;
  const ClassifiedScene* dense = nullptr;  ///< cube reference only
  ReferenceKind kind = ReferenceKind::Mesh;
  std::unique_ptr<MeshReference> mesh;
  std::unique_ptr<CubeSolids> cubes;
  /// m(p) and N of the scene's points (mesh reference): camera-independent, so computed by the
  /// first view and read by every later one.
  std::once_flag closest_once;
  MeshReference::ClosestPoints closest;
};

ExactReference::ExactReference(const LoadedScene& scene, ReferenceKind kind,
                               const MeshReferenceOptions& options)
    : m_impl(std::make_unique<Impl>()) {
  Stopwatch sw;
  m_impl->spec = &scene.spec();
  m_impl->points = &scene.points();
  m_impl->kind = kind;
  if (kind == ReferenceKind::Mesh) {
    for (const auto& o : scene.objects())
      if (!scene.geometry().has_solid(o.id))
        throw InvalidInput(scene.description() + ": the mesh reference needs the source meshes " +
                           "or primitives (object " + std::to_string(o.id) +
                           " has none; use the cube reference for a volume file)");
    m_impl->mesh = std::make_unique<MeshReference>(scene.geometry(), options);
  } else {
    m_impl->dense = &scene.dense();
    m_impl->cubes = std::make_unique<CubeSolids>(m_impl->dense->scene);
  }
  scene.record("reference", sw.seconds());
}

ExactReference::~ExactReference() = default;
ExactReference::ExactReference(ExactReference&&) noexcept = default;
ExactReference& ExactReference::operator=(ExactReference&&) noexcept = default;

ReferenceKind ExactReference::kind() const {
  return m_impl->kind;
}

std::vector<std::uint8_t> ExactReference::visible(const Camera& camera) const {
  if (m_impl->mesh) {
    Impl& m = *m_impl;
    std::call_once(m.closest_once, [&] { m.closest = m.mesh->closest_points(*m.spec, *m.points); });
    return m.mesh->exact_visible(m.closest, camera);
  }
  return cube_visible(*m_impl->dense, *m_impl->points, camera);
}

DepthImage ExactReference::depth(const Camera& camera, const ImageFrame& frame) const {
  if (m_impl->mesh) return render_depth_mesh(*m_impl->mesh, camera, frame);
  return render_depth_cubes(m_impl->dense->scene, camera, frame);
}

const ExactSolids& ExactReference::solids() const {
  if (m_impl->mesh) return *m_impl->mesh;
  return *m_impl->cubes;
}

const MeshReference* ExactReference::mesh() const {
  return m_impl->mesh.get();
}

}  // namespace vox
