// SPDX-License-Identifier: GPL-3.0-or-later
// Example (a): one scene, one camera, the paper's decision and its error against an exact
// reference (docs/library.md walks through it).
//   scene_metrics [SOURCE [NORMALS]]
// SOURCE: a mesh file (OFF/OBJ/PLY/STL), a volume file or a built-in scene (default
// paper:two-spheres); NORMALS: true | zh | tw[:...] | pca[:r=R] | cd (default true, which
// needs the source solids: use tw for a volume file).

#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include "vox/metrics/metrics.hpp"
#include "vox/scene/load.hpp"
#include "vox/scene/reference.hpp"

int main(int argc, char** argv) try {
  const std::string source = argc > 1 ? argv[1] : "paper:two-spheres";
  const vox::NormalSpec normal_spec = vox::NormalSpec::parse(argc > 2 ? argv[2] : "true");

  // Validate, fit the grid (built-ins at their own resolution, meshes at 64 voxels along the
  // longest axis), voxelize into 6-connected objects, classify, list the surface points.
  const vox::LoadedScene scene = vox::load_scene({source});
  const vox::SurfacePoints& points = scene.points();  // the order of every per-point array
  const auto& dims = scene.spec().dims;
  std::printf("scene %s: %dx%dx%d voxels, %zu objects, %zu surface points\n",
              scene.description().c_str(), dims[0], dims[1], dims[2], scene.objects().size(),
              points.size());

  // One outward normal per surface point, then the decision for every point: the paper's
  // half-space criterion with 26-connected rays (VisibilityOptions' defaults), viewed
  // orthographically along -z (the viewer at +z).
  const std::vector<vox::Vec3> normals = scene.normals(normal_spec);
  const vox::Camera camera = vox::Camera::orthographic(vox::Vec3(0, 0, -1));
  const vox::VisibilityOptions options;
  const std::vector<vox::PointVisibility> visibility = scene.visibility(normals, camera, options);

  // The exact reference: the source solids when every object has one, else the union of the
  // closed voxel cubes (a volume file).
  bool solids = true;
  for (const vox::ObjectInfo& o : scene.objects()) solids &= scene.geometry().has_solid(o.id);
  const vox::ExactReference reference(
      scene, solids ? vox::ReferenceKind::Mesh : vox::ReferenceKind::Cubes);
  const std::vector<std::uint8_t> exact = reference.visible(camera);
  const vox::DepthImage depth = reference.depth(camera, vox::default_frame(scene.spec(), camera));

  // Every metric (confusion, intrusions, gaps, coverage); a few of them printed here.
  const vox::Metrics m = vox::compute_metrics(scene.dense(), points, visibility, exact, depth,
                                              reference.solids(), camera);
  const vox::Confusion& c = m.confusion.total;
  std::printf("normals %s, criterion %s, rays %s, reference %s\n", normal_spec.name().c_str(),
              options.criterion.name().c_str(), vox::to_string(options.rays).c_str(),
              vox::to_string(reference.kind()));
  std::printf("visible %zu\nexact_visible %zu\ntp %zu\nfp %zu\nfn %zu\n", m.visible,
              m.exact_visible, c.tp, c.fp, c.fn);
  std::printf("precision %.4f\nrecall %.4f\nuncovered_fn %zu\nintrusions %zu\ngaps %zu\n",
              c.precision(), c.recall(), m.uncovered_fn, m.intrusions, m.gaps);
  return 0;
} catch (const std::exception& e) {  // vox::Error: one line naming the file and the problem
  std::fprintf(stderr, "scene_metrics: %s\n", e.what());
  return 1;
}
