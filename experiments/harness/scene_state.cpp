// SPDX-License-Identifier: GPL-3.0-or-later
#include "scene_state.hpp"

#include "text_util.hpp"
#include "vox/io/volume.hpp"
#include "vox/mesh/mesh.hpp"
#include "vox/mesh/primitive.hpp"
#include "vox/normals/normals.hpp"

namespace vox::harness {

using cli::Stopwatch;

namespace {

std::vector<SceneInput> scene_inputs(const SceneSpec& s) {
  std::vector<SceneInput> in;
  if (!s.builtin.empty()) {
    const auto prims = s.builtin == "paper:two-spheres" ? paper_two_spheres() : paper_two_cuboids();
    for (const auto& p : prims) in.push_back({p.name.empty() ? p.describe() : p.name, p});
    return in;
  }
  for (const auto& sol : s.solids) {
    if (sol.kind == SolidSpec::Kind::Mesh) {
      TriangleMesh mesh = read_mesh(sol.path);
      const MeshReport rep = validate(mesh);
      const bool open = !rep.is_closed() || !rep.is_manifold() || !rep.is_oriented() ||
                        rep.duplicate_faces || rep.self_intersections;
      if (open && !s.allow_open)
        throw InvalidInput(sol.path.string() + ": " + rep.defects() +
                           " (refused: set allow_open: true in the scene to voxelize it anyway)");
      Eigen::Affine3d A = Eigen::Affine3d::Identity();
      A.translate(sol.translate);
      A.rotate(sol.rotation);
      A.scale(sol.scale);
      in.push_back({sol.name, transformed(mesh, A)});
      continue;
    }
    const Vec3 c = sol.centre + sol.translate;
    Primitive p;
    switch (sol.kind) {
      case SolidSpec::Kind::Ball:
        p = make_ball(c, sol.size.x());
        break;
      case SolidSpec::Kind::Box:
        p = make_box(c, sol.size, sol.rotation);
        break;
      case SolidSpec::Kind::Ellipsoid:
        p = make_ellipsoid(c, sol.size, sol.rotation);
        break;
      case SolidSpec::Kind::Torus:
        p = make_torus(c, sol.size.x(), sol.size.y(), sol.rotation);
        break;
      default:
        p = make_cylinder(c, sol.size.x(), sol.size.y(), sol.rotation);
        break;
    }
    p.name = sol.name;
    in.push_back({sol.name, p});
  }
  return in;
}

}  // namespace

std::unique_ptr<SceneState> build_scene(const Config& cfg, const Cell& cell) {
  auto st = std::make_unique<SceneState>();
  const SceneSpec& spec = cfg.scene(cell.get("scene"));
  const Border border = cell.get("border") == "26" ? Border::TwentySix : Border::Six;
  Stopwatch sv;
  Scene scene;
  if (!spec.volume.empty()) {
    scene = read_volume(spec.volume).scene;
    if (scene.objects.empty())
      throw InvalidInput(spec.volume.string() + ": the volume has no object voxel");
    st->geometry.solid_of.assign(65536, -1);
  } else {
    const auto inputs = scene_inputs(spec);
    FitOptions fit;
    fit.padding = cfg.padding;
    if (cell.has("voxel_size"))
      fit.voxel_size = std::stod(cell.get("voxel_size"));
    else
      fit.resolution = std::stoi(cell.get("resolution"));
    const GridSpec g = fit_grid(bounds(inputs), fit);
    SceneOptions so;
    const std::string& comp = cell.get("components");
    so.components = comp == "keep-largest" ? ComponentPolicy::KeepLargest
                    : comp == "fail"       ? ComponentPolicy::Fail
                                           : ComponentPolicy::KeepAll;
    const std::string& method = cell.get("method");
    so.method = method == "per-voxel"  ? VoxelizeMethod::PerVoxel
                : method == "stabbing" ? VoxelizeMethod::Stabbing
                                       : VoxelizeMethod::Fast;
    auto v = voxelize_scene(inputs, g, so);
    scene = std::move(v.scene);
    st->geometry = SceneGeometry::from(inputs, v.report);
  }
  st->t_voxelize = sv.seconds();
  Stopwatch sc;
  st->scene = classify(std::move(scene), border);
  st->points = surface_points(st->scene);
  st->t_classify = sc.seconds();
  for (Label l : st->scene.labels.data()) st->inside += l == Label::Inside;
  return st;
}

const NormalsEntry& normals_of(SceneState& st, const std::string& name) {
  auto it = st.normals.find(name);
  if (it != st.normals.end()) return it->second;
  NormalsEntry e;
  Stopwatch sw;
  NormalStats stats;
  e.normals = estimate_normals(st.scene, st.points, NormalSpec::parse(name), &st.geometry, &stats);
  e.fallbacks = stats.fallbacks;
  e.seconds = sw.seconds();
  return st.normals.emplace(name, std::move(e)).first->second;
}

Camera make_camera(const CameraSpec& cs, const GridSpec& spec) {
  const Vec3 centre = spec.world(
      Vec3(0.5 * (spec.dims[0] - 1), 0.5 * (spec.dims[1] - 1), 0.5 * (spec.dims[2] - 1)));
  if (!cs.perspective) return Camera::orthographic(cs.vec, cs.up);
  if (cs.distance > 0) {
    const double half_diag = 0.5 * spec.h * Vec3(spec.dims[0], spec.dims[1], spec.dims[2]).norm();
    return Camera::perspective(centre + cs.distance * half_diag * cs.vec, centre, cs.up, cs.fov);
  }
  return Camera::perspective(cs.vec, cs.look_at.value_or(centre), cs.up, cs.fov);
}

DepthImage depth_image(SceneState& st, const std::string& reference, const Camera& cam,
                       const ImageFrame& frame) {
  if (reference == "mesh") return render_depth_mesh(*st.mesh_ref, cam, frame);
  return render_depth_cubes(st.scene.scene, cam, frame);
}

ExactEntry& exact_of(const Config& cfg, SceneState& st, const std::string& label,
                     const std::string& reference, const Camera& cam) {
  const std::string key = label + "|" + reference;
  auto it = st.exact.find(key);
  if (it != st.exact.end()) return it->second;
  Stopwatch sw;
  ExactEntry e;
  if (reference == "mesh") {
    if (!st.mesh_ref) {
      MeshReferenceOptions mo;
      mo.primitive_detail = cfg.mesh_detail;
      st.mesh_ref = std::make_unique<MeshReference>(st.geometry, mo);
    }
    e.flags = st.mesh_ref->exact_visible(st.scene, st.points, cam);
  } else {
    e.flags = cube_visible(st.scene, st.points, cam);
  }
  const ImageFrame frame = default_frame(st.scene.spec(), cam, cfg.metrics_pixels_per_voxel);
  e.image = depth_image(st, reference, cam, frame);
  if (cfg.coverage_refine > 1) {
    e.coverage = depth_image(st, reference, cam, frame.refined(cfg.coverage_refine));
    e.has_coverage = true;
  }
  e.seconds = sw.seconds();
  return st.exact.emplace(key, std::move(e)).first->second;
}

std::string scene_key(const Cell& c) {
  std::string k;
  for (const char* a : {"scene", "resolution", "voxel_size", "method", "components", "border"})
    if (c.has(a)) k += std::string(a) + "=" + c.get(a) + ";";
  return k;
}

}  // namespace vox::harness
