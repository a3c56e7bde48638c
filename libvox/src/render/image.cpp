// SPDX-License-Identifier: GPL-3.0-or-later
#include "vox/render/image.hpp"

#include <png.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <memory>

namespace vox {

namespace fs = std::filesystem;

RgbImage::RgbImage(int w, int h, Rgb fill) : width(w), height(h) {
  if (w < 0 || h < 0) throw InvalidInput("image size must be non-negative");
  pixels.resize(static_cast<std::size_t>(w) * h * 3);
  for (std::size_t o = 0; o < pixels.size(); o += 3)
    pixels[o] = fill[0], pixels[o + 1] = fill[1], pixels[o + 2] = fill[2];
}

namespace {

// libpng reports through these; the error is turned into our IoError after the longjmp, so
// nothing is printed.
void png_silent_error(png_structp png, png_const_charp) {
  png_longjmp(png, 1);
}
void png_silent_warning(png_structp, png_const_charp) {}

struct FileCloser {
  void operator()(std::FILE* f) const {
    if (f) std::fclose(f);
  }
};

}  // namespace

void write_png(const fs::path& path, const RgbImage& img) {
  if (img.width <= 0 || img.height <= 0) throw InvalidInput(path.string() + ": empty image");
  const fs::path tmp = path.string() + ".tmp." + std::to_string(::getpid());
  volatile bool ok = false;  // survives libpng's longjmp
  {
    std::unique_ptr<std::FILE, FileCloser> f(std::fopen(tmp.c_str(), "wb"));
    if (!f) throw IoError(path.string() + ": cannot open for writing");
    png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, png_silent_error,
                                              png_silent_warning);
    png_infop info = png ? png_create_info_struct(png) : nullptr;
    if (png && info && !setjmp(png_jmpbuf(png))) {
      png_init_io(png, f.get());
      png_set_IHDR(png, info, static_cast<png_uint_32>(img.width),
                   static_cast<png_uint_32>(img.height), 8, PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE,
                   PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
      png_write_info(png, info);
      for (int y = 0; y < img.height; ++y)
        png_write_row(png, img.pixels.data() + 3 * static_cast<std::size_t>(y) * img.width);
      png_write_end(png, nullptr);
      ok = true;
    }
    png_destroy_write_struct(&png, &info);
    ok = ok && std::fflush(f.get()) == 0;
  }
  std::error_code ec;
  if (!ok) {
    fs::remove(tmp, ec);
    throw IoError(path.string() + ": PNG write failed");
  }
  fs::rename(tmp, path, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw IoError(path.string() + ": cannot rename temporary file into place");
  }
}

RgbImage read_png(const fs::path& path) {
  std::unique_ptr<std::FILE, FileCloser> f(std::fopen(path.c_str(), "rb"));
  if (!f) throw IoError(path.string() + ": cannot open");
  png_byte sig[8];
  if (std::fread(sig, 1, 8, f.get()) != 8 || png_sig_cmp(sig, 0, 8))
    throw IoError(path.string() + ": not a PNG file");
  png_structp png =
      png_create_read_struct(PNG_LIBPNG_VER_STRING, nullptr, png_silent_error, png_silent_warning);
  png_infop info = png ? png_create_info_struct(png) : nullptr;
  RgbImage img;
  volatile bool ok = false;  // survives libpng's longjmp
  if (png && info && !setjmp(png_jmpbuf(png))) {
    png_init_io(png, f.get());
    png_set_sig_bytes(png, 8);
    png_read_info(png, info);
    const auto w = png_get_image_width(png, info), h = png_get_image_height(png, info);
    if (w > (1u << 15) || h > (1u << 15)) png_error(png, "image too large");
    png_set_strip_16(png);
    png_set_palette_to_rgb(png);
    png_set_expand_gray_1_2_4_to_8(png);
    png_set_gray_to_rgb(png);
    png_set_strip_alpha(png);
    png_read_update_info(png, info);
    if (png_get_rowbytes(png, info) != 3 * w) png_error(png, "unsupported PNG layout");
    img = RgbImage(static_cast<int>(w), static_cast<int>(h));
    std::vector<png_bytep> rows(h);
    for (png_uint_32 y = 0; y < h; ++y) rows[y] = img.pixels.data() + 3 * std::size_t(y) * w;
    png_read_image(png, rows.data());
    png_read_end(png, nullptr);
    ok = true;
  }
  png_destroy_read_struct(&png, &info, nullptr);
  if (!ok) throw IoError(path.string() + ": corrupt or unsupported PNG");
  return img;
}

namespace {

// 5×7 font, ASCII 32..126; each glyph is 7 rows of 5 bits (bit 4 = leftmost column).
constexpr std::uint8_t kFont[95][7] = {
    {0, 0, 0, 0, 0, 0, 0},        {4, 4, 4, 4, 4, 0, 4},        {10, 10, 0, 0, 0, 0, 0},
    {10, 31, 10, 10, 31, 10, 0},  {4, 15, 20, 14, 5, 30, 4},    {24, 25, 2, 4, 8, 19, 3},
    {12, 18, 20, 8, 21, 18, 13},  {4, 4, 0, 0, 0, 0, 0},        {2, 4, 8, 8, 8, 4, 2},
    {8, 4, 2, 2, 2, 4, 8},        {0, 4, 21, 14, 21, 4, 0},     {0, 4, 4, 31, 4, 4, 0},
    {0, 0, 0, 0, 12, 4, 8},       {0, 0, 0, 31, 0, 0, 0},       {0, 0, 0, 0, 0, 12, 12},
    {0, 1, 2, 4, 8, 16, 0},       {14, 17, 19, 21, 25, 17, 14}, {4, 12, 4, 4, 4, 4, 14},
    {14, 17, 1, 2, 4, 8, 31},     {31, 2, 4, 2, 1, 17, 14},     {2, 6, 10, 18, 31, 2, 2},
    {31, 16, 30, 1, 1, 17, 14},   {6, 8, 16, 30, 17, 17, 14},   {31, 1, 2, 4, 8, 8, 8},
    {14, 17, 17, 14, 17, 17, 14}, {14, 17, 17, 15, 1, 2, 12},   {0, 12, 12, 0, 12, 12, 0},
    {0, 12, 12, 0, 12, 4, 8},     {2, 4, 8, 16, 8, 4, 2},       {0, 0, 31, 0, 31, 0, 0},
    {8, 4, 2, 1, 2, 4, 8},        {14, 17, 1, 2, 4, 0, 4},      {14, 17, 1, 13, 21, 21, 14},
    {14, 17, 17, 17, 31, 17, 17}, {30, 17, 17, 30, 17, 17, 30}, {14, 17, 16, 16, 16, 17, 14},
    {28, 18, 17, 17, 17, 18, 28}, {31, 16, 16, 30, 16, 16, 31}, {31, 16, 16, 30, 16, 16, 16},
    {14, 17, 16, 23, 17, 17, 15}, {17, 17, 17, 31, 17, 17, 17}, {14, 4, 4, 4, 4, 4, 14},
    {7, 2, 2, 2, 2, 18, 12},      {17, 18, 20, 24, 20, 18, 17}, {16, 16, 16, 16, 16, 16, 31},
    {17, 27, 21, 21, 17, 17, 17}, {17, 17, 25, 21, 19, 17, 17}, {14, 17, 17, 17, 17, 17, 14},
    {30, 17, 17, 30, 16, 16, 16}, {14, 17, 17, 17, 21, 18, 13}, {30, 17, 17, 30, 20, 18, 17},
    {15, 16, 16, 14, 1, 1, 30},   {31, 4, 4, 4, 4, 4, 4},       {17, 17, 17, 17, 17, 17, 14},
    {17, 17, 17, 17, 17, 10, 4},  {17, 17, 17, 21, 21, 21, 10}, {17, 17, 10, 4, 10, 17, 17},
    {17, 17, 17, 10, 4, 4, 4},    {31, 1, 2, 4, 8, 16, 31},     {14, 8, 8, 8, 8, 8, 14},
    {0, 16, 8, 4, 2, 1, 0},       {14, 2, 2, 2, 2, 2, 14},      {4, 10, 17, 0, 0, 0, 0},
    {0, 0, 0, 0, 0, 0, 31},       {8, 4, 2, 0, 0, 0, 0},        {0, 0, 14, 1, 15, 17, 15},
    {16, 16, 22, 25, 17, 17, 30}, {0, 0, 14, 16, 16, 17, 14},   {1, 1, 13, 19, 17, 17, 15},
    {0, 0, 14, 17, 31, 16, 14},   {6, 9, 8, 28, 8, 8, 8},       {0, 15, 17, 17, 15, 1, 14},
    {16, 16, 22, 25, 17, 17, 17}, {4, 0, 12, 4, 4, 4, 14},      {2, 0, 6, 2, 2, 18, 12},
    {16, 16, 18, 20, 24, 20, 18}, {12, 4, 4, 4, 4, 4, 14},      {0, 0, 26, 21, 21, 17, 17},
    {0, 0, 22, 25, 17, 17, 17},   {0, 0, 14, 17, 17, 17, 14},   {0, 0, 30, 17, 30, 16, 16},
    {0, 0, 13, 19, 15, 1, 1},     {0, 0, 22, 25, 16, 16, 16},   {0, 0, 14, 16, 14, 1, 30},
    {8, 8, 28, 8, 8, 9, 6},       {0, 0, 17, 17, 17, 19, 13},   {0, 0, 17, 17, 17, 10, 4},
    {0, 0, 17, 17, 21, 21, 10},   {0, 0, 17, 10, 4, 10, 17},    {0, 0, 17, 17, 15, 1, 14},
    {0, 0, 31, 2, 4, 8, 31},      {2, 4, 4, 8, 4, 4, 2},        {4, 4, 4, 4, 4, 4, 4},
    {8, 4, 4, 2, 4, 4, 8},        {0, 0, 8, 21, 2, 0, 0},
};

}  // namespace

int text_width(const std::string& text, int scale) {
  return static_cast<int>(text.size()) * 6 * scale;
}

void draw_text(RgbImage& img, int x, int y, const std::string& text, Rgb colour, int scale) {
  for (std::size_t n = 0; n < text.size(); ++n) {
    unsigned char ch = static_cast<unsigned char>(text[n]);
    if (ch < 32 || ch > 126) ch = '?';
    const auto& g = kFont[ch - 32];
    for (int row = 0; row < 7; ++row)
      for (int col = 0; col < 5; ++col)
        if (g[row] & (16 >> col))
          for (int sy = 0; sy < scale; ++sy)
            for (int sx = 0; sx < scale; ++sx)
              img.set(x + static_cast<int>(n) * 6 * scale + col * scale + sx, y + row * scale + sy,
                      colour);
  }
}

RgbImage crop_magnify(const RgbImage& img, int x0, int y0, int w, int h, int factor) {
  if (w <= 0 || h <= 0 || factor <= 0) throw InvalidInput("crop_magnify: empty rectangle");
  RgbImage out(w * factor, h * factor);
  for (int y = 0; y < out.height; ++y)
    for (int x = 0; x < out.width; ++x) {
      const int sx = x0 + x / factor, sy = y0 + y / factor;
      if (sx >= 0 && sy >= 0 && sx < img.width && sy < img.height) out.set(x, y, img.at(sx, sy));
    }
  return out;
}

RgbImage add_legend(const RgbImage& image, const std::vector<LegendEntry>& entries) {
  if (entries.empty()) return image;
  constexpr int pad = 6, row_h = 14, square = 9, gap = 4, spacing = 12;
  auto entry_width = [&](const LegendEntry& e) { return square + gap + text_width(e.label); };
  int width = image.width;
  for (const auto& e : entries) width = std::max(width, entry_width(e) + 2 * pad);
  // Place the entries: (row, x) each.
  std::vector<std::pair<int, int>> at;
  int row = 0, x = pad;
  for (const auto& e : entries) {
    const int w = entry_width(e);
    if (x > pad && x + w > width - pad) ++row, x = pad;
    at.emplace_back(row, x);
    x += w + spacing;
  }
  const int strip = pad + (row + 1) * row_h + pad / 2;
  RgbImage out(width, image.height + strip);
  for (int y = 0; y < image.height; ++y)
    for (int xx = 0; xx < image.width; ++xx) out.set(xx, y, image.at(xx, y));
  for (std::size_t n = 0; n < entries.size(); ++n) {
    const int x0 = at[n].second, y0 = image.height + pad + at[n].first * row_h;
    for (int dy = 0; dy < square; ++dy)
      for (int dx = 0; dx < square; ++dx) {
        const bool edge = dx == 0 || dy == 0 || dx == square - 1 || dy == square - 1;
        out.set(x0 + dx, y0 + dy, edge ? Rgb{60, 60, 60} : entries[n].colour);
      }
    draw_text(out, x0 + square + gap, y0 + 1, entries[n].label, {0, 0, 0});
  }
  return out;
}

RgbImage compose_panels(const std::vector<RgbImage>& panels,
                        const std::vector<std::string>& captions, int cols,
                        const std::string& title) {
  if (panels.empty() || cols <= 0) throw InvalidInput("compose_panels: no panels");
  const int n = static_cast<int>(panels.size());
  const int rows = (n + cols - 1) / cols;
  int cw = 0, ch = 0;
  for (const auto& p : panels) cw = std::max(cw, p.width), ch = std::max(ch, p.height);
  for (const auto& c : captions) cw = std::max(cw, text_width(c) + 4);
  const int pad = 8, cap = 14, top = title.empty() ? 0 : 22;
  RgbImage out(cols * (cw + pad) + pad, top + rows * (ch + cap + pad) + pad);
  if (!title.empty()) draw_text(out, pad, 6, title, {0, 0, 0}, 2);
  for (int m = 0; m < n; ++m) {
    const int r = m / cols, c = m % cols;
    const int x0 = pad + c * (cw + pad), y0 = top + pad + r * (ch + cap + pad);
    if (m < static_cast<int>(captions.size()))
      draw_text(out, x0 + 2, y0 + 3, captions[m], {0, 0, 0});
    const auto& p = panels[m];
    const int ox = x0 + (cw - p.width) / 2, oy = y0 + cap + (ch - p.height) / 2;
    for (int y = 0; y < p.height; ++y)
      for (int x = 0; x < p.width; ++x) out.set(ox + x, oy + y, p.at(x, y));
  }
  return out;
}

}  // namespace vox
