// SPDX-License-Identifier: GPL-3.0-or-later
// Normals of packed scenes (bit boxes), for grids too large for dense id grids: `tw` / `zh`
// read from the objects' bit boxes and `true` (TrueNormals needs only the grid and the ids).
// Bit-for-bit the dense results: the window terms below are built by the same formulas as
// normals.cpp's tw kernel (weight, 2^-40 rounding, order-free int64 sum), and the fallback
// follows the same documented order; tests compare both on random scenes.
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "tw_window.hpp"
#include "vox/core/error.hpp"
#include "vox/core/progress.hpp"
#include "vox/normals/normals.hpp"

namespace vox {
namespace {

constexpr int kMaxRadius = 16;

using detail::Fixed3;
using detail::kFixedScale;
using Term = detail::TwTerm;

std::vector<Term> tw_terms(const NormalSpec& s) {
  return detail::tw_window_terms(s);
}

Vec3 fallback_direction(const BoxBits& obj, Coord p) {
  static constexpr std::array<Coord, 6> kOrder = {
      {{0, 0, 1}, {0, 0, -1}, {0, 1, 0}, {0, -1, 0}, {1, 0, 0}, {-1, 0, 0}}};
  Vec3 s = Vec3::Zero();
  const Coord* first = nullptr;
  for (const Coord& o : kOrder)
    if (!obj.get(p + o)) {
      s += o.vec();
      if (!first) first = &o;
    }
  if (s != Vec3::Zero()) return s.normalized();
  if (first) return first->vec();
  return Vec3(0, 0, 1);
}

std::string coord_str(Coord c) {
  return "(" + std::to_string(c.i) + "," + std::to_string(c.j) + "," + std::to_string(c.k) + ")";
}

}  // namespace

std::vector<Vec3> estimate_normals(const PackedScene& scene, const SurfacePoints& points,
                                   const NormalSpec& spec, const SceneGeometry* geometry,
                                   NormalStats* stats) {
  if (spec.kind == NormalSpec::Kind::Pca || spec.kind == NormalSpec::Kind::CentralDifference)
    throw InvalidInput("normals '" + spec.name() + "' need the dense scene");
  if (points.objects.size() != points.points.size())
    throw InvalidInput("estimate_normals: " + std::to_string(points.points.size()) +
                       " points but " + std::to_string(points.objects.size()) + " object ids");
  // Object id -> index into scene.objects.
  std::vector<int> index(65536, -1);
  for (std::size_t n = 0; n < scene.objects.size(); ++n)
    index[scene.objects[n].info.id] = static_cast<int>(n);
  for (std::size_t n = 0; n < points.size(); ++n) {
    const ObjectId id = points.objects[n];
    if (!scene.spec.contains(points.points[n]))
      throw InvalidInput("estimate_normals: point " + coord_str(points.points[n]) +
                         " is outside the grid");
    if (id == 0 || index[id] < 0)
      throw InvalidInput("estimate_normals: point " + coord_str(points.points[n]) +
                         " has object id " + std::to_string(id) + ", not in the scene");
  }
  if (stats) *stats = NormalStats{points.size(), 0};
  if (spec.kind == NormalSpec::Kind::True) {
    if (!geometry) {
      if (points.size() == 0) return {};
      throw InvalidInput("normals '" + spec.name() +
                         "' need the source mesh or primitive of object " +
                         std::to_string(points.objects.front()));
    }
    return TrueNormals(*geometry, spec.phong).normals(scene.spec, points);
  }
  if (spec.radius < 1 || spec.radius > kMaxRadius)
    throw InvalidInput("estimate_normals '" + spec.name() + "': radius outside 1.." +
                       std::to_string(kMaxRadius));
  const std::vector<Term> terms = tw_terms(spec);
  const int r = spec.radius;
  std::vector<Vec3> out(points.size());
  std::vector<std::uint8_t> fell_back(points.size(), 0);
  ProgressScope progress("normals", points.size());
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, points.size(), 1024),
                    [&](const tbb::blocked_range<std::size_t>& range) {
                      std::vector<std::ptrdiff_t> row_delta(terms.size());
                      int cached = -1;
                      for (std::size_t n = range.begin(); n != range.end(); ++n) {
                        const int oi = index[points.objects[n]];
                        const BoxBits& B = scene.objects[oi].bits;
                        if (oi != cached) {
                          const auto& d = B.dims();
                          for (std::size_t t = 0; t < terms.size(); ++t)
                            row_delta[t] = (static_cast<std::ptrdiff_t>(terms[t].offset.j) +
                                            static_cast<std::ptrdiff_t>(d[1]) * terms[t].offset.k) *
                                           static_cast<std::ptrdiff_t>(B.words_per_row());
                          cached = oi;
                        }
                        const Coord p = points.points[n];
                        const Coord l = p - B.lo();
                        const auto& d = B.dims();
                        Fixed3 acc{0, 0, 0};
                        const bool interior = l.i >= r && l.j >= r && l.k >= r && l.i + r < d[0] &&
                                              l.j + r < d[1] && l.k + r < d[2];
                        if (interior) {
                          const std::uint64_t* base = B.row(l.j, l.k);
                          for (std::size_t t = 0; t < terms.size(); ++t) {
                            const int i = l.i + terms[t].offset.i;
                            if (!((base[row_delta[t] + (i >> 6)] >> (i & 63)) & 1u)) {
                              acc[0] += terms[t].value[0];
                              acc[1] += terms[t].value[1];
                              acc[2] += terms[t].value[2];
                            }
                          }
                        } else {
                          for (const Term& t : terms)
                            if (!B.get(p + t.offset)) {
                              acc[0] += t.value[0];
                              acc[1] += t.value[1];
                              acc[2] += t.value[2];
                            }
                        }
                        if (acc[0] == 0 && acc[1] == 0 && acc[2] == 0) {
                          out[n] = fallback_direction(B, p);
                          fell_back[n] = 1;
                        } else {
                          out[n] = Vec3(static_cast<double>(acc[0]), static_cast<double>(acc[1]),
                                        static_cast<double>(acc[2]))
                                       .normalized();
                        }
                      }
                      progress.advance(range.size());
                    });
  if (stats) {
    stats->points = points.size();
    stats->fallbacks =
        static_cast<std::size_t>(std::count(fell_back.begin(), fell_back.end(), std::uint8_t{1}));
  }
  return out;
}

}  // namespace vox
