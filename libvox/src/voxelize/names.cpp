// SPDX-License-Identifier: GPL-3.0-or-later
// Text forms of VoxelizeMethod and ComponentPolicy.
#include "vox/core/error.hpp"
#include "vox/voxelize/voxelize.hpp"

namespace vox {

const char* to_string(VoxelizeMethod method) {
  switch (method) {
    case VoxelizeMethod::Fast:
      return "fast";
    case VoxelizeMethod::Stabbing:
      return "stabbing";
    case VoxelizeMethod::PerVoxel:
      return "per-voxel";
  }
  return "fast";
}

VoxelizeMethod parse_voxelize_method(const std::string& text) {
  if (text == "fast") return VoxelizeMethod::Fast;
  if (text == "stabbing") return VoxelizeMethod::Stabbing;
  if (text == "per-voxel") return VoxelizeMethod::PerVoxel;
  throw InvalidInput("unknown voxelization method '" + text +
                     "' (expected fast, stabbing or per-voxel)");
}

const char* to_string(ComponentPolicy policy) {
  switch (policy) {
    case ComponentPolicy::KeepAll:
      return "keep-all";
    case ComponentPolicy::KeepLargest:
      return "keep-largest";
    case ComponentPolicy::Fail:
      return "fail";
  }
  return "keep-all";
}

ComponentPolicy parse_component_policy(const std::string& text) {
  if (text == "keep-all") return ComponentPolicy::KeepAll;
  if (text == "keep-largest") return ComponentPolicy::KeepLargest;
  if (text == "fail") return ComponentPolicy::Fail;
  throw InvalidInput("unknown component policy '" + text +
                     "' (expected keep-all, keep-largest or fail)");
}

}  // namespace vox
