// SPDX-License-Identifier: GPL-3.0-or-later
// OpenMesh's job in libvox (vox/mesh/remesh.hpp; docs/design-notes.md, "OpenMesh"): the one
// translation unit that includes OpenMesh. Its half-edge structure walks the fans of corner
// normals (`true:phong`), and its Tools do Loop subdivision (LoopT) and quadric decimation
// (DecimaterT + ModQuadricT + ModNormalFlippingT) for the mesh families of `vox mesh` and the
// configs' `subdivide` / `decimate` keys.
//
// OpenMesh's readers and writers (OpenMesh/Core/IO) stay unused, for the reasons
// libvox/src/mesh/mesh_io.cpp gives (measured on OpenMesh 9): PLY and STL coordinates read as
// float, truncated files accepted silently, and vertices duplicated at non-manifold edges, which
// would hide the defects vox::validate must report. Meshes come in and go out as
// vox::TriangleMesh through libvox's own strict parsers; this file only converts in memory, and
// refuses (with validate's one-line defect list) what a half-edge structure cannot hold.
#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>
#include <OpenMesh/Tools/Decimater/DecimaterT.hh>
#include <OpenMesh/Tools/Decimater/ModNormalFlippingT.hh>
#include <OpenMesh/Tools/Decimater/ModQuadricT.hh>
#include <OpenMesh/Tools/Subdivider/Uniform/LoopT.hh>

#include <array>
#include <cmath>
#include <cstddef>
#include <string>
#include <vector>

#include "vox/core/error.hpp"
#include "vox/mesh/mesh.hpp"
#include "vox/mesh/remesh.hpp"

namespace vox {
namespace {

/// Double coordinates (libvox's meshes are double; OpenMesh's default is float).
struct Traits : OpenMesh::DefaultTraits {
  using Point = OpenMesh::Vec3d;
  using Normal = OpenMesh::Vec3d;
  VertexAttributes(OpenMesh::Attributes::Status);
  EdgeAttributes(OpenMesh::Attributes::Status);
  HalfedgeAttributes(OpenMesh::Attributes::PrevHalfedge);
  FaceAttributes(OpenMesh::Attributes::Status | OpenMesh::Attributes::Normal);
};
using OmMesh = OpenMesh::TriMesh_ArrayKernelT<Traits>;

Vec3 vec(const OpenMesh::Vec3d& p) {
  return Vec3(p[0], p[1], p[2]);
}

bool has_repeated_vertex(const TriangleMesh& m, std::size_t f) {
  const auto r = static_cast<Eigen::Index>(f);
  return m.F(r, 0) == m.F(r, 1) || m.F(r, 1) == m.F(r, 2) || m.F(r, 0) == m.F(r, 2);
}

/// The input checks shared by every function: validate (self-intersections when asked, for the
/// result check), then what a half-edge structure needs. Faces with a repeated vertex are
/// refused unless `skip_repeated` (corner_normals leaves them out).
MeshReport check_input(const TriangleMesh& m, const std::string& who, bool self_intersections,
                       bool skip_repeated) {
  if (m.V.cols() != 3 || m.F.cols() != 3)
    throw InvalidInput(who + ": not a #V×3 / #F×3 triangle mesh");
  const MeshReport rep = validate(m, ValidateOptions{.self_intersections = self_intersections});
  std::size_t repeated = 0;
  for (std::size_t f = 0; f < m.num_faces(); ++f) repeated += has_repeated_vertex(m, f);
  if (rep.faces == 0 || !rep.is_manifold() || !rep.is_oriented() || rep.duplicate_faces ||
      rep.nonfinite_vertices || (repeated && !skip_repeated))
    throw InvalidInput(who + ": " + rep.defects() +
                       " (OpenMesh's half-edge structure needs a manifold, consistently oriented "
                       "mesh of finite triangles with three distinct vertices)");
  return rep;
}

/// The mesh as an OpenMesh mesh, vertices and faces in order; faces with a repeated vertex are
/// left out (handle invalid in `faces`).
OmMesh to_openmesh(const TriangleMesh& m, const std::string& who,
                   std::vector<OmMesh::FaceHandle>* faces = nullptr) {
  OmMesh om;
  std::vector<OmMesh::VertexHandle> vh(m.num_vertices());
  for (std::size_t v = 0; v < vh.size(); ++v) {
    const auto r = static_cast<Eigen::Index>(v);
    vh[v] = om.add_vertex(OmMesh::Point(m.V(r, 0), m.V(r, 1), m.V(r, 2)));
  }
  if (faces) faces->assign(m.num_faces(), OmMesh::FaceHandle());
  for (std::size_t f = 0; f < m.num_faces(); ++f) {
    if (has_repeated_vertex(m, f)) continue;
    const auto r = static_cast<Eigen::Index>(f);
    const OmMesh::FaceHandle fh = om.add_face(vh[m.F(r, 0)], vh[m.F(r, 1)], vh[m.F(r, 2)]);
    if (!fh.is_valid())  // validate() refuses every case we know of; kept as a guard
      throw InvalidInput(who + ": face " + std::to_string(f) +
                         " cannot be added to OpenMesh's half-edge structure");
    if (faces) (*faces)[f] = fh;
  }
  return om;
}

TriangleMesh from_openmesh(const OmMesh& om) {
  TriangleMesh m;
  m.V.resize(static_cast<Eigen::Index>(om.n_vertices()), 3);
  for (const auto v : om.vertices()) {
    const auto& p = om.point(v);
    for (int a = 0; a < 3; ++a) m.V(v.idx(), a) = p[a];
  }
  m.F.resize(static_cast<Eigen::Index>(om.n_faces()), 3);
  for (const auto f : om.faces()) {
    int i = 0;
    for (const auto v : om.fv_range(f)) m.F(f.idx(), i++) = v.idx();
  }
  return m;
}

/// The result may not have a refused defect the input did not have.
void check_result(const MeshReport& in, const TriangleMesh& out, const std::string& who) {
  const MeshReport r =
      validate(out, ValidateOptions{.self_intersections = in.self_intersections_checked});
  const bool broken = (in.is_closed() && !r.is_closed()) || !r.is_manifold() || !r.is_oriented() ||
                      r.duplicate_faces || r.nonfinite_vertices || r.faces == 0 ||
                      (in.self_intersections == 0 && r.self_intersections);
  if (broken)
    throw InvalidInput(who + ": the result is " + r.defects() + " (the input was " + in.defects() +
                       ")");
}

}  // namespace

TriangleMesh subdivide_loop(const TriangleMesh& mesh, int iterations, const std::string& name) {
  const std::string who = "subdivide_loop: mesh '" + name + "'";
  if (iterations < 0 || iterations > 8)
    throw InvalidInput(who + ": " + std::to_string(iterations) + " iterations (expected 0..8)");
  const MeshReport in = check_input(mesh, who, true, false);
  if (iterations == 0) return mesh;
  std::size_t faces = mesh.num_faces();
  for (int k = 0; k < iterations; ++k) {
    faces *= 4;
    if (faces > kMaxRemeshFaces)
      throw InvalidInput(who + ": " + std::to_string(iterations) + " iterations would make " +
                         std::to_string(mesh.num_faces()) + "·4^" + std::to_string(iterations) +
                         " faces (at most " + std::to_string(kMaxRemeshFaces) + ")");
  }
  OmMesh om = to_openmesh(mesh, who);
  OpenMesh::Subdivider::Uniform::LoopT<OmMesh> loop;
  if (!loop.attach(om) || !loop(static_cast<std::size_t>(iterations)))
    throw InvalidInput(who + ": OpenMesh's Loop subdivider refused the mesh");
  loop.detach();
  TriangleMesh out = from_openmesh(om);
  check_result(in, out, who + " after " + std::to_string(iterations) + " Loop iterations");
  return out;
}

TriangleMesh decimate_quadric(const TriangleMesh& mesh, std::size_t target_faces,
                              const std::string& name) {
  const std::string who =
      "decimate_quadric: mesh '" + name + "' to " + std::to_string(target_faces) + " faces";
  if (target_faces < 4)
    throw InvalidInput(who + ": the target must be at least 4 faces (a tetrahedron)");
  const MeshReport in = check_input(mesh, who, true, false);
  if (mesh.num_faces() <= target_faces) return mesh;
  OmMesh om = to_openmesh(mesh, who);
  om.update_face_normals();  // ModNormalFlippingT compares against them
  using Decimater = OpenMesh::Decimater::DecimaterT<OmMesh>;
  Decimater dec(om);
  OpenMesh::Decimater::ModQuadricT<OmMesh>::Handle quadric;
  OpenMesh::Decimater::ModNormalFlippingT<OmMesh>::Handle flipping;
  dec.add(quadric);
  dec.module(quadric).unset_max_err();  // priority only: collapse until the target
  dec.add(flipping);                    // binary: no face normal turns by more than 90°
  if (!dec.initialize()) throw InvalidInput(who + ": OpenMesh's decimater did not initialize");
  dec.decimate_to_faces(0, target_faces);
  om.garbage_collection();
  TriangleMesh out = from_openmesh(om);
  check_result(in, out, who);
  return out;
}

std::vector<std::array<Vec3, 3>> corner_normals(const TriangleMesh& mesh, double crease_degrees,
                                                const std::string& name) {
  const std::string who = "mesh '" + name + "'";
  if (!(crease_degrees >= 0 && crease_degrees <= 180))
    throw InvalidInput(who + ": crease angle " + std::to_string(crease_degrees) +
                       " degrees (expected 0..180)");
  check_input(mesh, who, false, true);
  std::vector<OmMesh::FaceHandle> fh;
  const OmMesh om = to_openmesh(mesh, who, &fh);

  // Unit face normals (zero for a zero-area face), by OpenMesh face index.
  std::vector<Vec3> fn(om.n_faces(), Vec3::Zero());
  for (const auto f : om.faces()) {
    auto h = om.halfedge_handle(f);
    const Vec3 a = vec(om.point(om.from_vertex_handle(h)));
    const Vec3 b = vec(om.point(om.to_vertex_handle(h)));
    const Vec3 c = vec(om.point(om.to_vertex_handle(om.next_halfedge_handle(h))));
    const Vec3 cr = (b - a).cross(c - a);
    const double len = cr.norm();
    if (len > 0) fn[f.idx()] = cr / len;
  }
  // Angle of the face of h at the vertex h points to (atan2, as TrueNormals' pseudo-normals).
  auto angle = [&](OmMesh::HalfedgeHandle h) {
    const Vec3 p = vec(om.point(om.to_vertex_handle(h)));
    const Vec3 e1 = vec(om.point(om.from_vertex_handle(h))) - p;
    const Vec3 e2 = vec(om.point(om.to_vertex_handle(om.next_halfedge_handle(h)))) - p;
    return std::atan2(e1.cross(e2).norm(), e1.dot(e2));
  };
  const double cos_crease = std::cos(crease_degrees * M_PI / 180.0);
  // A crease between faces a and b (zero-area faces never stop the walk).
  auto crease = [&](int a, int b) {
    return fn[a] != Vec3::Zero() && fn[b] != Vec3::Zero() && fn[a].dot(fn[b]) < cos_crease;
  };

  std::vector<std::array<Vec3, 3>> out(mesh.num_faces(),
                                       {Vec3::Zero(), Vec3::Zero(), Vec3::Zero()});
  for (std::size_t f = 0; f < mesh.num_faces(); ++f) {
    if (!fh[f].is_valid()) continue;
    for (const auto start : om.fh_range(fh[f])) {
      // start points into the corner's vertex v; walk the fan of v both ways from f.
      const int f0 = om.face_handle(start).idx();
      Vec3 sum = angle(start) * fn[f0];
      const std::size_t limit = om.valence(om.to_vertex_handle(start)) + 1;
      // One way: across the edge leaving v in the current face (next(h)).
      OmMesh::HalfedgeHandle h = start;
      bool closed = false;
      for (std::size_t step = 0; step < limit; ++step) {
        const auto o = om.opposite_halfedge_handle(om.next_halfedge_handle(h));
        if (om.is_boundary(o) || crease(om.face_handle(h).idx(), om.face_handle(o).idx())) break;
        if (o == start) {
          closed = true;
          break;
        }
        sum += angle(o) * fn[om.face_handle(o).idx()];
        h = o;
      }
      // The other way, unless the fan closed: across the edge entering v (h itself).
      h = start;
      for (std::size_t step = 0; !closed && step < limit; ++step) {
        const auto o = om.opposite_halfedge_handle(h);
        if (om.is_boundary(o)) break;
        const auto in = om.prev_halfedge_handle(o);  // into v, in the neighbour face
        if (crease(om.face_handle(h).idx(), om.face_handle(in).idx()) || in == start) break;
        sum += angle(in) * fn[om.face_handle(in).idx()];
        h = in;
      }
      // The corner of face f at v: its index in the row F(f, ·).
      const int v = om.to_vertex_handle(start).idx();
      const auto r = static_cast<Eigen::Index>(f);
      const int i = mesh.F(r, 0) == v ? 0 : (mesh.F(r, 1) == v ? 1 : 2);
      const double len = sum.norm();
      out[f][i] = len > 0 ? Vec3(sum / len) : fn[f0];
    }
  }
  return out;
}

}  // namespace vox
