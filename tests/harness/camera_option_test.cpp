// SPDX-License-Identifier: GPL-3.0-or-later
// The command-line camera text (camera_option.hpp): it is what committed result files record,
// so every camera recorded in results/conjecture/cases.csv must parse and print back to the
// same text, character for character.
#include <gtest/gtest.h>

#include <cstddef>
#include <filesystem>
#include <fstream>
#include <string>

#include "camera_option.hpp"

namespace vox {
namespace {

TEST(CameraOption, IsTheLibraryTextFormWithOptionNames) {
  const Camera o = Camera::orthographic(Vec3(0, 0, -1));
  EXPECT_EQ(camera_option(o), "--ortho 0,0,-1");
  EXPECT_EQ(camera_option(Camera::orthographic(Vec3(0.1, 0.2, -0.3), Vec3(0, 1, 0))),
            "--ortho 0.1,0.2,-0.3,0,1,0");
  const Camera p = Camera::perspective(Vec3(0.5, 0.5, 3), Vec3(0.5, 0.5, 0.5), Vec3(0, 1, 0), 40);
  EXPECT_EQ(camera_option(p), "--persp 0.5,0.5,3,0.5,0.5,0.5,0,1,0,40");
  EXPECT_EQ(parse_camera_option("--ortho", "0,0,-1"), o);
  EXPECT_EQ(parse_camera_option("--persp", "0.5,0.5,3", Vec3(0.5, 0.5, 0.5)),
            Camera::perspective(Vec3(0.5, 0.5, 3), Vec3(0.5, 0.5, 0.5)));
  EXPECT_THROW(parse_camera_option("--ortho", "1,2"), InvalidInput);
  EXPECT_THROW(parse_camera_option("--camera", "0,0,-1"), InvalidInput);
  EXPECT_THROW(parse_camera_option("ortho", "0,0,-1"), InvalidInput);
}

TEST(CameraOption, RecordedResultTextRoundTrips) {
  const std::filesystem::path csv =
      std::filesystem::path(VOX_SOURCE_DIR) / "results" / "conjecture" / "cases.csv";
  std::ifstream in(csv);
  if (!in) GTEST_SKIP() << "no " << csv;
  std::string line;
  std::size_t ortho = 0, persp = 0;
  while (std::getline(in, line)) {
    // The camera column is the only quoted field that starts with "--".
    const std::size_t a = line.find(",\"--");
    if (a == std::string::npos) continue;
    const std::size_t b = line.find('"', a + 2);
    ASSERT_NE(b, std::string::npos) << line;
    const std::string text = line.substr(a + 2, b - a - 2);
    const std::size_t space = text.find(' ');
    ASSERT_NE(space, std::string::npos) << text;
    const Camera c = parse_camera_option(text.substr(0, space), text.substr(space + 1));
    ASSERT_EQ(camera_option(c), text);
    (c.is_perspective() ? persp : ortho) += 1;
  }
  EXPECT_GT(ortho, 0u);
  EXPECT_GT(persp, 0u);
}

}  // namespace
}  // namespace vox
