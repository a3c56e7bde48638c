// SPDX-License-Identifier: GPL-3.0-or-later
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <random>

#include "vox/render/image.hpp"

namespace vox {
namespace {

namespace fs = std::filesystem;

TEST(Png, RoundTripDecodesToTheSamePixels) {
  std::mt19937 rng(3);
  RgbImage img(37, 21);
  for (auto& b : img.pixels) b = static_cast<std::uint8_t>(rng());
  const fs::path p = fs::temp_directory_path() / ("vox_png_" + std::to_string(::getpid()) + ".png");
  write_png(p, img);
  const RgbImage back = read_png(p);
  fs::remove(p);
  EXPECT_EQ(back, img);
}

TEST(Png, CorruptFileIsAnIoError) {
  const fs::path p = fs::temp_directory_path() / ("vox_bad_" + std::to_string(::getpid()) + ".png");
  std::ofstream(p, std::ios::binary) << "\x89PNG\r\n\x1a\n garbage";
  EXPECT_THROW(read_png(p), IoError);
  fs::remove(p);
  EXPECT_THROW(read_png("/nonexistent.png"), IoError);
}

TEST(Text, GlyphsAreDrawnInsideTheirCell) {
  RgbImage img(40, 10);
  draw_text(img, 1, 1, "Hi", {0, 0, 0});
  int dark = 0;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x)
      if (img.at(x, y)[0] == 0) {
        ++dark;
        EXPECT_LT(x, 1 + text_width("Hi"));
        EXPECT_GE(y, 1);
        EXPECT_LT(y, 8);
      }
  // 'H' has 7+7+3 = 17 pixels on, 'i' has 1+3+... count from the glyph rows: 4,0,12,4,4,4,14
  EXPECT_EQ(dark, 17 + (1 + 0 + 2 + 1 + 1 + 1 + 3));
}

TEST(Compose, CropMagnifyRepeatsPixels) {
  RgbImage img(4, 4);
  img.set(1, 2, {10, 20, 30});
  const RgbImage m = crop_magnify(img, 1, 2, 2, 1, 3);
  ASSERT_EQ(m.width, 6);
  ASSERT_EQ(m.height, 3);
  for (int y = 0; y < 3; ++y)
    for (int x = 0; x < 3; ++x) EXPECT_EQ(m.at(x, y), (Rgb{10, 20, 30}));
  EXPECT_EQ(m.at(3, 0), (Rgb{255, 255, 255}));
}

TEST(Compose, PanelsArePlacedInAGrid) {
  RgbImage a(10, 10, {255, 0, 0}), b(10, 10, {0, 0, 255});
  const RgbImage g = compose_panels({a, b, a, b}, {"a", "b", "c", "d"}, 2);
  int red = 0, blue = 0;
  for (int y = 0; y < g.height; ++y)
    for (int x = 0; x < g.width; ++x) {
      red += g.at(x, y) == Rgb{255, 0, 0};
      blue += g.at(x, y) == Rgb{0, 0, 255};
    }
  EXPECT_EQ(red, 200);
  EXPECT_EQ(blue, 200);
}

}  // namespace
}  // namespace vox
