// SPDX-License-Identifier: GPL-3.0-or-later
// `vox convert` (any scene source to any volume format) and `vox export` (the cube model's
// boundary faces as OFF / OBJ / PLY, coloured by object or by visibility state).

#include <algorithm>
#include <cstdio>
#include <memory>

#include "common.hpp"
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
  sub->add_flag("--compress", *compress, ".vol Version 3 (zlib), NRRD gzip encoding");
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
    LoadedScene ls = load_scene(*args);
    VolumeWriteOptions o;
    o.compress = *compress;
    o.labels = *labels == "class" ? VolumeLabels::Class : VolumeLabels::ObjectId;
    std::optional<VolumeFormat> f;
    for (VolumeFormat c : {VolumeFormat::Vol, VolumeFormat::Binvox, VolumeFormat::Nrrd,
                           VolumeFormat::Vti, VolumeFormat::Raw})
      if (to_string(c) == *format) f = c;
    const VolumeFormat fmt =
        f ? *f : volume_format_from_extension(*out).value_or(VolumeFormat::Vol);
    if (!f && !volume_format_from_extension(*out))
      throw InvalidInput(*out +
                         ": unknown volume extension (.vol, .binvox, .nrrd, .vti, .raw) "
                         "and no --format");
    if (o.labels == VolumeLabels::Class || fmt == VolumeFormat::Vti) o.classes = &ls.dense().labels;
    const auto notes = write_volume(*out, ls.dense().scene, o, fmt);
    const GridSpec& g = ls.spec();
    std::printf("grid %d x %d x %d, voxel size %.6g, objects %zu\n", g.dims[0], g.dims[1],
                g.dims[2], g.h, ls.objects().size());
    for (const auto& n : notes) std::printf("note: %s\n", n.c_str());
    std::printf("wrote %s (%s, labels %s)\n", out->c_str(), to_string(fmt).c_str(),
                labels->c_str());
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
  sub->add_option("--object", *object, "Only this object id (0: all)")->check(CLI::Range(0, 65535));
  sub->add_flag("--ascii", *ascii, "ASCII PLY (default: binary little-endian)");
  return [=]() {
    LoadedScene ls = load_scene(*args);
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
    return 0;
  };
}

}  // namespace vox::cli
