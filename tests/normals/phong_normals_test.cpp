// SPDX-License-Identifier: GPL-3.0-or-later
// `true:phong` normals: corner normals interpolated over the closest feature, checked against
// the analytic normal of the sphere a tessellation stands for, against `true` on flat-faced
// meshes and primitives, and dense against packed.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "vox/mesh/primitive.hpp"
#include "vox/normals/normals.hpp"
#include "vox/scene/load.hpp"

namespace vox {
namespace {

double angle_deg(const Vec3& a, const Vec3& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b)) * 180.0 / M_PI;
}

SceneGeometry single_solid(SceneInput in) {
  SceneGeometry g;
  g.solids.push_back(std::move(in));
  g.solid_of = {-1, 0};
  return g;
}

TEST(PhongSpec, ParsesAndNamesTruePhong) {
  const NormalSpec s = NormalSpec::parse("true:phong");
  EXPECT_EQ(s.kind, NormalSpec::Kind::True);
  EXPECT_TRUE(s.phong);
  EXPECT_EQ(s.name(), "true:phong");
  EXPECT_EQ(NormalSpec::parse(" true : phong ").name(), "true:phong");
  EXPECT_FALSE(NormalSpec::parse("true").phong);
  for (const char* bad : {"true:", "true:r=2", "true:phong,r=2", "true:smooth"}) {
    try {
      NormalSpec::parse(bad);
      ADD_FAILURE() << bad;
    } catch (const InvalidInput& e) {
      EXPECT_NE(std::string(e.what()).find("true:phong"), std::string::npos) << e.what();
    }
  }
}

/// Mean angular error (degrees) of `true` and `true:phong` against the sphere's normal at the
/// surface points of an icosphere voxelized at `res`.
struct SphereErrors {
  double face = 0, phong = 0, phong_max = 0;
  std::size_t points = 0;
};
SphereErrors sphere_errors(int subdivisions, int res) {
  const Vec3 c(0.1, -0.2, 0.05);
  LoadOptions o;
  o.resolution = res;
  const LoadedScene s = load_scene({{"icosphere", icosphere(c, 1.0, subdivisions)}}, o);
  const auto face = s.normals(NormalSpec::parse("true"));
  const auto phong = s.normals(NormalSpec::parse("true:phong"));
  SphereErrors e;
  e.points = s.points().size();
  for (std::size_t n = 0; n < e.points; ++n) {
    const Vec3 radial = s.spec().world(s.points().points[n]) - c;
    e.face += angle_deg(face[n], radial);
    const double a = angle_deg(phong[n], radial);
    e.phong += a;
    e.phong_max = std::max(e.phong_max, a);
  }
  e.face /= static_cast<double>(e.points);
  e.phong /= static_cast<double>(e.points);
  return e;
}

TEST(TruePhong, IcosphereIsFarCloserToTheSphereThanFaceNormals) {
  for (const int sub : {1, 2, 3}) {
    SCOPED_TRACE(sub);
    const SphereErrors e = sphere_errors(sub, 48);
    std::printf(
        "icosphere %d (%d faces), 48^3, %zu points: mean error true %.3f°, true:phong "
        "%.3f° (max %.3f°)\n",
        sub, 20 << (2 * sub), e.points, e.face, e.phong, e.phong_max);
    ASSERT_GT(e.points, 1000u);
    EXPECT_LT(e.phong, 0.25 * e.face);
  }
}

TEST(TruePhong, FlatFacedCubeEqualsTrue) {
  const TriangleMesh box = box_mesh(Vec3(0.2, 0.1, 0), Vec3(1, 0.7, 0.5), random_rotation(7));
  LoadOptions o;
  o.resolution = 40;
  const LoadedScene s = load_scene({{"box", box}}, o);
  const auto flat = s.normals(NormalSpec::parse("true"));
  const auto phong = s.normals(NormalSpec::parse("true:phong"));
  ASSERT_EQ(flat.size(), phong.size());
  // Every point, faces, edges and corners alike: each corner normal is its face's normal (the
  // edges are 90° creases), an edge averages its faces, a corner weighs them by angle.
  for (std::size_t n = 0; n < flat.size(); ++n)
    EXPECT_LT(angle_deg(flat[n], phong[n]), 1e-6) << "point " << n;
  // Also at random points near the box, through TrueNormals directly.
  const SceneGeometry g = single_solid({"box", box});
  const TrueNormals tf(g), tp(g, true);
  EXPECT_FALSE(tf.phong());
  EXPECT_TRUE(tp.phong());
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1.5, 1.5);
  for (int i = 0; i < 2000; ++i) {
    const Vec3 p(u(rng), u(rng), u(rng));
    const auto a = tf.query(0, p), b = tp.query(0, p);
    EXPECT_EQ(a.feature, b.feature);
    EXPECT_LT(angle_deg(a.normal, b.normal), 1e-6) << p.transpose();
  }
}

TEST(TruePhong, PrimitivesAreExactEitherWay) {
  LoadOptions o;
  o.resolution = 32;
  const LoadedScene s =
      load_scene({{"ball", make_ball(Vec3(0, 0, 0), 1.0)},
                  {"torus", make_torus(Vec3(3, 0, 0), 1.0, 0.3, rotation(Vec3(1, 0, 0), 0.5))}},
                 o);
  EXPECT_EQ(s.normals(NormalSpec::parse("true")), s.normals(NormalSpec::parse("true:phong")));
}

TEST(TruePhong, DenseAndPackedAgreeBitForBit) {
  LoadOptions o;
  o.resolution = 36;
  const std::vector<SceneInput> in = {
      {"sphere", icosphere(Vec3(0, 0, 0), 1.0, 2)},
      {"torus", torus_mesh(Vec3(3, 0, 0), 1.0, 0.4, 24, 12, rotation(Vec3(0, 1, 1), 0.7))}};
  o.storage = Storage::Dense;
  const LoadedScene dense = load_scene(in, o);
  o.storage = Storage::Packed;
  const LoadedScene packed = load_scene(in, o);
  ASSERT_EQ(dense.points().points, packed.points().points);
  const NormalSpec spec = NormalSpec::parse("true:phong");
  const auto a = dense.normals(spec), b = packed.normals(spec);
  EXPECT_EQ(a, b);
  // And smoother than the face normals on the torus mesh too: the analytic torus normal.
  const Primitive torus = make_torus(Vec3(3, 0, 0), 1.0, 0.4, rotation(Vec3(0, 1, 1), 0.7));
  const auto flat = dense.normals(NormalSpec::parse("true"));
  double ef = 0, ep = 0;
  std::size_t count = 0;
  for (std::size_t n = 0; n < a.size(); ++n) {
    if (dense.points().objects[n] != 2) continue;
    const Vec3 want = torus.normal(dense.spec().world(dense.points().points[n]));
    ef += angle_deg(flat[n], want);
    ep += angle_deg(a[n], want);
    ++count;
  }
  ASSERT_GT(count, 500u);
  EXPECT_LT(ep, 0.5 * ef);
}

TEST(TruePhong, NonManifoldMeshIsRefusedWithTheMeshNamed) {
  // Two tetrahedra sharing an edge, allowed by the scene policy (allow_open).
  TriangleMesh m;
  m.V.resize(6, 3);
  m.V << 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 0, -1, 0, 0, 0, -1;
  m.F.resize(8, 3);
  m.F << 0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3, 0, 1, 4, 0, 5, 1, 0, 4, 5, 1, 5, 4;
  const SceneGeometry g = single_solid({"joined", m});
  EXPECT_NO_THROW(TrueNormals(g, false));
  try {
    TrueNormals tn(g, true);
    FAIL() << "no error";
  } catch (const InvalidInput& e) {
    const std::string w = e.what();
    EXPECT_NE(w.find("normals 'true:phong': mesh 'joined'"), std::string::npos) << w;
    EXPECT_NE(w.find("use 'true'"), std::string::npos) << w;
  }
}

}  // namespace
}  // namespace vox
