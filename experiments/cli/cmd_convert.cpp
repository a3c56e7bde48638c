// SPDX-License-Identifier: GPL-3.0-or-later
// `vox convert` (any scene source to any volume format) and `vox export` (the cube model's
// boundary faces as OFF / OBJ / PLY, coloured by object or by visibility state).

#include <algorithm>
#include <cstdio>
#include <memory>

#include "common.hpp"
#include "outputs.hpp"
#include "visible.hpp"
#include "vox/io/volume.hpp"
#include "vox/io/voxel_mesh.hpp"

namespace vox::cli {

Runner add_convert(CLI::App& app) {
  auto* sub = app.add_subcommand("convert",
                                 "Write a scene (volume, mesh or built-in) as .vol, .binvox, "
                                 ".nrrd, .vti or .raw (+.raw.json)");
  auto args = std::make_shared<SceneArgs>();
  auto out = std::make_shared<std::string>();
  auto compress = std::make_shared<bool>(false);
  auto labels = std::make_shared<std::string>("object-id");
  auto format = std::make_shared<std::string>();
  auto io = std::make_shared<std::vector<std::string>>();
  args->add_to(*sub, false);
  sub->remove_option(sub->get_option("scene"));  // IN OUT are both positional here
  sub->add_option("in_out", *io,
                  "IN: a volume (.vol .binvox .nrrd .vti .raw), a mesh or a built-in scene; "
                  "OUT: the volume to write, format by extension")
      ->required()
      ->expected(2);
  sub->add_flag("--compress", *compress,
                ".vol Version 3 (zlib), NRRD gzip encoding, .vti zlib blocks (refused for "
                ".binvox and .raw)");
  sub->add_option("--labels", *labels,
                  "Voxel values: object-id (0 empty, ids) or class (0 empty, 1 surface, "
                  "2 inside; --border decides); .vti always adds the class array 'label'")
      ->check(CLI::IsMember({"object-id", "class"}))
      ->capture_default_str();
  sub->add_option("--format", *format, "Format instead of the extension: vol|binvox|nrrd|vti|raw")
      ->check(CLI::IsMember({"vol", "binvox", "nrrd", "vti", "raw"}));
  return [=]() {
    args->sources = {io->at(0)};
    *out = io->at(1);
    const VolumeFormat fmt = check_volume_output("OUT", *out, *format, *compress);
    if (*labels == "class" && fmt == VolumeFormat::Binvox)
      throw UsageError(
          "--labels class: .binvox cannot hold class labels (its values are "
          "occupancy or ids; classes: .vol, .nrrd, .vti, .raw)");
    LoadedScene ls = load_scene(*args);
    const VolumeLabels labels_kind =
        *labels == "class" ? VolumeLabels::Class : VolumeLabels::ObjectId;
    const auto notes = write_scene_volume(*out, ls, fmt, labels_kind, *compress);
    const GridSpec& g = ls.spec();
    std::printf("grid %d x %d x %d, voxel size %.6g, objects %zu\n", g.dims[0], g.dims[1],
                g.dims[2], g.h, ls.objects().size());
    for (const auto& n : notes) std::printf("note: %s\n", n.c_str());
    std::printf("wrote %s (%s, labels %s)\n", out->c_str(), to_string(fmt).c_str(),
                labels->c_str());
    print_stats(*args, ls);
    return 0;
  };
}

Runner add_export(CLI::App& app) {
  auto* sub = app.add_subcommand(
      "export", "Boundary faces of the voxel objects (the cube model) as an OFF, OBJ or PLY mesh");
  auto args = std::make_shared<SceneArgs>();
  auto view = std::make_shared<ViewArgs>();
  auto out = std::make_shared<std::string>();
  auto colour = std::make_shared<std::string>("none");
  auto object = std::make_shared<int>(0);
  auto ascii = std::make_shared<bool>(false);
  args->add_to(*sub, false);
  view->add_to(*sub);
  sub->add_option("-o,--output", *out, "Output mesh (.off, .obj + .mtl, .ply)")->required();
  sub->add_option("--color", *colour,
                  "Face colours: none, object (palette by id), state (visibility state of the "
                  "surface point owning the face; needs --ortho or --persp)")
      ->check(CLI::IsMember({"none", "object", "state"}))
      ->capture_default_str();
  sub->add_option("--object", *object, "Only this object id (0: all)")->check(int_range(0, 65535));
  sub->add_flag("--ascii", *ascii, "ASCII PLY (default: binary little-endian)");
  return [=]() {
    check_output_path("-o", *out, {".off", ".obj", ".ply"});
    if (*colour == "state" && view->ortho.empty() && view->persp.empty())
      throw UsageError(
          "--color state: needs a camera (--ortho DX,DY,DZ or --persp EX,EY,EZ[,...])");
    view->validate(false);
    // Options this output does not use (README: notes say which options are ignored).
    if (*ascii && lower_extension(*out) != ".ply")
      std::printf("note: --ascii ignored: %s is always text (it applies to .ply)\n",
                  lower_extension(*out).c_str());
    if (*colour != "state" && (!view->ortho.empty() || !view->persp.empty()))
      std::printf("note: the camera is ignored without --color state\n");
    LoadedScene ls = load_scene(*args);
    if (*object != 0) {
      bool found = false, contiguous = true;
      std::string ids;
      for (std::size_t n = 0; n < ls.objects().size(); ++n) {
        const int id = ls.objects()[n].id;
        found = found || id == *object;
        contiguous = contiguous && id == static_cast<int>(n) + 1;
        if (!ids.empty()) ids += ", ";
        ids += std::to_string(id);
      }
      if (contiguous && ls.objects().size() > 2) ids = "1.." + std::to_string(ls.objects().size());
      if (!found)
        throw UsageError("--object " + std::to_string(*object) + ": no such object (ids " +
                         (ids.empty() ? std::string("none") : ids) + "; 0: all)");
    }
    const VoxelMesh mesh = boundary_mesh(ls.dense().scene, static_cast<ObjectId>(*object));
    if (mesh.quads.empty()) throw InvalidInput(*out + ": no face to write (empty object?)");
    VoxelMeshWriteOptions o;
    o.binary = !*ascii;
    o.comments = {{"scene", ls.description()}, {"color", *colour}};
    if (*colour == "object") {
      for (ObjectId id : mesh.face_object) o.face_colours.push_back(mesh_object_colour(id));
    } else if (*colour == "state") {
      const ViewResult r = compute_view(ls, *view);
      print_view_summary(r);
      o.comments.push_back({"camera", camera_option(*r.camera)});
      o.comments.push_back({"criterion", r.criterion.name()});
      o.comments.push_back({"rays", to_string(r.rays)});
      o.comments.push_back({"normals", r.normal_spec.name()});
      // Surface points are in linear order: find the owner of each face by binary search.
      std::vector<std::size_t> lin(r.points->size());
      const GridSpec& g = ls.spec();
      for (std::size_t n = 0; n < lin.size(); ++n) lin[n] = g.linear(r.points->points[n]);
      VOX_ASSERT(std::is_sorted(lin.begin(), lin.end()));
      for (std::size_t v : mesh.face_voxel) {
        const auto it = std::lower_bound(lin.begin(), lin.end(), v);
        VOX_ASSERT(it != lin.end() && *it == v);  // a voxel with a boundary face is on S
        o.face_colours.push_back(mesh_state_colour(
            static_cast<int>(r.visibility[static_cast<std::size_t>(it - lin.begin())].state)));
      }
    }
    write_voxel_mesh(*out, mesh, o);
    std::printf("wrote %s: %zu vertices, %zu quads (colour %s)\n", out->c_str(),
                mesh.vertices.size(), mesh.quads.size(), colour->c_str());
    print_stats(*args, ls);
    return 0;
  };
}

}  // namespace vox::cli
