// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// \file RGB images, PNG I/O (libpng) and panel composition with text labels.

#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "vox/core/error.hpp"

namespace vox {

using Rgb = std::array<std::uint8_t, 3>;

/// 8-bit RGB image, row-major, row 0 at the top.
struct RgbImage {
  int width = 0, height = 0;
  std::vector<std::uint8_t> pixels;  ///< width * height * 3
  RgbImage() = default;
  RgbImage(int w, int h, Rgb fill = {255, 255, 255});
  Rgb at(int x, int y) const {
    const std::size_t o = 3 * (static_cast<std::size_t>(y) * width + x);
    return {pixels[o], pixels[o + 1], pixels[o + 2]};
  }
  void set(int x, int y, Rgb c) {
    if (x < 0 || y < 0 || x >= width || y >= height) return;
    const std::size_t o = 3 * (static_cast<std::size_t>(y) * width + x);
    pixels[o] = c[0], pixels[o + 1] = c[1], pixels[o + 2] = c[2];
  }
  bool operator==(const RgbImage&) const = default;
};

/// Write a PNG atomically. \throws IoError.
void write_png(const std::filesystem::path& path, const RgbImage& image);
/// Read an 8-bit RGB or RGBA (alpha dropped), gray or palette PNG. \throws IoError.
RgbImage read_png(const std::filesystem::path& path);

/// Draw text with the built-in 5×7 pixel font (ASCII 32..126), scaled by `scale`.
void draw_text(RgbImage& image, int x, int y, const std::string& text, Rgb colour, int scale = 1);
/// Width in pixels of `text` drawn at `scale`.
int text_width(const std::string& text, int scale = 1);

/// Nearest-neighbour magnification of the rectangle [x0, x0+w) × [y0, y0+h) by `factor`.
RgbImage crop_magnify(const RgbImage& image, int x0, int y0, int w, int h, int factor);

/// One entry of a colour legend: a filled square of `colour` and its label.
struct LegendEntry {
  Rgb colour;
  std::string label;
};

/// `image` with a legend strip added below it: one 9×9 square (with a dark outline) and label
/// (5×7 font) per entry, left to right, wrapped into rows of at most the image's width (an entry
/// wider than that gets a row of its own and widens the image). Entries keep their order.
RgbImage add_legend(const RgbImage& image, const std::vector<LegendEntry>& entries);

/// Grid of panels (rows × cols, row-major `panels`), each with a caption above it; panels of
/// different sizes are centred in their cell. An optional title runs across the top.
RgbImage compose_panels(const std::vector<RgbImage>& panels,
                        const std::vector<std::string>& captions, int cols,
                        const std::string& title = {});

}  // namespace vox
