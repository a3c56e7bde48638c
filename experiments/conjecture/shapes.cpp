// SPDX-License-Identifier: GPL-3.0-or-later
#include "shapes.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <set>

#include "vox/core/error.hpp"
#include "vox/scene/load.hpp"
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
constexpr std::array<std::pair<Family, const char*>, 13> kFamilies = {{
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
    {Family::Occluder, "occluder"},
}};
constexpr std::array<std::pair<OccluderKind, const char*>, 4> kOccluders = {{
    {OccluderKind::Slab, "slab"},
    {OccluderKind::Shell, "shell"},
    {OccluderKind::Disk, "disk"},
    {OccluderKind::Box, "box"},
}};
constexpr std::array<std::pair<FarKind, const char*>, 2> kFars = {{
    {FarKind::Ball, "ball"},
    {FarKind::Box, "box"},
}};

template <class E, std::size_t N>
E parse_name(const std::array<std::pair<E, const char*>, N>& table, const std::string& name,
             const std::string& what) {
  std::string all;
  for (const auto& [k, n] : table) {
    if (name == n) return k;
    all += (all.empty() ? "" : ", ") + std::string(n);
  }
  throw InvalidInput("unknown " + what + " '" + name + "' (expected one of " + all + ")");
}
template <class E, std::size_t N>
const char* name_of(const std::array<std::pair<E, const char*>, N>& table, E e) {
  for (const auto& [k, n] : table)
    if (k == e) return n;
  return "?";
}

/// Thickness in voxels as id / column text: shortest form that round-trips to 1e-6.
std::string thickness_text(double t) {
  char b[32];
  std::snprintf(b, sizeof b, "%.6g", t);
  return b;
}
}  // namespace

const char* to_string(OccluderKind k) {
  return name_of(kOccluders, k);
}
const char* to_string(FarKind k) {
  return name_of(kFars, k);
}
OccluderKind parse_occluder_kind(const std::string& name) {
  return parse_name(kOccluders, name, "occluder");
}
FarKind parse_far_kind(const std::string& name) {
  return parse_name(kFars, name, "far object");
}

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

bool ShapeSpec::has_params() const {
  return family == Family::Occluder || thickness.has_value() || normal.has_value();
}

std::string ShapeSpec::id() const {
  char b[32];
  std::snprintf(b, sizeof b, "%04d-r%d", index, resolution);
  std::string d = dilate6 ? "d6-" : "";
  if (has_params()) {
    d.append("t").append(thickness ? thickness_text(*thickness) : std::string("r")).append("-");
    d.append("n").append(normal ? std::to_string(normal_index) : std::string("r")).append("-");
  }
  if (family == Family::Mesh) return "mesh-" + mesh_name + "-" + d + b;
  if (family == Family::Occluder)
    return std::string("occluder-") + to_string(occluder) + "-" + to_string(far) +
           (aligned ? "-aa-" : "-") + d + b;
  return std::string(to_string(family)) + "-" + d + b;
}

std::vector<std::pair<std::string, std::string>> ShapeSpec::params() const {
  const bool oriented =
      family == Family::Slab || family == Family::Shell || family == Family::Occluder;
  std::string n;
  if (normal) {
    char b[96];
    std::snprintf(b, sizeof b, "%.6g %.6g %.6g", normal->x(), normal->y(), normal->z());
    n = b;
  } else if (oriented) {
    n = "random";
  }
  const bool occ = family == Family::Occluder;
  return {{"thickness", thickness ? thickness_text(*thickness) : ""},
          {"normal", n},
          {"occluder", occ ? to_string(occluder) : ""},
          {"far", occ ? to_string(far) : ""},
          {"aligned", occ ? (aligned ? "1" : "0") : ""}};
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

/// J ⊕ N6 (clipped to the grid).
Grid3<std::uint8_t> dilate6(const Grid3<std::uint8_t>& mask) {
  const GridSpec& grid = mask.spec();
  Grid3<std::uint8_t> d(grid, 0);
  for (std::size_t v = 0; v < mask.size(); ++v) {
    if (!mask[v]) continue;
    const Coord c = grid.coord(v);
    d[v] = 1;
    for (int n = 0; n < 6; ++n)
      if (grid.contains(c + kOffsets26[n])) d.at(c + kOffsets26[n]) = 1;
  }
  return d;
}

/// R turned by the smallest rotation that takes its third column (local z) to n: a frame whose
/// local z is n, its in-plane orientation inherited from R.
Eigen::Matrix3d align_z(const Eigen::Matrix3d& R, const Vec3& n) {
  const Eigen::Quaterniond q = Eigen::Quaterniond::FromTwoVectors(R.col(2), n.normalized());
  return q.toRotationMatrix() * R;
}

std::string vec_text(const Vec3& v) {
  char b[96];
  std::snprintf(b, sizeof b, "(%.4g %.4g %.4g)", v.x(), v.y(), v.z());
  return b;
}

}  // namespace

bool OccluderLayout::in_occluder(const Vec3& p) const {
  return occluder.contains(p) && !(occluder_inner && occluder_inner->contains(p));
}

OccluderLayout occluder_layout(const ShapeSpec& spec) {
  OccluderLayout L;
  const double vox = 1.0 / spec.resolution;
  // Every draw is made whatever the keys, in a fixed order (one statement each), so a shape
  // index has the same pose and sizes for every thickness, normal and kind.
  Rng r(mix_seed(spec.seed, to_string(Family::Occluder), spec.index));
  const Vec3 n_draw = r.unit_vector();
  const double t_draw = r.uniform(1.0, 4.0);
  const double far_u = r.uniform();
  const Eigen::Matrix3d far_R = r.rotation();
  Vec3 far_half;
  far_half.x() = r.uniform(0.6, 1.0);
  far_half.y() = r.uniform(0.6, 1.0);
  far_half.z() = r.uniform(0.6, 1.0);
  const double extra = r.uniform(0.0, 0.25);  // width beyond the cover (not Box)
  const double aspect = r.uniform(1.0, 1.3);  // first lateral half width / second
  const Eigen::Matrix3d spin = r.rotation();  // in-plane orientation of the occluder
  L.normal = spec.normal ? spec.normal->normalized() : n_draw;
  L.thickness = spec.thickness.value_or(t_draw);
  const Vec3 n = L.normal;
  const Eigen::Matrix3d F = align_z(spec.aligned ? Eigen::Matrix3d::Identity() : spin, n);
  const double tw = L.thickness * vox;
  // Plane gap between the far object and the occluder: > |n|_1 ≤ √3 voxels, so no voxel of one
  // is 26-adjacent to a voxel of the other; 6-dilation moves each object by ≤ 1 voxel along n.
  // A voxel pair 26-adjacent differ by ≤ |n|_1 voxels along n, and 6-dilation moves each
  // object by ≤ max|n_i| along n: a plane gap above that leaves no 26-adjacent pair.
  const double n1 = n.lpNorm<1>(), ninf = n.lpNorm<Eigen::Infinity>();
  const double gap = (n1 + (spec.dilate6 ? 2 * ninf : 0.0) + 0.25) * vox;
  // Distance kept to the unit box's faces: voxel centres in the solids then stay off the padding
  // layer (centres at ±(½ + h/2)), also after 6-dilation.
  const double margin = (spec.dilate6 ? 0.6 : 0.1) * vox;
  const bool shell = spec.occluder == OccluderKind::Shell;
  const double half_n = shell ? tw + 2 * vox : 0.5 * tw;  // occluder half extent along n
  double rho = std::max(0.08 + 0.07 * far_u, 2 * vox);    // far object's circumradius
  double full = 1.0;  // 1: the whole far object is covered within the cone; 0: its centre
  double cone = kOccluderViewDegrees;
  // Shrink until both fit: the far object down to 3 voxels (or 0.06), the cover from the whole
  // far object to its centre, the far object down to 1.5 voxels, the view cone down to 10°.
  for (;;) {
    const double a = cone * kPi / 180;
    const double D = rho + gap + half_n;  // far centre to occluder centre
    const double cover_c = D * std::tan(a) + 0.5 * vox;
    const double cover_f = cover_c + rho / std::cos(a);
    double w = spec.occluder == OccluderKind::Box
                   ? cover_c
                   : (cover_c + full * (cover_f - cover_c)) * (1 + extra * full);
    if (shell) w = std::max(w, tw + 2 * vox);  // a cavity ≥ 2 voxels per radius
    const double asp = 1 + (aspect - 1) * full;
    const Vec3 oc = D * n;
    switch (spec.occluder) {
      case OccluderKind::Slab:
      case OccluderKind::Box:
        L.occluder = make_box(oc, Vec3(asp * w, w, half_n), F);
        break;
      case OccluderKind::Disk:
        L.occluder = make_cylinder(oc, w, half_n, F);
        break;
      case OccluderKind::Shell:
        L.occluder = make_ellipsoid(oc, Vec3(asp * w, w, half_n), F);
        L.occluder_inner = make_ellipsoid(oc, Vec3(asp * w - tw, w - tw, half_n - tw), F);
        break;
    }
    L.far = spec.far == FarKind::Ball
                ? make_ball(Vec3::Zero(), rho)
                : make_box(Vec3::Zero(), far_half.normalized() * rho,
                           spec.aligned ? Eigen::Matrix3d::Identity() : far_R);
    Eigen::AlignedBox3d b = L.occluder.bounds();
    b.extend(L.far.bounds());
    const Vec3 shift = -b.center();
    const bool fits = ((b.max() - b.min()).array() <= 1.0 - 2 * margin).all();
    if (fits) {
      L.occluder.centre += shift;
      if (L.occluder_inner) L.occluder_inner->centre += shift;
      L.far.centre += shift;
      L.far_centre = L.far.centre;
      L.cover_radius = w;
      L.view_degrees = cone;
      break;
    }
    if (rho > std::max(3 * vox, 0.06))
      rho = std::max(0.9 * rho, std::max(3 * vox, 0.06));
    else if (full > 0)
      full = std::max(0.0, full - 0.25);
    else if (rho > 1.5 * vox)
      rho = std::max(0.9 * rho, 1.5 * vox);
    else if (cone > 10)
      cone -= 5;
    else {
      L.fits = false;
      break;
    }
  }
  L.occluder.name = "occluder";
  L.far.name = "far";
  return L;
}

std::vector<Camera> occluder_views(const ShapeSpec& spec, Rng& r, int ortho, int persp, double dmin,
                                   double dmax) {
  const OccluderLayout L = occluder_layout(spec);
  const Vec3 n = L.normal;
  const double cmin = std::cos(L.view_degrees * kPi / 180);
  auto direction = [&] {  // uniform on the cap of half-angle 30° around n
    const double c = r.uniform(cmin, 1.0);
    Vec3 u = r.unit_vector();
    u -= u.dot(n) * n;
    if (u.norm() < 1e-9) u = n.unitOrthogonal();
    return Vec3(c * n + std::sqrt(std::max(0.0, 1 - c * c)) * u.normalized());
  };
  std::vector<Camera> v;
  for (int i = 0; i < ortho; ++i) v.push_back(Camera::orthographic(-direction()));
  for (int i = 0; i < persp; ++i) {
    const Vec3 m = direction();
    const double s = r.uniform(dmin, dmax);  // distance of the centre from the grid centre
    const Vec3& f = L.far_centre;
    // C = f + λ m with |C| = s (λ > 0; s ≥ 1 > |f|).
    const double fm = f.dot(m);
    const double lambda = -fm + std::sqrt(std::max(0.0, fm * fm - f.squaredNorm() + s * s));
    v.push_back(Camera::perspective(f + std::max(lambda, 1.0) * m, f));
  }
  return v;
}

namespace {

/// Occluder scenes: object 1 the occluder, object 2 the far object, each the largest
/// 6-component of its own raster (6-dilated first with dilate6); far voxels 26-adjacent to
/// the occluder (excluded by the layout's gap; a safety net) are removed and counted as dropped.
Shape generate_occluder(const ShapeSpec& spec) {
  Shape out;
  out.spec = spec;
  const GridSpec grid = unit_grid(spec.resolution);
  const OccluderLayout L = occluder_layout(spec);
  out.scene.ids = IdGrid(grid, 0);
  const std::string what = std::string("occluder ") + to_string(spec.occluder) +
                           " t=" + thickness_text(L.thickness) + " n=" + vec_text(L.normal);
  if (!L.fits) {
    out.description = what + ": does not fit the unit box at this resolution (empty)";
    return out;
  }
  Grid3<std::uint8_t> mo = rasterize(L.occluder, grid);
  if (L.occluder_inner) add_mask(mo, rasterize(*L.occluder_inner, grid), true);
  Grid3<std::uint8_t> mf = rasterize(L.far, grid);
  if (spec.dilate6) mo = dilate6(mo), mf = dilate6(mf);
  std::size_t d1 = 0, d2 = 0, d3 = 0;
  const Scene so = single_object(mo, std::nullopt, &d1);
  Scene sf = single_object(mf, std::nullopt, &d2);
  bool touched = false;
  for (std::size_t v = 0; v < sf.ids.size(); ++v) {
    if (!sf.ids[v]) continue;
    const Coord c = grid.coord(v);
    for (const Coord& o : kOffsets26)
      if (grid.contains(c + o) && so.ids.at(c + o)) {
        mf[v] = 0, touched = true;
        break;
      }
  }
  if (touched) {
    for (std::size_t v = 0; v < mf.size(); ++v) mf[v] = mf[v] && sf.ids[v];
    std::size_t before = 0;
    for (std::size_t v = 0; v < sf.ids.size(); ++v) before += sf.ids[v] != 0;
    sf = single_object(mf, std::nullopt, &d3);
    d3 = before - (sf.objects.empty() ? 0 : sf.objects[0].voxels);
  }
  out.dropped_voxels = d1 + d2 + d3;
  std::size_t n1 = 0, n2 = 0;
  for (std::size_t v = 0; v < out.scene.ids.size(); ++v) {
    if (so.ids[v]) out.scene.ids[v] = 1, ++n1;
    if (sf.ids[v]) out.scene.ids[v] = 2, ++n2;
  }
  if (n1) out.scene.objects.push_back({1, "occluder", n1});
  if (n2) out.scene.objects.push_back({2, "far", n2});
  out.description = what + ": " + L.occluder.describe() +
                    (L.occluder_inner ? " minus " + L.occluder_inner->describe() : "") + "; far " +
                    L.far.describe();
  if (spec.dilate6) out.description = "6-dilated " + out.description;
  if (!spec.dilate6 && !L.occluder_inner) {
    out.geometry = SceneGeometry{};
    out.geometry->solids.push_back({spec.id() + "/occluder", L.occluder});
    out.geometry->solids.push_back({spec.id() + "/far", L.far});
    out.geometry->solid_of = {-1, 0, 1};
  }
  return out;
}

}  // namespace

Shape generate_shape(const ShapeSpec& spec) {
  if (spec.family == Family::Occluder) return generate_occluder(spec);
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
      double t = r.uniform(1.0, 4.0);  // thickness in voxels
      Eigen::Matrix3d R = r.rotation();
      // Set parameters replace the draws (made anyway: the rest of the stream is unchanged).
      if (spec.thickness) t = *spec.thickness;
      if (spec.normal) R = align_z(R, *spec.normal);  // the thin axis (local z) along n
      single = make_box(jitter(r, 0.02),
                        Vec3(r.uniform(0.15, 0.3), r.uniform(0.15, 0.3), 0.5 * t * vox), R);
      single->name = "slab t=" + std::to_string(t) + " voxels";
      break;
    }
    case Family::Shell: {
      double t = r.uniform(1.0, 4.0);
      Eigen::Matrix3d R = r.rotation();
      const Vec3 c = jitter(r, 0.02);
      Vec3 outer(r.uniform(0.2, 0.44), r.uniform(0.2, 0.44), r.uniform(0.2, 0.44));
      std::string note;
      if (spec.thickness || spec.normal) {
        if (spec.thickness) t = *spec.thickness;
        if (spec.normal) {  // the shortest outer radius on local z, local z along n
          int m = 0;
          outer.minCoeff(&m);
          std::swap(outer[m], outer[2]);
          R = align_z(R, *spec.normal);
        }
        // Keep a cavity of ≥ 2 voxels per radius where the box allows it (outer ≤ 0.45).
        outer = outer.cwiseMax(Vec3::Constant(std::min(0.45, (t + 2) * vox)));
      }
      const Vec3 inner = outer - Vec3::Constant(t * vox);
      const Primitive po = make_ellipsoid(c, outer, R), pi = make_ellipsoid(c, inner, R);
      add_mask(mask, rasterize(po, grid), false);
      if (!spec.has_params() || inner.minCoeff() > 0)
        add_mask(mask, rasterize(pi, grid), true);
      else
        note = " (no cavity: t too large for the resolution)";
      out.description = "shell t=" + std::to_string(t) + " " + po.describe() + note;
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
      // The scene layer's mesh policy, with nothing allowed: closed, valid meshes only.
      TriangleMesh m = load_mesh(spec.mesh.string(), MeshPolicy{});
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
    case Family::Occluder:
      break;  // generate_occluder
  }
  if (single) {
    mask = rasterize(*single, grid);
    out.description = (single->name.empty() ? "" : single->name + " ") + single->describe();
    out.geometry = SceneGeometry{};
    out.geometry->solids.push_back({spec.id(), *single});
    out.geometry->solid_of = {-1, 0};
  }
  if (spec.dilate6) {
    mask = dilate6(mask);
    out.geometry.reset();
    out.description = "6-dilated " + out.description;
  }
  out.scene = single_object(mask, std::nullopt, &out.dropped_voxels);
  return out;
}

}  // namespace vox::conjecture
