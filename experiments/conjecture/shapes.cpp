// SPDX-License-Identifier: GPL-3.0-or-later
#include "shapes.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <set>

#include "vox/core/error.hpp"
#include "vox/voxelize/voxelize.hpp"

namespace vox::conjecture {

namespace {
constexpr double kPi = 3.14159265358979323846;
}

std::uint64_t Rng::next() {
  std::uint64_t z = (m_state += 0x9e3779b97f4a7c15ULL);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}
double Rng::uniform() {
  return static_cast<double>(next() >> 11) * 0x1.0p-53;
}
double Rng::uniform(double lo, double hi) {
  return lo + (hi - lo) * uniform();
}
int Rng::integer(int lo, int hi) {
  const auto span = static_cast<std::uint64_t>(hi - lo) + 1;
  return lo + static_cast<int>(next() % span);
}
double Rng::normal() {
  const double u1 = 1.0 - uniform(), u2 = uniform();
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2 * kPi * u2);
}
Vec3 Rng::unit_vector() {
  for (;;) {
    const Vec3 v(normal(), normal(), normal());
    if (v.norm() > 1e-9) return v.normalized();
  }
}
Eigen::Matrix3d Rng::rotation() {
  // Shoemake's uniform random unit quaternion.
  const double u1 = uniform(), u2 = uniform(), u3 = uniform();
  const double a = std::sqrt(1 - u1), b = std::sqrt(u1);
  const Eigen::Quaterniond q(b * std::cos(2 * kPi * u3), a * std::sin(2 * kPi * u2),
                             a * std::cos(2 * kPi * u2), b * std::sin(2 * kPi * u3));
  return q.normalized().toRotationMatrix();
}

std::uint64_t mix_seed(std::uint64_t seed, const std::string& family, int index) {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  const std::string text = std::to_string(seed) + "/" + family + "/" + std::to_string(index);
  for (unsigned char c : text) {
    h ^= c;
    h *= 0x100000001b3ULL;
  }
  Rng r(h);
  return r.next();
}

namespace {
constexpr std::array<std::pair<Family, const char*>, 12> kFamilies = {{
    {Family::Ball, "ball"},
    {Family::Ellipsoid, "ellipsoid"},
    {Family::Box, "box"},
    {Family::AaBox, "aabox"},
    {Family::Torus, "torus"},
    {Family::Cylinder, "cylinder"},
    {Family::Slab, "slab"},
    {Family::Shell, "shell"},
    {Family::Union, "union"},
    {Family::Difference, "difference"},
    {Family::Polycube, "polycube"},
    {Family::Mesh, "mesh"},
}};
}  // namespace

const char* to_string(Family f) {
  for (const auto& [k, n] : kFamilies)
    if (k == f) return n;
  return "?";
}

Family parse_family(const std::string& name) {
  std::string all;
  for (const auto& [k, n] : kFamilies) {
    if (name == n) return k;
    all += (all.empty() ? "" : ", ") + std::string(n);
  }
  throw InvalidInput("unknown shape family '" + name + "' (expected one of " + all + ")");
}

std::string ShapeSpec::id() const {
  char b[32];
  std::snprintf(b, sizeof b, "%04d-r%d", index, resolution);
  const std::string d = dilate6 ? "d6-" : "";
  if (family == Family::Mesh) return "mesh-" + mesh_name + "-" + d + b;
  return std::string(to_string(family)) + "-" + d + b;
}

GridSpec unit_grid(int resolution) {
  if (resolution < 4 || resolution > 512)
    throw InvalidInput("resolution " + std::to_string(resolution) + " outside [4, 512]");
  GridSpec g;
  g.dims = {resolution + 2, resolution + 2, resolution + 2};
  g.h = 1.0 / resolution;
  const double c = 0.5 * (resolution + 1);  // index of the grid centre
  g.origin = Vec3(-c * g.h, -c * g.h, -c * g.h);
  return g;
}

Scene single_object(const Grid3<std::uint8_t>& mask, std::optional<Coord> seed_voxel,
                    std::size_t* dropped) {
  const auto [comp, n] = components6(mask);
  std::uint32_t keep = 0;
  if (seed_voxel) {
    if (mask.spec().contains(*seed_voxel)) keep = comp.at(*seed_voxel);
  } else if (n > 0) {
    std::vector<std::size_t> count(n + 1, 0);
    for (std::size_t v = 0; v < comp.size(); ++v) ++count[comp[v]];
    keep = 1;
    for (std::uint32_t c = 2; c <= n; ++c)
      if (count[c] > count[keep]) keep = c;
  }
  Scene s;
  s.ids = IdGrid(mask.spec(), 0);
  std::size_t total = 0, kept = 0;
  for (std::size_t v = 0; v < comp.size(); ++v) {
    if (!comp[v]) continue;
    ++total;
    if (keep && comp[v] == keep) {
      s.ids[v] = 1;
      ++kept;
    }
  }
  if (dropped) *dropped = total - kept;
  if (kept) s.objects.push_back({1, "shape", kept});
  return s;
}

namespace {

/// A random primitive of `kind` with its circumradius about `scale` (world units).
Primitive random_primitive(Rng& r, Primitive::Kind kind, double lo, double hi, const Vec3& c) {
  const Eigen::Matrix3d R = r.rotation();
  switch (kind) {
    case Primitive::Kind::Ball:
      return make_ball(c, r.uniform(lo, hi));
    case Primitive::Kind::Ellipsoid:
      return make_ellipsoid(c, Vec3(r.uniform(lo, hi), r.uniform(lo, hi), r.uniform(0.6 * lo, hi)),
                            R);
    case Primitive::Kind::Box: {
      const double s = 1.0 / std::sqrt(3.0);
      return make_box(c, Vec3(r.uniform(lo, hi), r.uniform(lo, hi), r.uniform(lo, hi)) * s, R);
    }
    case Primitive::Kind::Torus: {
      const double minor = r.uniform(0.3 * lo, 0.35 * hi);
      const double major = r.uniform(minor + 0.3 * lo, std::max(minor + 0.3 * lo, hi - minor));
      return make_torus(c, major, minor, R);
    }
    case Primitive::Kind::Cylinder: {
      const double radius = r.uniform(0.5 * lo, 0.7 * hi);
      const double hh =
          r.uniform(0.5 * lo, std::sqrt(std::max(hi * hi - radius * radius, 0.25 * lo * lo)));
      return make_cylinder(c, radius, hh, R);
    }
    case Primitive::Kind::HalfSpace:
      break;
  }
  throw InvalidInput("random_primitive: unsupported kind");
}

Vec3 jitter(Rng& r, double a) {
  return Vec3(r.uniform(-a, a), r.uniform(-a, a), r.uniform(-a, a));
}

Primitive::Kind pick(Rng& r, std::initializer_list<Primitive::Kind> kinds) {
  const int n = static_cast<int>(kinds.size());
  return *(kinds.begin() + r.integer(0, n - 1));
}

void add_mask(Grid3<std::uint8_t>& into, const Grid3<std::uint8_t>& m, bool subtract) {
  for (std::size_t v = 0; v < into.size(); ++v)
    if (m[v]) into[v] = subtract ? 0 : 1;
}

}  // namespace

Shape generate_shape(const ShapeSpec& spec) {
  Shape out;
  out.spec = spec;
  const GridSpec grid = unit_grid(spec.resolution);
  const double vox = 1.0 / spec.resolution;
  Rng r(mix_seed(
      spec.seed,
      spec.family == Family::Mesh ? "mesh:" + spec.mesh_name : std::string(to_string(spec.family)),
      spec.index));
  Grid3<std::uint8_t> mask(grid, 0);
  std::optional<Primitive> single;  // the exact solid when the shape is one primitive
  using K = Primitive::Kind;
  switch (spec.family) {
    case Family::Ball:
    case Family::Ellipsoid:
    case Family::Box:
    case Family::Torus:
    case Family::Cylinder: {
      const K k = spec.family == Family::Ball        ? K::Ball
                  : spec.family == Family::Ellipsoid ? K::Ellipsoid
                  : spec.family == Family::Box       ? K::Box
                  : spec.family == Family::Torus     ? K::Torus
                                                     : K::Cylinder;
      single = random_primitive(r, k, 0.15, 0.44, jitter(r, 0.02));
      break;
    }
    case Family::AaBox: {
      const Vec3 c = jitter(r, 0.02);
      single =
          make_box(c, Vec3(r.uniform(0.08, 0.43), r.uniform(0.08, 0.43), r.uniform(0.08, 0.43)));
      break;
    }
    case Family::Slab: {
      const double t = r.uniform(1.0, 4.0);  // thickness in voxels
      const Eigen::Matrix3d R = r.rotation();
      single = make_box(jitter(r, 0.02),
                        Vec3(r.uniform(0.15, 0.3), r.uniform(0.15, 0.3), 0.5 * t * vox), R);
      single->name = "slab t=" + std::to_string(t) + " voxels";
      break;
    }
    case Family::Shell: {
      const double t = r.uniform(1.0, 4.0);
      const Eigen::Matrix3d R = r.rotation();
      const Vec3 c = jitter(r, 0.02);
      const Vec3 outer(r.uniform(0.2, 0.44), r.uniform(0.2, 0.44), r.uniform(0.2, 0.44));
      const Vec3 inner = outer - Vec3::Constant(t * vox);
      const Primitive po = make_ellipsoid(c, outer, R), pi = make_ellipsoid(c, inner, R);
      add_mask(mask, rasterize(po, grid), false);
      add_mask(mask, rasterize(pi, grid), true);
      out.description = "shell t=" + std::to_string(t) + " " + po.describe();
      break;
    }
    case Family::Union: {
      const int n = r.integer(2, 3);
      for (int i = 0; i < n; ++i) {
        const Primitive p = random_primitive(
            r, pick(r, {K::Ball, K::Ellipsoid, K::Box, K::Cylinder}), 0.1, 0.25, jitter(r, 0.15));
        add_mask(mask, rasterize(p, grid), false);
        out.description += (i ? " | " : "") + p.describe();
      }
      break;
    }
    case Family::Difference: {
      const Primitive base = random_primitive(r, pick(r, {K::Ball, K::Ellipsoid, K::Box}), 0.28,
                                              0.44, jitter(r, 0.02));
      add_mask(mask, rasterize(base, grid), false);
      out.description = base.describe();
      const int n = r.integer(1, 2);
      for (int i = 0; i < n; ++i) {
        const Primitive p = random_primitive(r, pick(r, {K::Ball, K::Box, K::Cylinder}), 0.08, 0.25,
                                             r.unit_vector() * r.uniform(0.15, 0.4));
        add_mask(mask, rasterize(p, grid), true);
        out.description += " - " + p.describe();
      }
      break;
    }
    case Family::Polycube: {
      const int c = r.integer(1, 4);  // cell edge in voxels
      const int L = std::max(1, std::min(8, spec.resolution / c));
      const int off = 1 + (spec.resolution - L * c) / 2;
      const int n = r.integer(2, std::min(24, L * L * L));
      std::set<std::array<int, 3>> cells{{L / 2, L / 2, L / 2}};
      std::vector<std::array<int, 3>> order(cells.begin(), cells.end());
      int guard = 0;
      while (static_cast<int>(cells.size()) < n && guard++ < 100000) {
        auto cell =
            order[static_cast<std::size_t>(r.integer(0, static_cast<int>(order.size()) - 1))];
        const int axis = r.integer(0, 2), dir = r.integer(0, 1) ? 1 : -1;
        cell[axis] += dir;
        if (cell[axis] < 0 || cell[axis] >= L) continue;
        if (cells.insert(cell).second) order.push_back(cell);
      }
      for (const auto& cell : cells)
        for (int z = 0; z < c; ++z)
          for (int y = 0; y < c; ++y)
            for (int x = 0; x < c; ++x)
              mask.at({off + cell[0] * c + x, off + cell[1] * c + y, off + cell[2] * c + z}) = 1;
      out.description = "polycube " + std::to_string(cells.size()) + " cells of edge " +
                        std::to_string(c) + " voxels";
      break;
    }
    case Family::Mesh: {
      TriangleMesh m = read_mesh(spec.mesh);
      const MeshReport rep = validate(m);
      if (!rep.is_closed() || !rep.is_manifold() || !rep.is_oriented() || rep.duplicate_faces ||
          rep.self_intersections)
        throw InvalidInput(spec.mesh.string() + ": " + rep.defects() +
                           " (the conjecture study needs closed, valid meshes)");
      const Eigen::Matrix3d R = r.rotation();
      Eigen::AlignedBox3d b0 = bounding_box(m);
      const Vec3 c0 = b0.center();
      for (Eigen::Index v = 0; v < m.V.rows(); ++v)
        m.V.row(v) = (R * (Vec3(m.V.row(v)) - c0)).transpose();
      const Eigen::AlignedBox3d b1 = bounding_box(m);
      const double s = 0.9 / (b1.max() - b1.min()).maxCoeff();
      const Vec3 c1 = b1.center();
      for (Eigen::Index v = 0; v < m.V.rows(); ++v)
        m.V.row(v) = ((Vec3(m.V.row(v)) - c1) * s).transpose();
      mask = voxelize_mesh(m, grid);
      out.description = spec.mesh.filename().string() + " rotated, scaled to 0.9";
      out.geometry = SceneGeometry{};
      out.geometry->solids.push_back({spec.mesh_name, std::move(m)});
      out.geometry->solid_of = {-1, 0};
      break;
    }
  }
  if (single) {
    mask = rasterize(*single, grid);
    out.description = (single->name.empty() ? "" : single->name + " ") + single->describe();
    out.geometry = SceneGeometry{};
    out.geometry->solids.push_back({spec.id(), *single});
    out.geometry->solid_of = {-1, 0};
  }
  if (spec.dilate6) {
    Grid3<std::uint8_t> d(grid, 0);
    for (std::size_t v = 0; v < mask.size(); ++v) {
      if (!mask[v]) continue;
      const Coord c = grid.coord(v);
      d[v] = 1;
      for (int n = 0; n < 6; ++n)
        if (grid.contains(c + kOffsets26[n])) d.at(c + kOffsets26[n]) = 1;
    }
    mask = std::move(d);
    out.geometry.reset();
    out.description = "6-dilated " + out.description;
  }
  out.scene = single_object(mask, std::nullopt, &out.dropped_voxels);
  return out;
}

}  // namespace vox::conjecture
