// SPDX-License-Identifier: GPL-3.0-or-later
// Text forms of VoxelizeMethod and ComponentPolicy: every value round-trips, the names are the
// ones config files and command lines use, and anything else fails naming the valid values.
#include <gtest/gtest.h>

#include <string>
#include <utility>
#include <vector>

#include "vox/voxelize/voxelize.hpp"

namespace vox {
namespace {

template <class E, class Parse>
void expect_round_trips(const std::vector<std::pair<E, std::string>>& names, Parse parse) {
  for (const auto& [value, name] : names) {
    EXPECT_EQ(to_string(value), name);
    EXPECT_EQ(parse(name), value) << name;
  }
}

template <class E, class Parse>
void expect_rejected(const std::vector<std::pair<E, std::string>>& names, Parse parse,
                     const std::string& bad) {
  try {
    parse(bad);
    ADD_FAILURE() << "accepted '" << bad << "'";
  } catch (const InvalidInput& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("'" + bad + "'"), std::string::npos) << msg;
    for (const auto& [value, name] : names) EXPECT_NE(msg.find(name), std::string::npos) << msg;
  }
}

const std::vector<std::pair<VoxelizeMethod, std::string>> kMethods = {
    {VoxelizeMethod::Fast, "fast"},
    {VoxelizeMethod::Stabbing, "stabbing"},
    {VoxelizeMethod::PerVoxel, "per-voxel"}};
const std::vector<std::pair<ComponentPolicy, std::string>> kPolicies = {
    {ComponentPolicy::KeepAll, "keep-all"},
    {ComponentPolicy::KeepLargest, "keep-largest"},
    {ComponentPolicy::Fail, "fail"}};

TEST(VoxelizeNames, MethodsRoundTrip) {
  expect_round_trips(kMethods, parse_voxelize_method);
  for (const std::string bad : {"", "Fast", "per_voxel", " fast", "fast ", "pervoxel"})
    expect_rejected(kMethods, parse_voxelize_method, bad);
}

TEST(VoxelizeNames, ComponentPoliciesRoundTrip) {
  expect_round_trips(kPolicies, parse_component_policy);
  for (const std::string bad : {"", "keep_all", "Keep-All", "largest", "fail!", "keep-all "})
    expect_rejected(kPolicies, parse_component_policy, bad);
}

}  // namespace
}  // namespace vox
