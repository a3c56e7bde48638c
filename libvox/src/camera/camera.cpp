// SPDX-License-Identifier: GPL-3.0-or-later
#include "vox/camera/camera.hpp"

#include <Eigen/Geometry>

#include <charconv>
#include <cmath>
#include <vector>

namespace vox {
namespace {

bool finite3(const Vec3& v) {
  return std::isfinite(v.x()) && std::isfinite(v.y()) && std::isfinite(v.z());
}

std::string number_text(double x) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, x);  // shortest round-trip digits
  return std::string(buf, r.ptr);
}

std::string vec_text(const Vec3& v) {
  return number_text(v.x()) + "," + number_text(v.y()) + "," + number_text(v.z());
}

/// Where an error comes from: the factory ("orthographic camera") or the text being parsed
/// ("camera 'ortho:1,2'").
struct Context {
  std::string who;
  [[noreturn]] void fail(const std::string& what) const { throw InvalidInput(who + ": " + what); }
};

/// Image basis from the viewing direction (unit) and an up hint (zero: automatic).
void make_basis(const Vec3& forward, const Vec3& up_hint, const Context& ctx, Vec3& right,
                Vec3& up) {
  if (!finite3(up_hint)) ctx.fail("non-finite up vector");
  Vec3 hint = up_hint;
  if (hint.isZero(0.0)) {
    // World z, unless the view is (nearly) along z.
    hint = std::hypot(forward.x(), forward.y()) < 1e-6 ? Vec3(0, 1, 0) : Vec3(0, 0, 1);
  }
  right = forward.cross(hint);
  const double n = right.norm();
  if (!(n > 1e-12 * hint.norm())) ctx.fail("up vector parallel to the viewing direction");
  right /= n;
  up = right.cross(forward);
}

/// "perspective camera: what" -> "what" (the parsed text replaces the factory's name).
std::string strip_who(const std::string& msg) {
  const std::size_t k = msg.find(": ");
  return k == std::string::npos ? msg : msg.substr(k + 2);
}

std::vector<double> parse_numbers(const std::string& value, const Context& ctx,
                                  const char* expected) {
  std::vector<double> out;
  std::size_t start = 0;
  while (true) {
    std::size_t end = value.find(',', start);
    if (end == std::string::npos) end = value.size();
    std::size_t a = start, b = end;
    while (a < b && (value[a] == ' ' || value[a] == '\t')) ++a;
    while (b > a && (value[b - 1] == ' ' || value[b - 1] == '\t')) --b;
    const std::string field = value.substr(a, b - a);
    double x = 0;
    const char* first = field.data();
    if (!field.empty() && field[0] == '+') ++first;  // from_chars rejects a leading '+'
    const auto r = std::from_chars(first, field.data() + field.size(), x);
    if (field.empty() || r.ec != std::errc() || r.ptr != field.data() + field.size())
      ctx.fail(std::string("expected ") + expected + " comma-separated numbers; '" + field +
               "' is not a number");
    if (!std::isfinite(x)) ctx.fail("non-finite number '" + field + "'");
    out.push_back(x);
    if (end == value.size()) break;
    start = end + 1;
  }
  return out;
}

}  // namespace

Camera Camera::orthographic(const Vec3& direction, const Vec3& up_hint) {
  const Context ctx{"orthographic camera"};
  if (!finite3(direction)) ctx.fail("non-finite viewing direction " + vec_text(direction));
  const double m = direction.cwiseAbs().maxCoeff();
  if (!(m > 0.0)) ctx.fail("zero viewing direction");
  Camera c;
  c.m_kind = Kind::Orthographic;
  c.m_forward = (direction / m).normalized();  // scaled first: |d| may overflow
  make_basis(c.m_forward, up_hint, ctx, c.m_right, c.m_up);
  c.m_direction_arg = direction;
  c.m_up_arg = up_hint;
  return c;
}

Camera Camera::perspective(const Vec3& centre, const Vec3& look_at, const Vec3& up_hint,
                           double fov_deg) {
  const Context ctx{"perspective camera"};
  if (!finite3(centre)) ctx.fail("non-finite centre " + vec_text(centre));
  if (!finite3(look_at)) ctx.fail("non-finite look-at " + vec_text(look_at));
  if (!(fov_deg > 0.0 && fov_deg < 180.0))
    ctx.fail("field of view must be in (0, 180) degrees, not " + number_text(fov_deg));
  const Vec3 d = look_at - centre;
  const double n = d.norm();
  if (!(n > 0.0)) ctx.fail("look-at equals the centre " + vec_text(centre));
  Camera c;
  c.m_kind = Kind::Perspective;
  c.m_forward = d / n;
  make_basis(c.m_forward, up_hint, ctx, c.m_right, c.m_up);
  c.m_centre = centre;
  c.m_look_at = look_at;
  c.m_fov_deg = fov_deg;
  c.m_focal = 1.0 / std::tan(0.5 * fov_deg * M_PI / 180.0);
  c.m_direction_arg = c.m_forward;
  c.m_up_arg = up_hint;
  return c;
}

Vec3 Camera::to_viewer(const Vec3& p_ws) const {
  if (m_kind == Kind::Orthographic) return -m_forward;
  return (m_centre - p_ws).normalized();
}

Vec3 Camera::project(const Vec3& p_ws) const {
  if (m_kind == Kind::Orthographic)
    return Vec3(m_right.dot(p_ws), m_up.dot(p_ws), m_forward.dot(p_ws));
  const Vec3 d = p_ws - m_centre;
  const double depth = m_forward.dot(d);
  const double s = m_focal / depth;
  return Vec3(s * m_right.dot(d), s * m_up.dot(d), depth);
}

std::string to_string(const Camera& c) {
  // Built with append: GCC 12 warns (-Wrestrict, a false positive) on chained operator+.
  std::string s;
  if (c.m_kind == Camera::Kind::Orthographic) {
    s.append("ortho:").append(vec_text(c.m_direction_arg));
    if (!c.m_up_arg.isZero(0.0)) s.append(",").append(vec_text(c.m_up_arg));
    return s;
  }
  s.append("persp:").append(vec_text(c.m_centre)).append(",").append(vec_text(c.m_look_at));
  s.append(",").append(vec_text(c.m_up_arg)).append(",").append(number_text(c.m_fov_deg));
  return s;
}

namespace {

Camera parse_ortho_values(const std::string& values, const Context& ctx) {
  const std::vector<double> x = parse_numbers(values, ctx, "3 or 6");
  if (x.size() != 3 && x.size() != 6) ctx.fail("expected 3 or 6 comma-separated numbers");
  const Vec3 d(x[0], x[1], x[2]);
  if (d.isZero(0.0)) ctx.fail("zero viewing direction");
  const Vec3 up = x.size() == 6 ? Vec3(x[3], x[4], x[5]) : Vec3::Zero();
  try {
    return Camera::orthographic(d, up);
  } catch (const InvalidInput& e) {
    ctx.fail(strip_who(e.what()));
  }
}

Camera parse_persp_values(const std::string& values, const Vec3& default_look_at,
                          const Context& ctx) {
  const std::vector<double> x = parse_numbers(values, ctx, "3, 6, 9 or 10");
  if (x.size() != 3 && x.size() != 6 && x.size() != 9 && x.size() != 10)
    ctx.fail("expected 3, 6, 9 or 10 comma-separated numbers");
  const Vec3 centre(x[0], x[1], x[2]);
  const Vec3 look = x.size() >= 6 ? Vec3(x[3], x[4], x[5]) : default_look_at;
  const Vec3 up = x.size() >= 9 ? Vec3(x[6], x[7], x[8]) : Vec3::Zero();
  const double fov = x.size() == 10 ? x[9] : 40.0;
  if (!(fov > 0.0 && fov < 180.0))
    ctx.fail("field of view must be in (0, 180) degrees, not " + number_text(fov));
  if (look == centre) ctx.fail("look-at equals the centre");
  try {
    return Camera::perspective(centre, look, up, fov);
  } catch (const InvalidInput& e) {
    ctx.fail(strip_who(e.what()));
  }
}

}  // namespace

Camera parse_camera(const std::string& text, const Vec3& default_look_at) {
  const Context ctx{"camera '" + text + "'"};
  if (text.rfind("ortho:", 0) == 0) return parse_ortho_values(text.substr(6), ctx);
  if (text.rfind("persp:", 0) == 0) return parse_persp_values(text.substr(6), default_look_at, ctx);
  ctx.fail("expected ortho:DX,DY,DZ[,UX,UY,UZ] or persp:EX,EY,EZ[,LX,LY,LZ[,UX,UY,UZ[,FOV]]]");
}

}  // namespace vox
