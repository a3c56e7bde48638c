// SPDX-License-Identifier: GPL-3.0-or-later
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <cmath>
#include <functional>
#include <random>

#include "vox/camera/camera.hpp"

namespace vox {
namespace {

void expect_orthonormal_basis(const Camera& c) {
  EXPECT_NEAR(c.forward().norm(), 1.0, 1e-15);
  EXPECT_NEAR(c.right().norm(), 1.0, 1e-15);
  EXPECT_NEAR(c.up().norm(), 1.0, 1e-15);
  EXPECT_NEAR(c.forward().dot(c.right()), 0.0, 1e-15);
  EXPECT_NEAR(c.forward().dot(c.up()), 0.0, 1e-15);
  EXPECT_NEAR(c.right().dot(c.up()), 0.0, 1e-15);
  // Right-handed: right × up = −forward (the viewer looks along forward).
  EXPECT_TRUE(c.right().cross(c.up()).isApprox(-c.forward(), 1e-14));
}

std::string message_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const InvalidInput& e) {
    return e.what();
  }
  return "(no exception)";
}

TEST(Camera, OrthographicToViewerIsMinusDirection) {
  const Camera c = Camera::orthographic(Vec3(0, 0, -2));
  EXPECT_EQ(c.kind(), Camera::Kind::Orthographic);
  EXPECT_FALSE(c.is_perspective());
  EXPECT_EQ(c.to_viewer(Vec3(5, -3, 1)), Vec3(0, 0, 1));
  EXPECT_EQ(c.forward(), Vec3(0, 0, -1));
  // Looking along −z: automatic up is y, right is x.
  EXPECT_TRUE(c.right().isApprox(Vec3(1, 0, 0)));
  EXPECT_TRUE(c.up().isApprox(Vec3(0, 1, 0)));
  expect_orthonormal_basis(c);
}

TEST(Camera, AutomaticUpIsWorldZ) {
  const Camera c = Camera::orthographic(Vec3(1, 0, 0));
  EXPECT_TRUE(c.up().isApprox(Vec3(0, 0, 1)));
  EXPECT_TRUE(c.right().isApprox(Vec3(0, -1, 0)));
  const Camera h = Camera::orthographic(Vec3(1, 2, -3), Vec3(0, 1, 0));
  EXPECT_GT(h.up().dot(Vec3(0, 1, 0)), 0.0);
  expect_orthonormal_basis(h);
}

TEST(Camera, PerspectiveToViewerIsUnitAndPointsAtTheCentre) {
  const Vec3 centre(3, 4, 20);
  const Camera c = Camera::perspective(centre, Vec3(3, 4, 0));
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> x(-50, 50);
  for (int n = 0; n < 1000; ++n) {
    const Vec3 p(x(rng), x(rng), x(rng));
    const Vec3 r = c.to_viewer(p);
    EXPECT_NEAR(r.norm(), 1.0, 1e-15);
    EXPECT_TRUE(r.isApprox((centre - p).normalized(), 1e-15));
    EXPECT_NEAR(r.cross(centre - p).norm(), 0.0, 1e-12 * (centre - p).norm());
  }
  expect_orthonormal_basis(c);
}

TEST(Camera, ProjectLookAtIsOnTheAxis) {
  const Vec3 centre(10, -5, 7), look(1, 2, 3);
  const Camera c = Camera::perspective(centre, look, Vec3::Zero(), 60);
  const Vec3 q = c.project(look);
  EXPECT_NEAR(q.x(), 0.0, 1e-14);
  EXPECT_NEAR(q.y(), 0.0, 1e-14);
  EXPECT_NEAR(q.z(), (look - centre).norm(), 1e-13);
  // A point at the top edge of the field of view projects to v = 1.
  const double d = (look - centre).norm();
  const Vec3 top = look + c.up() * d * std::tan(30.0 * M_PI / 180.0);
  EXPECT_NEAR(c.project(top).y(), 1.0, 1e-13);
  EXPECT_NEAR(c.project(top).x(), 0.0, 1e-13);
  // Depth grows away from the viewer.
  EXPECT_GT(c.project(look + c.forward()).z(), q.z());
  // Orthographic: u, v are world units along right and up.
  const Camera o = Camera::orthographic(Vec3(0, 0, -1));
  EXPECT_TRUE(o.project(Vec3(2, 3, 4)).isApprox(Vec3(2, 3, -4)));
}

TEST(Camera, FrontFacing) {
  const Camera o = Camera::orthographic(Vec3(0, 0, -1));
  EXPECT_TRUE(o.is_front_facing(Vec3(1, 1, 1), Vec3(0, 0, 1)));
  EXPECT_FALSE(o.is_front_facing(Vec3(1, 1, 1), Vec3(0, 0, -1)));
  EXPECT_FALSE(o.is_front_facing(Vec3(1, 1, 1), Vec3(1, 0, 0)));  // cos δ = 0: back facing
  const Camera p = Camera::perspective(Vec3(0, 0, 10), Vec3(0, 0, 0));
  EXPECT_TRUE(p.is_front_facing(Vec3(5, 0, 0), Vec3(0, 0, 1)));
  EXPECT_TRUE(p.is_front_facing(Vec3(5, 0, 0), Vec3(-1, 0, 0.01)));
  EXPECT_FALSE(p.is_front_facing(Vec3(5, 0, 0), Vec3(1, 0, 0)));
}

TEST(Camera, TextFormRoundTrips) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> x(-3, 3);
  for (int n = 0; n < 500; ++n) {
    const Vec3 d(x(rng), x(rng), x(rng)), up(x(rng), x(rng), x(rng));
    const Camera o = n % 2 ? Camera::orthographic(d) : Camera::orthographic(d, up);
    const std::string s = to_string(o);
    ASSERT_EQ(s.rfind("ortho:", 0), 0u) << s;
    EXPECT_EQ(parse_camera(s), o) << s;
    const double fov = 1 + 178 * (x(rng) + 3) / 6;
    const Camera p = Camera::perspective(d * 10, up, n % 2 ? Vec3::Zero() : Vec3(0, 1, 0), fov);
    const std::string t = to_string(p);
    ASSERT_EQ(t.rfind("persp:", 0), 0u) << t;
    EXPECT_EQ(parse_camera(t, Vec3(7, 7, 7)), p) << t;  // all 10 numbers: no default used
  }
  EXPECT_EQ(to_string(Camera::orthographic(Vec3(0, 0, -1))), "ortho:0,0,-1");
  EXPECT_EQ(to_string(Camera::orthographic(Vec3(0, 0, -1), Vec3(0, 1, 0))), "ortho:0,0,-1,0,1,0");
  EXPECT_EQ(
      to_string(Camera::perspective(Vec3(0.5, 0.5, 3), Vec3(0.5, 0.5, 0.5), Vec3(0, 1, 0), 40)),
      "persp:0.5,0.5,3,0.5,0.5,0.5,0,1,0,40");
  EXPECT_EQ(to_string(Camera::orthographic(Vec3(0.1, 0.2, -0.3))), "ortho:0.1,0.2,-0.3");
}

TEST(Camera, ParsePerspDefaults) {
  const Camera c = parse_camera("persp:1, 2, 30", Vec3(1, 2, 3));
  EXPECT_EQ(c.look_at(), Vec3(1, 2, 3));
  EXPECT_EQ(c.fov_deg(), 40.0);
  EXPECT_EQ(c.centre(), Vec3(1, 2, 30));
  const Camera d = parse_camera("persp:1,2,30,0,0,0,0,0,1,+75.5", Vec3(1, 2, 3));
  EXPECT_EQ(d.fov_deg(), 75.5);
  EXPECT_EQ(d.look_at(), Vec3::Zero());
  EXPECT_EQ(parse_camera("persp:1,2,30,0,0,0,1,0,0"),
            Camera::perspective(Vec3(1, 2, 30), Vec3::Zero(), Vec3(1, 0, 0), 40.0));
}

TEST(Camera, ParseErrorsNameTheText) {
  EXPECT_EQ(message_of([] { parse_camera("ortho:1,2"); }),
            "camera 'ortho:1,2': expected 3 or 6 comma-separated numbers");
  EXPECT_EQ(message_of([] { parse_camera("ortho:0,0,0"); }),
            "camera 'ortho:0,0,0': zero viewing direction");
  EXPECT_EQ(message_of([] { parse_camera("ortho:1,nan,0"); }),
            "camera 'ortho:1,nan,0': non-finite number 'nan'");
  EXPECT_EQ(message_of([] { parse_camera("ortho:1,x,0"); }),
            "camera 'ortho:1,x,0': expected 3 or 6 comma-separated numbers; 'x' is not a number");
  EXPECT_EQ(message_of([] { parse_camera("ortho:0,0,1,0,0,2"); }),
            "camera 'ortho:0,0,1,0,0,2': up vector parallel to the viewing direction");
  EXPECT_EQ(message_of([] { parse_camera("persp:1,2,3,4,5,6,0,0,1,180"); }),
            "camera 'persp:1,2,3,4,5,6,0,0,1,180': field of view must be in (0, 180) degrees, "
            "not 180");
  EXPECT_EQ(message_of([] { parse_camera("persp:1,2,3,4,5"); }),
            "camera 'persp:1,2,3,4,5': expected 3, 6, 9 or 10 comma-separated numbers");
  EXPECT_EQ(message_of([] { parse_camera("persp:1,2,3", Vec3(1, 2, 3)); }),
            "camera 'persp:1,2,3': look-at equals the centre");
  EXPECT_EQ(message_of([] { parse_camera("persp:1,2,3,"); }),
            "camera 'persp:1,2,3,': expected 3, 6, 9 or 10 comma-separated numbers; '' is not a "
            "number");
  for (const char* bad : {"", "0,0,-1", "ortho 0,0,-1", "Ortho:0,0,-1", "--ortho 0,0,-1"}) {
    EXPECT_EQ(message_of([&] { parse_camera(bad); }),
              std::string("camera '") + bad +
                  "': expected ortho:DX,DY,DZ[,UX,UY,UZ] or "
                  "persp:EX,EY,EZ[,LX,LY,LZ[,UX,UY,UZ[,FOV]]]");
  }
}

TEST(Camera, FactoriesRejectBadInput) {
  EXPECT_THROW(Camera::orthographic(Vec3::Zero()), InvalidInput);
  EXPECT_THROW(Camera::orthographic(Vec3(NAN, 0, 1)), InvalidInput);
  EXPECT_THROW(Camera::orthographic(Vec3(0, 0, 1), Vec3(0, 0, -3)), InvalidInput);
  EXPECT_THROW(Camera::orthographic(Vec3(0, 0, 1), Vec3(INFINITY, 0, 0)), InvalidInput);
  EXPECT_THROW(Camera::perspective(Vec3(1, 1, 1), Vec3(1, 1, 1)), InvalidInput);
  EXPECT_THROW(Camera::perspective(Vec3(1, 1, NAN), Vec3(0, 0, 0)), InvalidInput);
  EXPECT_THROW(Camera::perspective(Vec3(1, 1, 1), Vec3(0, 0, 0), Vec3::Zero(), 0.0), InvalidInput);
  EXPECT_THROW(Camera::perspective(Vec3(1, 1, 1), Vec3(0, 0, 0), Vec3::Zero(), NAN), InvalidInput);
  EXPECT_THROW(Camera::perspective(Vec3(1, 1, 1), Vec3(0, 0, 0), Vec3::Zero(), 200), InvalidInput);
  // Huge but finite direction: normalized without overflow.
  const Camera c = Camera::orthographic(Vec3(1e300, 1e300, 0));
  EXPECT_NEAR(c.forward().norm(), 1.0, 1e-15);
  // Along ±z the automatic up is y.
  EXPECT_TRUE(Camera::perspective(Vec3(0, 0, 5), Vec3::Zero()).up().isApprox(Vec3(0, 1, 0)));
}

}  // namespace
}  // namespace vox
