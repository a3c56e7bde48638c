// SPDX-License-Identifier: GPL-3.0-or-later
// Surface extraction (DESIGN.md, Definitions): S = border6 or border26 of each object, I = O − S.
// Dense (id grid) and packed (bit boxes -> 2-bit labels) forms, plus the plain serial reference.
#include <algorithm>
#include <array>
#include <atomic>
#include <string>
#include <vector>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "vox/core/error.hpp"
#include "vox/core/progress.hpp"
#include "vox/surface/surface.hpp"

namespace vox {
namespace {

void check_border(Border border) {
  if (border != Border::Six && border != Border::TwentySix)
    throw InvalidInput("classify: border must be 6 or 26, got " +
                       std::to_string(static_cast<int>(border)));
}

/// Bits 0..31 of x moved to the even bits 0, 2, .., 62.
constexpr std::uint64_t spread32(std::uint64_t x) {
  x &= 0xFFFFFFFFull;
  x = (x | (x << 16)) & 0x0000FFFF0000FFFFull;
  x = (x | (x << 8)) & 0x00FF00FF00FF00FFull;
  x = (x | (x << 4)) & 0x0F0F0F0F0F0F0F0Full;
  x = (x | (x << 2)) & 0x3333333333333333ull;
  x = (x | (x << 1)) & 0x5555555555555555ull;
  return x;
}

/// Row bits with each voxel kept iff its x-neighbours are set too (erosion along x).
void erode_x(const std::uint64_t* r, std::size_t wpr, std::uint64_t* out) {
  for (std::size_t w = 0; w < wpr; ++w) {
    const std::uint64_t left = (r[w] << 1) | (w > 0 ? r[w - 1] >> 63 : 0);
    const std::uint64_t right = (r[w] >> 1) | (w + 1 < wpr ? r[w + 1] << 63 : 0);
    out[w] = r[w] & left & right;
  }
}

/// classify with options.reference: the plain serial loop.
ClassifiedScene classify_plain(Scene scene, Border border) {
  const GridSpec spec = scene.spec();
  Grid3<Label> labels(spec, Label::Empty);
  const int n = static_cast<int>(border);  // the first 6 / all 26 offsets
  const IdGrid& ids = scene.ids;
  for (int k = 0; k < spec.dims[2]; ++k)
    for (int j = 0; j < spec.dims[1]; ++j)
      for (int i = 0; i < spec.dims[0]; ++i) {
        const Coord c{i, j, k};
        const ObjectId id = ids.at(c);
        if (id == 0) continue;
        bool is_surface = false;
        for (int q = 0; q < n && !is_surface; ++q)
          is_surface = ids.get(c + kOffsets26[q], ObjectId{0}) != id;  // out of grid: empty
        labels.at(c) = is_surface ? Label::Surface : Label::Inside;
      }
  return ClassifiedScene{std::move(scene), std::move(labels), border};
}

}  // namespace

ClassifiedScene classify(Scene scene, Border border, const ClassifyOptions& options) {
  check_border(border);
  if (options.reference) return classify_plain(std::move(scene), border);
  const GridSpec spec = scene.spec();
  Grid3<Label> labels(spec, Label::Empty);
  const int n = static_cast<int>(border);  // the first 6 / all 26 offsets
  const IdGrid& ids = scene.ids;
  const int nx = spec.dims[0], ny = spec.dims[1], nz = spec.dims[2];
  std::array<std::ptrdiff_t, 26> delta{};
  for (int q = 0; q < 26; ++q)
    delta[q] =
        kOffsets26[q].i + static_cast<std::ptrdiff_t>(nx) *
                              (kOffsets26[q].j + static_cast<std::ptrdiff_t>(ny) * kOffsets26[q].k);
  // Each voxel's label depends only on the ids, so slices are independent (deterministic).
  ProgressScope progress("classify", static_cast<std::uint64_t>(nz));
  tbb::parallel_for(tbb::blocked_range<int>(0, nz), [&](const tbb::blocked_range<int>& r) {
    for (int k = r.begin(); k != r.end(); ++k)
      for (int j = 0; j < ny; ++j) {
        const bool inner_row = j > 0 && k > 0 && j + 1 < ny && k + 1 < nz;
        const std::size_t row = spec.linear({0, j, k});
        const ObjectId* base = ids.data().data() + row;
        Label* out = labels.data().data() + row;
        for (int i = 0; i < nx; ++i) {
          const ObjectId id = base[i];
          if (id == 0) continue;
          bool is_surface = false;
          if (inner_row && i > 0 && i + 1 < nx) {
            for (int q = 0; q < n && !is_surface; ++q) is_surface = base[i + delta[q]] != id;
          } else {
            const Coord c{i, j, k};
            for (int q = 0; q < n && !is_surface; ++q)
              is_surface = ids.get(c + kOffsets26[q], ObjectId{0}) != id;  // out of grid: empty
          }
          out[i] = is_surface ? Label::Surface : Label::Inside;
        }
      }
    progress.advance(r.size());
  });
  return ClassifiedScene{std::move(scene), std::move(labels), border};
}

LabelGrid2 classify_packed(const PackedScene& scene, Border border) {
  check_border(border);
  const GridSpec& spec = scene.spec;
  LabelGrid2 labels(spec);
  auto& words = labels.words();
  std::uint64_t slices = 0;  // of the objects with voxels
  for (const PackedObject& obj : scene.objects)
    if (const auto& d = obj.bits.dims(); d[0] > 0 && d[1] > 0 && d[2] > 0) slices += d[2];
  ProgressScope progress("classify", slices);
  for (const PackedObject& obj : scene.objects) {
    const BoxBits& B = obj.bits;
    const auto& d = B.dims();
    const std::size_t wpr = B.words_per_row();
    if (d[0] <= 0 || d[1] <= 0 || d[2] <= 0) continue;  // an object without voxels
    if (!spec.contains(B.lo()) || !spec.contains(B.hi() - Coord{1, 1, 1}))
      throw InvalidInput("classify_packed: object " + std::to_string(obj.info.id) +
                         " lies outside the grid");
    // Slices of the box are independent; two slices may share a label word at their ends,
    // so every word is written with an atomic OR (labels start Empty = 0).
    tbb::parallel_for(tbb::blocked_range<int>(0, d[2]), [&](const tbb::blocked_range<int>& r) {
      std::vector<std::uint64_t> inside(wpr), tmp(wpr);
      for (int k = r.begin(); k != r.end(); ++k)
        for (int j = 0; j < d[1]; ++j) {
          const std::uint64_t* R = B.row(j, k);
          erode_x(R, wpr, inside.data());
          const auto in_box = [&](int jj, int kk) {
            return jj >= 0 && kk >= 0 && jj < d[1] && kk < d[2];
          };
          if (border == Border::Six) {
            static constexpr int kRows[4][2] = {{-1, 0}, {1, 0}, {0, -1}, {0, 1}};
            for (const auto& [dj, dk] : kRows) {
              if (!in_box(j + dj, k + dk)) {
                std::fill(inside.begin(), inside.end(), 0);
                break;
              }
              const std::uint64_t* N = B.row(j + dj, k + dk);
              for (std::size_t w = 0; w < wpr; ++w) inside[w] &= N[w];
            }
          } else {
            for (int dk = -1; dk <= 1; ++dk)
              for (int dj = -1; dj <= 1; ++dj) {
                if (dj == 0 && dk == 0) continue;
                if (!in_box(j + dj, k + dk)) {
                  std::fill(inside.begin(), inside.end(), 0);
                  continue;
                }
                erode_x(B.row(j + dj, k + dk), wpr, tmp.data());
                for (std::size_t w = 0; w < wpr; ++w) inside[w] &= tmp[w];
              }
          }
          const std::size_t g = spec.linear(B.lo() + Coord{0, j, k});
          for (int i0 = 0; i0 < d[0]; i0 += 32) {
            const std::uint64_t rw = R[i0 >> 6] >> (i0 & 63), iw = inside[i0 >> 6] >> (i0 & 63);
            const std::uint64_t codes = spread32(rw & ~iw) | (spread32(iw) << 1);
            if (!codes) continue;
            const std::size_t bit = 2 * (g + static_cast<std::size_t>(i0));
            const std::size_t w = bit >> 6;
            const unsigned sh = bit & 63;
            std::atomic_ref<std::uint64_t>(words[w]).fetch_or(codes << sh,
                                                              std::memory_order_relaxed);
            if (sh && (codes >> (64 - sh)))
              std::atomic_ref<std::uint64_t>(words[w + 1])
                  .fetch_or(codes >> (64 - sh), std::memory_order_relaxed);
          }
        }
      progress.advance(r.size());
    });
  }
  return labels;
}

}  // namespace vox
