// SPDX-License-Identifier: GPL-3.0-or-later
// `vox mesh`: a member of a mesh family (vox/mesh/remesh.hpp, OpenMesh): quadric decimation to
// a face count, then Loop subdivision, written as OFF / OBJ / PLY. The input goes through the
// scene layer's mesh policy (load_mesh) and the result through the same validation.

#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "common.hpp"
#include "vox/mesh/mesh.hpp"
#include "vox/mesh/remesh.hpp"

namespace vox::cli {

Runner add_mesh(CLI::App& app) {
  auto* sub = app.add_subcommand(
      "mesh",
      "Decimate (quadric edge collapses) and/or Loop-subdivide a closed mesh, writing .off, "
      ".obj or .ply: one member of a tessellation family of the same surface");
  auto in = std::make_shared<std::string>();
  auto out = std::make_shared<std::string>();
  auto subdivide = std::make_shared<int>(0);
  auto decimate = std::make_shared<std::size_t>(0);
  auto policy = std::make_shared<MeshPolicy>();
  sub->add_option("IN", *in, "Mesh file (.off .obj .ply .stl): closed, manifold, oriented")
      ->required();
  sub->add_option("-o,--output", *out, "Output mesh (.off, .obj, .ply)")->required();
  sub->add_option("--decimate", *decimate,
                  "Quadric decimation down to FACES faces (FACES or FACES - 1 for a closed "
                  "mesh; a mesh with fewer faces is kept); done before --subdivide")
      ->check(int_range(4, static_cast<long long>(kMaxRemeshFaces)))
      ->type_name("FACES");
  sub->add_option("--subdivide", *subdivide,
                  "Loop subdivision steps (each splits every triangle in four; 0..8)")
      ->check(int_range(0, 8))
      ->type_name("N");
  // The flags the mesh policy's refusals name (the half-edge structure holds an open mesh; a
  // non-manifold one is still refused, by the remesh step).
  sub->add_flag("--allow-open", policy->allow_open,
                "Accept an open mesh (Loop subdivides its boundary by the curve rule; the "
                "result stays open)");
  sub->add_flag("--allow-self-intersections", policy->allow_self_intersections,
                "Accept a self-intersecting mesh");
  return [=]() {
    if (!mesh_format_from_extension(*in))
      throw UsageError("IN " + *in + ": not a mesh file (accepted: .off .obj .ply .stl)");
    check_output_path("--output", *out, {".off", ".obj", ".ply"});
    std::vector<std::string> notes;
    TriangleMesh m = load_mesh(*in, *policy, &notes);
    for (const auto& n : notes) std::printf("note: %s\n", n.c_str());
    std::printf("%s: %zu vertices, %zu faces\n", in->c_str(), m.num_vertices(), m.num_faces());
    if (*decimate > 0) {
      m = decimate_quadric(m, *decimate, *in);
      std::printf("decimated to %zu faces\n", m.num_faces());
    }
    if (*subdivide > 0) {
      m = subdivide_loop(m, *subdivide, *in);
      std::printf("subdivided %d times: %zu faces\n", *subdivide, m.num_faces());
    }
    write_mesh(*out, m);
    std::printf("wrote %s (%zu vertices, %zu faces)\n", out->c_str(), m.num_vertices(),
                m.num_faces());
    return 0;
  };
}

}  // namespace vox::cli
