// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// \file Normal estimators (DESIGN.md, Normals): one outward unit vector per surface point.
/// Estimators work in index space (the grid is isotropic, so index-space and world-space
/// directions coincide); `true` normals come from the world-space solids.

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "vox/core/scene.hpp"
#include "vox/voxelize/voxelize.hpp"

namespace vox {

/// The surface points of a classified scene in linear (x-fastest) order, with their objects.
/// This order is the order of every per-point array (normals, visibility results, PLY rows).
struct SurfacePoints {
  std::vector<Coord> points;
  std::vector<ObjectId> objects;
  std::size_t size() const { return points.size(); }
};
SurfacePoints surface_points(const ClassifiedScene& scene);

/// The continuous solids the objects came from (world space), for `true` normals and the
/// exact references: solid_of[id] indexes `solids` (−1: none, e.g. a volume loaded from file).
struct SceneGeometry {
  std::vector<SceneInput> solids;
  std::vector<int> solid_of;  ///< indexed by ObjectId
  bool has_solid(ObjectId id) const {
    return id < solid_of.size() && solid_of[id] >= 0;
  }
  /// From voxelize_scene's inputs and report (every object of input n gets solid n).
  static SceneGeometry from(const std::vector<SceneInput>& inputs, const VoxelizeReport& report);
};

/// Which estimator, with its parameters. Text form (CLI, configs, result tables):
///   "true" | "zh" | "tw" | "tw:r=3,win=ball,w=gauss" | "pca:r=3" | "cd" ...
/// tw parameters: r (radius in voxels, default 2), win ∈ {cube, ball} (default cube),
/// w ∈ {one, inv, hat, gauss} (default one; hat = max(0, 1 − d/(r+1)); gauss = exp(−d²/(2σ²))
/// with σ = r/2). zh ≡ tw:r=1,win=cube,w=one.
struct NormalSpec {
  enum class Kind { True, ThurmerWuthrich, Pca, CentralDifference };
  enum class Window { Cube, Ball };
  enum class Weight { One, InverseDistance, Hat, Gauss };
  Kind kind = Kind::ThurmerWuthrich;
  int radius = 2;
  Window window = Window::Cube;
  Weight weight = Weight::One;
  /// Canonical name with every parameter, e.g. "tw:r=2,win=cube,w=one", "zh", "true".
  std::string name() const;
  /// \throws InvalidInput naming the bad part.
  static NormalSpec parse(const std::string& text);
};

/// Estimate normals for `points` (usually surface_points(scene)). `tw` sums over empty
/// points q (not in p's object) of the window: N = normalize(Σ w(|q−p|)(q−p)/|q−p|); a zero
/// sum falls back to the nearest-empty 6-neighbour direction (documented; never NaN).
/// `true` requires geometry (InvalidInput otherwise). Parallel (TBB), deterministic.
std::vector<Vec3> estimate_normals(const ClassifiedScene& scene, const SurfacePoints& points,
                                   const NormalSpec& spec, const SceneGeometry* geometry = nullptr);

/// The same `tw` vector summed the other way: −Σ w(|q−p|)(q−p)/|q−p| over object points q
/// in the window (equal in a symmetric window; a unit test). Slow path, for tests.
Vec3 tw_object_sum(const ClassifiedScene& scene, Coord p, const NormalSpec& spec);

/// Angular error statistics in degrees.
struct AngularError {
  double mean = 0, rms = 0, p95 = 0, max = 0;
  std::size_t count = 0;
};
AngularError angular_error(const std::vector<Vec3>& estimate, const std::vector<Vec3>& truth);

}  // namespace vox
