// SPDX-License-Identifier: GPL-3.0-or-later
// The CGAL-free part of voxelization: grid fitting, 6-components and scene assembly. Mesh
// stabbing lives in stabbing.cpp, primitive rasterization in primitive_raster.cpp.
#include "voxelize/methods.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "vox/voxelize/voxelize.hpp"

namespace vox {
namespace {

std::string coord_string(Coord c) {
  return "(" + std::to_string(c.i) + "," + std::to_string(c.j) + "," + std::to_string(c.k) + ")";
}

bool box_is_usable(const Eigen::AlignedBox3d& b) {
  return !b.isEmpty() && b.min().allFinite() && b.max().allFinite();
}

}  // namespace

// h = longest / resolution, and the bounds are centred on the grid, so along the longest axis
// the bounds cover exactly `resolution` voxel cubes [i − ½, i + ½] (a ball of diameter D at
// resolution N spans N voxels); the other axes get the fewest voxels that cover the bounds.
// Each side gets `padding` more voxels, all of whose centres lie outside the bounds.
GridSpec fit_grid(const Eigen::AlignedBox3d& bounds, const FitOptions& options) {
  const Eigen::AlignedBox3d box = options.box ? *options.box : bounds;
  if (!box_is_usable(box))
    throw InvalidInput(options.box ? "fit_grid: the box is empty or not finite"
                                   : "fit_grid: the bounds are empty or not finite");
  if (options.padding < 1)
    throw InvalidInput("fit_grid: padding must be >= 1, got " + std::to_string(options.padding));
  if (!std::isfinite(options.voxel_size) || options.voxel_size < 0.0)
    throw InvalidInput("fit_grid: voxel_size must be finite and > 0 (0 = use resolution), got " +
                       std::to_string(options.voxel_size));
  const Vec3 extent = box.sizes();
  double h = options.voxel_size;
  if (h == 0.0) {
    if (options.resolution < 1)
      throw InvalidInput("fit_grid: resolution must be >= 1, got " +
                         std::to_string(options.resolution));
    const double longest = extent.maxCoeff();
    if (!(longest > 0.0)) throw InvalidInput("fit_grid: the bounds have zero size");
    h = longest / options.resolution;
  }
  GridSpec spec;
  spec.h = h;
  double total = 1.0;
  for (int a = 0; a < 3; ++a) {
    // The tolerance keeps extent/h = N (up to rounding) at N voxels, not N + 1.
    const double cover = std::max(1.0, std::ceil(extent[a] / h * (1.0 - 1e-12)));
    const double n = cover + 2.0 * options.padding;
    if (!(n <= 65536.0))
      throw InvalidInput("fit_grid: " + std::to_string(std::llround(n)) +
                         " voxels along axis " + std::to_string(a) +
                         " (more than 65536): lower the resolution or raise the voxel size");
    spec.dims[a] = static_cast<int>(n);
    total *= n;
  }
  if (total > static_cast<double>(options.max_voxels))
    throw InvalidInput("fit_grid: grid " + std::to_string(spec.dims[0]) + " x " +
                       std::to_string(spec.dims[1]) + " x " + std::to_string(spec.dims[2]) +
                       " has more than " + std::to_string(options.max_voxels) +
                       " voxels: lower the resolution or raise the voxel size");
  const Vec3 centre = box.center();
  for (int a = 0; a < 3; ++a) spec.origin[a] = centre[a] - h * 0.5 * (spec.dims[a] - 1);
  return spec;
}

std::pair<Grid3<std::uint32_t>, std::uint32_t> components6(const Grid3<std::uint8_t>& mask) {
  const GridSpec& spec = mask.spec();
  Grid3<std::uint32_t> labels(spec, 0);
  std::uint32_t n = 0;
  std::vector<std::size_t> stack;
  const std::size_t nx = spec.dims[0], ny = spec.dims[1], nz = spec.dims[2];
  const std::size_t sx = 1, sy = nx, sz = nx * ny;
  // Seeds are visited in linear order, so component c is the c-th one met in that order.
  for (std::size_t seed = 0; seed < mask.size(); ++seed) {
    if (!mask[seed] || labels[seed]) continue;
    ++n;
    labels[seed] = n;
    stack.push_back(seed);
    while (!stack.empty()) {
      const std::size_t v = stack.back();
      stack.pop_back();
      const std::size_t i = v % nx, j = (v / nx) % ny, k = v / sz;
      const auto visit = [&](std::size_t u) {
        if (mask[u] && !labels[u]) {
          labels[u] = n;
          stack.push_back(u);
        }
      };
      if (i > 0) visit(v - sx);
      if (i + 1 < nx) visit(v + sx);
      if (j > 0) visit(v - sy);
      if (j + 1 < ny) visit(v + sy);
      if (k > 0) visit(v - sz);
      if (k + 1 < nz) visit(v + sz);
    }
  }
  return {std::move(labels), n};
}

Eigen::AlignedBox3d bounds(const std::vector<SceneInput>& inputs) {
  Eigen::AlignedBox3d b;  // empty
  for (const SceneInput& in : inputs) {
    if (const auto* m = std::get_if<TriangleMesh>(&in.solid))
      b.extend(bounding_box(*m));
    else
      b.extend(std::get<Primitive>(in.solid).bounds());
  }
  return b;
}

std::string VoxelizeReport::summary() const {
  std::ostringstream os;
  for (const InputReport& r : inputs) {
    os << r.name << ": " << r.voxels << " voxels, " << r.components << " 6-component"
       << (r.components == 1 ? "" : "s") << " -> " << r.objects.size() << " object"
       << (r.objects.size() == 1 ? "" : "s");
    if (!r.objects.empty()) {
      os << " (id";
      for (std::size_t n = 0; n < r.objects.size(); ++n) os << (n ? "," : " ") << r.objects[n];
      os << ")";
    }
    if (r.dropped_voxels) os << ", dropped " << r.dropped_voxels << " voxels";
    os << "\n";
  }
  return os.str();
}

static Scene voxelize_dense(const std::vector<SceneInput>& inputs, const GridSpec& spec,
                            const SceneOptions& options, VoxelizeReport* report) {
  if (inputs.empty()) throw InvalidInput("voxelize_scene: the scene has no inputs");
  Scene scene;
  scene.ids = IdGrid(spec, 0);
  // Which input owns each voxel (index + 1), for the overlap check on the inputs' full masks.
  std::vector<std::uint32_t> owner(spec.size(), 0);
  VoxelizeReport rep;
  std::uint32_t next_id = 1;
  constexpr std::uint32_t kMaxId = std::numeric_limits<ObjectId>::max();
  for (std::size_t n = 0; n < inputs.size(); ++n) {
    const SceneInput& in = inputs[n];
    const Grid3<std::uint8_t> mask =
        std::holds_alternative<TriangleMesh>(in.solid)
            ? voxelize_mesh(std::get<TriangleMesh>(in.solid), spec, options.method)
            : rasterize(std::get<Primitive>(in.solid), spec);
    InputReport ir;
    ir.name = in.name;
    for (std::size_t v = 0; v < mask.size(); ++v) {
      if (!mask[v]) continue;
      ++ir.voxels;
      if (owner[v])
        throw InvalidInput("inputs '" + inputs[owner[v] - 1].name + "' and '" + in.name +
                           "' overlap at voxel " + coord_string(spec.coord(v)));
      owner[v] = static_cast<std::uint32_t>(n + 1);
    }
    if (ir.voxels == 0) throw InvalidInput(in.name + ": no voxel centre inside (grid too coarse?)");
    const auto [labels, ncomp] = components6(mask);
    ir.components = ncomp;
    std::vector<std::size_t> sizes(ncomp + 1, 0);
    for (std::size_t v = 0; v < labels.size(); ++v) ++sizes[labels[v]];
    // comp_id[c] = object id of component c (0 = dropped).
    std::vector<std::uint32_t> comp_id(ncomp + 1, 0);
    const auto new_object = [&](std::uint32_t c, const std::string& name) {
      if (next_id > kMaxId)
        throw InvalidInput("voxelize_scene: more than " + std::to_string(kMaxId) + " objects (at " +
                           in.name + ")");
      comp_id[c] = next_id;
      scene.objects.push_back({static_cast<ObjectId>(next_id), name, sizes[c]});
      ir.objects.push_back(static_cast<ObjectId>(next_id));
      ++next_id;
    };
    switch (options.components) {
      case ComponentPolicy::KeepAll:
        for (std::uint32_t c = 1; c <= ncomp; ++c)
          new_object(c, c == 1 ? in.name : in.name + "#" + std::to_string(c));
        break;
      case ComponentPolicy::KeepLargest: {
        std::uint32_t best = 1;  // the first of the largest in linear order
        for (std::uint32_t c = 2; c <= ncomp; ++c)
          if (sizes[c] > sizes[best]) best = c;
        new_object(best, in.name);
        ir.dropped_voxels = ir.voxels - sizes[best];
        break;
      }
      case ComponentPolicy::Fail:
        if (ncomp > 1)
          throw InvalidInput(in.name + ": " + std::to_string(ncomp) +
                             " 6-components (the component policy requires one)");
        new_object(1, in.name);
        break;
    }
    for (std::size_t v = 0; v < labels.size(); ++v)
      if (labels[v]) scene.ids[v] = static_cast<ObjectId>(comp_id[labels[v]]);
    rep.inputs.push_back(std::move(ir));
  }
  if (report) *report = std::move(rep);
  return scene;
}

template <>
Voxelized<Scene> voxelize_scene<Scene>(const std::vector<SceneInput>& inputs, const GridSpec& spec,
                                       const SceneOptions& options) {
  Voxelized<Scene> out;
  out.scene = voxelize_dense(inputs, spec, options, &out.report);
  return out;
}

SceneGeometry SceneGeometry::from(const std::vector<SceneInput>& inputs,
                                  const VoxelizeReport& report) {
  if (report.inputs.size() != inputs.size())
    throw InvalidInput("SceneGeometry: " + std::to_string(inputs.size()) +
                       " inputs but the voxelize report has " +
                       std::to_string(report.inputs.size()));
  SceneGeometry g;
  g.solids = inputs;
  std::size_t max_id = 0;
  for (const auto& in : report.inputs)
    for (ObjectId id : in.objects) max_id = std::max<std::size_t>(max_id, id);
  g.solid_of.assign(max_id + 1, -1);
  for (std::size_t n = 0; n < report.inputs.size(); ++n)
    for (ObjectId id : report.inputs[n].objects) g.solid_of[id] = static_cast<int>(n);
  return g;
}

}  // namespace vox
