// SPDX-License-Identifier: GPL-3.0-or-later
// Text form of Border: "6" and "26" round-trip; anything else fails naming both.
#include <gtest/gtest.h>

#include <string>

#include "vox/core/scene.hpp"

namespace vox {
namespace {

TEST(BorderNames, RoundTrip) {
  EXPECT_STREQ(to_string(Border::Six), "6");
  EXPECT_STREQ(to_string(Border::TwentySix), "26");
  for (Border b : {Border::Six, Border::TwentySix}) {
    EXPECT_EQ(parse_border(to_string(b)), b);
    EXPECT_EQ(std::to_string(static_cast<int>(b)), to_string(b));  // the enum's value
  }
}

TEST(BorderNames, OthersAreRejectedNamingTheValidValues) {
  for (const std::string bad : {"", "18", "six", "06", "26 ", "+6", "border6"}) {
    try {
      parse_border(bad);
      ADD_FAILURE() << "accepted '" << bad << "'";
    } catch (const InvalidInput& e) {
      const std::string msg = e.what();
      EXPECT_NE(msg.find("'" + bad + "'"), std::string::npos) << msg;
      EXPECT_NE(msg.find("6 or 26"), std::string::npos) << msg;
    }
  }
}

}  // namespace
}  // namespace vox
