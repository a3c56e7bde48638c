// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
#include <cstdio>
#include <memory>

#include "camera_option.hpp"
#include "common.hpp"
#include "vox/io/points.hpp"
#include "vox/visibility/visibility.hpp"

namespace vox::cli {

/// Camera, criterion, rays and normals options shared by visible / compare / render.
struct ViewArgs {
  std::string ortho, persp;
  std::string criterion = "halfspace";
  std::string rays = "26";
  std::string normals = "auto";
  int threads = 0;
  std::FILE* notes = stdout;  ///< where compute_view prints its notes (stderr under --json -)
  void add_to(CLI::App& app);
  /// Parse every option before any work: \throws UsageError naming the option and what it
  /// accepts (a missing camera too, unless `need_camera` is false).
  void validate(bool need_camera = true) const;
  Camera camera(const GridSpec& spec) const;
  /// The normal estimator for `ls`: --normals, or default_normals when it is `auto`.
  NormalSpec normal_spec(const LoadedScene& ls) const;
};

struct ViewResult {
  std::unique_ptr<Camera> camera;
  Criterion criterion;
  RayOptions rays;
  NormalSpec normal_spec;
  const SurfacePoints* points = nullptr;  ///< the scene's (LoadedScene::points), not a copy
  std::vector<Vec3> normals;
  std::vector<PointVisibility> visibility;
  double normal_seconds = 0, visibility_seconds = 0;
};

ViewResult compute_view(const LoadedScene& ls, const ViewArgs& v);
void print_view_summary(const ViewResult& r);
PointsPly to_ply(const LoadedScene& ls, const ViewResult& r);

Runner add_compare(CLI::App& app);
Runner add_render(CLI::App& app);

}  // namespace vox::cli
