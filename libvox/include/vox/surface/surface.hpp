// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// \file Surface extraction (S, I) and the named surface-topology checks of DESIGN.md.
/// Index space throughout. Z^3 − O is taken per object (another object's voxel is outside O).

#include <array>
#include <cstddef>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "vox/core/scene.hpp"

namespace vox {

/// Classify every voxel of every object: Surface if (border6) 6-adjacent / (border26)
/// 26-adjacent to a voxel not in the same object (out-of-grid counts as empty), else Inside.
/// Parallel (TBB), linear in the voxels.
ClassifiedScene classify(Scene scene, Border border = Border::Six);

/// Result of one named check on one object.
struct CheckResult {
  std::string name;           ///< e.g. "s26_touches_inside", "mr(26,6)"
  bool pass = true;
  std::size_t tested = 0;     ///< points (or configurations) examined
  std::size_t failed = 0;     ///< points (or configurations) that fail
  double fraction = 1.0;      ///< fraction that pass (tested − failed) / tested; 1 if tested=0
  std::vector<Coord> examples;           ///< up to max_examples failing voxels
  std::map<std::string, std::size_t> histogram;  ///< for class-style checks (mba_class)
  std::string detail;         ///< one short line, e.g. "Z^3-S has 3 6-components"
};

struct CheckOptions {
  int max_examples = 5;
};

/// Every named check on one object: o6_connected, s26_touches_inside, s6_touches_inside,
/// separating(6), separating(26), mr(26,6), mr(6,26), mba_class(26,6), mba_class(6,26),
/// simple(26,6), simple(6,26), well_composed(O), well_composed(I), tunnels26.
/// Deterministic; examples are the first failures in linear order.
std::vector<CheckResult> check_object(const ClassifiedScene& scene, ObjectId object,
                                      const CheckOptions& options = {});

/// Topological numbers on a 3×3×3 neighbourhood given as 27 booleans, index
/// (dx+1) + 3(dy+1) + 9(dz+1); the centre entry is ignored.
/// T26(x,X) = #26-components of X ∩ N*26(x); T6(x,X) = #6-components of X ∩ N*18(x)
/// 6-adjacent to x (Bertrand). x is (26,6)-simple iff T26(x,X)=1 and T6(x,X̄)=1;
/// (6,26)-simple iff T6(x,X)=1 and T26(x,X̄)=1.
int topological_number(const std::array<bool, 27>& X, Connectivity alpha);
bool is_simple(const std::array<bool, 27>& X, Connectivity kappa);

/// Morgenthaler–Rosenfeld simple surface point test for (m,n) ∈ {(26,6),(6,26)} on the full
/// 3×3×3 cube (DESIGN.md): S_nb = S ∩ N*26(p) given as 27 booleans.
bool is_mr_surface_point(const std::array<bool, 27>& S_nb, Connectivity m);

/// Malandain–Bertrand–Ayache class name from (C, C̄) = (T_κ(x,X), T_λ(x,X̄)).
std::string mba_class_name(int C, int Cbar);

}  // namespace vox
