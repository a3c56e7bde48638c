// SPDX-License-Identifier: GPL-3.0-or-later
// check_object on a packed scene (objects as bit boxes, labels in 2 bits per voxel): the named
// surface-topology checks of checks.cpp with the same results, on the object's bounding box
// grown by one (see checks.cpp for why counts on that box are counts on Z^3). O and S are bit
// planes of the box (row-aligned 64-bit words; I = O ∧ ¬S and Z^3 − S = ¬S word by word); the
// 3×3×3 predicates read the 27-neighbourhood bits from the words of 9 rows; the global checks
// use union-find on row runs instead of per-voxel labels. Shared pieces (result wording,
// union-find, memo, component graph, word-parallel tunnels) are in surface/check_common.hpp.
#include <algorithm>
#include <array>
#include <atomic>
#include <bit>
#include <climits>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <utility>
#include <vector>

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include "surface/check_common.hpp"
#include "surface/local_topology.hpp"
#include "vox/core/error.hpp"
#include "vox/core/progress.hpp"
#include "vox/core/words.hpp"
#include "vox/surface/surface.hpp"

namespace vox {
namespace {

using detail::BoxRuns;
using detail::NbMask;
using detail::RowRun;

std::string coord_str(Coord c) {
  std::string s = "(";
  s.append(std::to_string(c.i)).append(",").append(std::to_string(c.j)).append(",");
  s.append(std::to_string(c.k)).append(")");
  return s;
}

/// The object's tight bounding box [lo, hi] (scene coordinates) and voxel count.
struct Extent {
  Coord lo{INT_MAX, INT_MAX, INT_MAX}, hi{INT_MIN, INT_MIN, INT_MIN};
  std::size_t count = 0;
};

Extent tight_extent(const BoxBits& B) {
  const auto& d = B.dims();
  std::vector<Extent> slices(static_cast<std::size_t>(std::max(d[2], 0)));
  const std::size_t wpr = B.words_per_row();
  tbb::parallel_for(0, std::max(d[2], 0), [&](int k) {
    Extent& e = slices[static_cast<std::size_t>(k)];
    for (int j = 0; j < d[1]; ++j) {
      const std::uint64_t* r = B.row(j, k);
      for (std::size_t w = 0; w < wpr; ++w) {
        if (!r[w]) continue;
        e.count += static_cast<std::size_t>(std::popcount(r[w]));
        const int i0 = static_cast<int>(64 * w) + std::countr_zero(r[w]);
        const int i1 = static_cast<int>(64 * w) + 63 - std::countl_zero(r[w]);
        e.lo = {std::min(e.lo.i, i0), std::min(e.lo.j, j), std::min(e.lo.k, k)};
        e.hi = {std::max(e.hi.i, i1), std::max(e.hi.j, j), std::max(e.hi.k, k)};
      }
    }
  });
  Extent out;
  for (const Extent& e : slices) {
    if (!e.count) continue;
    out.count += e.count;
    out.lo = {std::min(out.lo.i, e.lo.i), std::min(out.lo.j, e.lo.j), std::min(out.lo.k, e.lo.k)};
    out.hi = {std::max(out.hi.i, e.hi.i), std::max(out.hi.j, e.hi.j), std::max(out.hi.k, e.hi.k)};
  }
  if (out.count) {
    out.lo = out.lo + B.lo();
    out.hi = out.hi + B.lo();
  }
  return out;
}

/// The checked object after the argument checks of the dense check_object (same messages).
struct Target {
  const BoxBits* bits = nullptr;
  Extent extent;
};

Target find_target(const PackedScene& scene, const LabelGrid2& labels, ObjectId object) {
  if (labels.spec().dims != scene.spec.dims)
    throw InvalidInput("check_object: labels grid does not match the scene grid");
  if (object == 0) throw InvalidInput("check_object: object id 0 is the empty label");
  Target t;
  for (const PackedObject& o : scene.objects)
    if (o.info.id == object) {
      t.bits = &o.bits;
      break;
    }
  if (t.bits) t.extent = tight_extent(*t.bits);
  if (!t.bits || t.extent.count == 0)
    throw InvalidInput("check_object: object " + std::to_string(object) + " has no voxels");
  if (!scene.spec.contains(t.extent.lo) || !scene.spec.contains(t.extent.hi))
    throw InvalidInput("check_object: object " + std::to_string(object) + " lies outside the grid");
  return t;
}

/// The dense classified scene of the object's tight bounding box (local coordinates: scene
/// coordinate = local + extent.lo), only this object's voxels and labels.
ClassifiedScene local_dense(const Target& t, const LabelGrid2& labels, ObjectId object) {
  const Extent& e = t.extent;
  GridSpec spec;
  spec.dims = {e.hi.i - e.lo.i + 1, e.hi.j - e.lo.j + 1, e.hi.k - e.lo.k + 1};
  ClassifiedScene cs;
  cs.scene.ids = IdGrid(spec, 0);
  cs.scene.objects.push_back({object, "", e.count});
  cs.labels = Grid3<Label>(spec, Label::Empty);
  const GridSpec& gs = labels.spec();
  for (int k = 0; k < spec.dims[2]; ++k)
    for (int j = 0; j < spec.dims[1]; ++j)
      for (int i = 0; i < spec.dims[0]; ++i) {
        const Coord c = Coord{i, j, k} + e.lo;
        if (!t.bits->get(c)) continue;
        const Label l = labels.label(gs.linear(c));
        if (l == Label::Empty)
          throw InvalidInput("check_object: voxel " + coord_str(c) + " of object " +
                             std::to_string(object) + " is labelled empty (classify first)");
        cs.scene.ids.at({i, j, k}) = object;
        cs.labels.at({i, j, k}) = l;
      }
  return cs;
}

/// Bits 0, 2, .., 62 of x moved to bits 0..31 (the inverse of classify's spread32).
constexpr std::uint64_t compress_even(std::uint64_t x) {
  x &= 0x5555555555555555ull;
  x = (x | (x >> 1)) & 0x3333333333333333ull;
  x = (x | (x >> 2)) & 0x0F0F0F0F0F0F0F0Full;
  x = (x | (x >> 4)) & 0x00FF00FF00FF00FFull;
  x = (x | (x >> 8)) & 0x0000FFFF0000FFFFull;
  x = (x | (x >> 16)) & 0x00000000FFFFFFFFull;
  return x;
}

/// Bits [pos, pos + 64) of n words (bit b of word w = bit 64w + b); bits outside [0, 64n) are 0.
std::uint64_t bits_at(const std::uint64_t* words, std::size_t n, std::int64_t pos) {
  if (n == 0 || pos <= -64) return 0;
  if (pos < 0) return words[0] << static_cast<unsigned>(-pos);
  const std::size_t w = static_cast<std::size_t>(pos) >> 6;
  const unsigned sh = static_cast<unsigned>(pos & 63);
  std::uint64_t v = w < n ? words[w] >> sh : 0;
  if (sh && w + 1 < n) v |= words[w + 1] << (64 - sh);
  return v;
}

/// O and S of the object on its bounding box grown by one (nx × ny × nz voxels, local (0,0,0)
/// at `base`), one bit per voxel each, rows of W words (bit b of word w = voxel 64w + b; bits
/// at and beyond nx are 0). Rows and bits outside the box read as empty.
struct Planes {
  Coord base;
  int nx = 0, ny = 0, nz = 0, W = 0;
  std::uint64_t last = 0;  ///< valid bits of a row's last word
  Words o, s;
  std::size_t object_voxels = 0, surface_voxels = 0;

  std::size_t row(int j, int k) const {
    return (static_cast<std::size_t>(j) + static_cast<std::size_t>(ny) * k) *
           static_cast<std::size_t>(W);
  }
  std::uint64_t valid(int w) const { return w + 1 == W ? last : ~std::uint64_t{0}; }
  std::uint64_t O(int j, int k, int w) const { return o[row(j, k) + w]; }
  std::uint64_t S(int j, int k, int w) const { return s[row(j, k) + w]; }
  std::uint64_t I(int j, int k, int w) const { return O(j, k, w) & ~S(j, k, w); }
  std::uint64_t notS(int j, int k, int w) const { return ~S(j, k, w) & valid(w); }
};

Planes make_planes(const Target& t, const LabelGrid2& labels, ObjectId object) {
  const Extent& e = t.extent;
  const BoxBits& B = *t.bits;
  Planes P;
  P.base = e.lo - Coord{1, 1, 1};
  P.nx = e.hi.i - e.lo.i + 3;
  P.ny = e.hi.j - e.lo.j + 3;
  P.nz = e.hi.k - e.lo.k + 3;
  P.W = (P.nx + 63) / 64;
  P.last = P.nx % 64 ? (std::uint64_t{1} << (P.nx % 64)) - 1 : ~std::uint64_t{0};
  const std::size_t words = static_cast<std::size_t>(P.ny) * P.nz * P.W;
  P.o = Words(words);
  P.s = Words(words);
  P.object_voxels = e.count;
  // Box voxel (i, j, k) is BoxBits voxel (i, j, k) + off (local coordinates of both).
  const Coord off = P.base - B.lo();
  const GridSpec& gs = labels.spec();
  const std::uint64_t* lw = labels.words().data();
  const std::size_t ln = labels.words().size();
  struct SliceOut {
    std::size_t surface = 0;
    bool empty = false;
    Coord first_empty{};
  };
  std::vector<SliceOut> slices(static_cast<std::size_t>(P.nz));
  tbb::parallel_for(1, P.nz - 1, [&](int k) {
    SliceOut& out = slices[static_cast<std::size_t>(k)];
    for (int j = 1; j + 1 < P.ny; ++j) {
      const std::uint64_t* R = B.row(j + off.j, k + off.k);
      std::uint64_t* orow = P.o.data() + P.row(j, k);
      std::uint64_t* srow = P.s.data() + P.row(j, k);
      const std::int64_t gy = P.base.j + j, gz = P.base.k + k;
      const std::int64_t grow = gs.dims[0] * (gy + static_cast<std::int64_t>(gs.dims[1]) * gz);
      for (int w = 0; w < P.W; ++w) {
        const std::uint64_t ow =
            bits_at(R, B.words_per_row(), std::int64_t{64} * w + off.i) & P.valid(w);
        if (!ow) continue;
        orow[w] = ow;
        // Labels of voxels g .. g + 63: 2 bits each from bit 2g on (low bit: Surface).
        const std::int64_t g = grow + P.base.i + std::int64_t{64} * w;
        const std::uint64_t x0 = bits_at(lw, ln, 2 * g), x1 = bits_at(lw, ln, 2 * g + 64);
        const std::uint64_t lo = compress_even(x0) | compress_even(x1) << 32;
        const std::uint64_t hi = compress_even(x0 >> 1) | compress_even(x1 >> 1) << 32;
        srow[w] = ow & lo & ~hi;  // Surface; Inside (2) and 3 are I, as in the dense form
        out.surface += static_cast<std::size_t>(std::popcount(srow[w]));
        const std::uint64_t empty = ow & ~lo & ~hi;
        if (empty && !out.empty) {
          out.empty = true;
          out.first_empty = Coord{64 * w + std::countr_zero(empty), j, k} + P.base;
        }
      }
    }
  });
  for (const SliceOut& so : slices) {
    if (so.empty)
      throw InvalidInput("check_object: voxel " + coord_str(so.first_empty) + " of object " +
                         std::to_string(object) + " is labelled empty (classify first)");
    P.surface_voxels += so.surface;
  }
  return P;
}

/// The runs of the set given by word(j, k, w) (a row word of the box, bits beyond nx clear),
/// row by row in linear order; runs found per slice in parallel.
template <class Word>
BoxRuns extract_runs(const Planes& P, Word&& word) {
  const std::size_t rows = static_cast<std::size_t>(P.ny) * static_cast<std::size_t>(P.nz);
  std::vector<std::vector<RowRun>> slice_runs(static_cast<std::size_t>(P.nz));
  BoxRuns R;
  R.row_start.assign(rows + 1, 0);
  tbb::parallel_for(0, P.nz, [&](int k) {
    std::vector<RowRun>& out = slice_runs[static_cast<std::size_t>(k)];
    for (int j = 0; j < P.ny; ++j) {
      const std::size_t before = out.size();
      int open = -1;  // start of the run in progress
      for (int w = 0; w < P.W; ++w) {
        const std::uint64_t x = word(j, k, w);
        int pos = 0;
        while (pos < 64) {
          if (open < 0) {
            const std::uint64_t rest = x >> pos;
            if (!rest) break;
            pos += std::countr_zero(rest);
            open = 64 * w + pos;
          } else {
            const std::uint64_t rest = ~x >> pos;  // zeros shifted in: the run goes on
            if (!rest) break;
            pos += std::countr_zero(rest);
            out.push_back({open, 64 * w + pos});
            open = -1;
          }
        }
      }
      if (open >= 0) out.push_back({open, P.nx});
      R.row_start[static_cast<std::size_t>(j) + static_cast<std::size_t>(P.ny) * k + 1] =
          out.size() - before;
    }
  });
  for (std::size_t r = 0; r < rows; ++r) R.row_start[r + 1] += R.row_start[r];
  R.runs.resize(R.row_start[rows]);
  tbb::parallel_for(0, P.nz, [&](int k) {
    std::vector<RowRun>& in = slice_runs[static_cast<std::size_t>(k)];
    std::copy(in.begin(), in.end(),
              R.runs.begin() +
                  static_cast<std::ptrdiff_t>(R.row_start[static_cast<std::size_t>(P.ny) * k]));
    std::vector<RowRun>().swap(in);
  });
  return R;
}

/// Per-slice failures of a check: the count and the first examples.
struct SliceFails {
  std::size_t failed = 0;
  std::vector<Coord> examples;
  void add(Coord c, std::size_t max_examples) {
    ++failed;
    if (examples.size() < max_examples) examples.push_back(c);
  }
};

/// Sum of the slices' counts and their first examples in slice order.
std::pair<std::size_t, std::vector<Coord>> merge(const std::vector<SliceFails>& slices,
                                                 std::size_t max_examples) {
  std::size_t failed = 0;
  std::vector<Coord> examples;
  for (const SliceFails& f : slices) {
    failed += f.failed;
    for (Coord c : f.examples)
      if (examples.size() < max_examples) examples.push_back(c);
  }
  return {failed, std::move(examples)};
}

CheckResult check_o6_connected(const Planes& P, std::size_t max_examples) {
  const BoxRuns R = extract_runs(P, [&](int j, int k, int w) { return P.O(j, k, w); });
  std::vector<std::int32_t> comp;
  const int comps = detail::number_components(R, P.ny, P.nz, Connectivity::Six, comp);
  std::vector<std::size_t> sizes(static_cast<std::size_t>(comps), 0);
  for (std::size_t r = 0; r < R.runs.size(); ++r)
    sizes[static_cast<std::size_t>(comp[r])] +=
        static_cast<std::size_t>(R.runs[r].i1 - R.runs[r].i0);
  // Failing voxels: those outside the largest component (the earliest one on ties).
  const int largest =
      static_cast<int>(std::max_element(sizes.begin(), sizes.end()) - sizes.begin());
  std::vector<Coord> examples;
  for (int k = 0; k < P.nz && examples.size() < max_examples; ++k)
    for (int j = 0; j < P.ny && examples.size() < max_examples; ++j) {
      const std::size_t r = static_cast<std::size_t>(j) + static_cast<std::size_t>(P.ny) * k;
      for (std::size_t n = R.row_start[r]; n < R.row_start[r + 1]; ++n) {
        if (comp[n] == largest) continue;
        for (int i = R.runs[n].i0; i < R.runs[n].i1 && examples.size() < max_examples; ++i)
          examples.push_back(Coord{i, j, k} + P.base);
      }
    }
  return detail::make_result(
      "o6_connected", P.object_voxels, P.object_voxels - sizes[static_cast<std::size_t>(largest)],
      std::move(examples), "O has " + std::to_string(comps) + " 6-components");
}

/// Bits x − 1, x, x + 1 (as bits 0, 1, 2) of a row around x = 64w + b, from its words w − 1,
/// w, w + 1.
inline NbMask three(std::uint64_t prev, std::uint64_t cur, std::uint64_t next, int b) {
  if (b == 0) return static_cast<NbMask>(((cur << 1) & 6) | (prev >> 63));
  if (b == 63) return static_cast<NbMask>((cur >> 62) | ((next & 1) << 2));
  return static_cast<NbMask>((cur >> (b - 1)) & 7);
}

/// The per-point checks, in output order.
enum LocalCheck { kS26, kS6, kMr26, kMr6, kMba26, kMba6, kSimple26, kSimple6, kLocalChecks };

struct LocalSlice {
  std::array<SliceFails, kLocalChecks> fails;
  std::array<std::size_t, detail::kMbaClassCount> mba26{}, mba6{};
};

/// s26/s6_touches_inside, mr, mba_class and simple: for every surface point the 26-bit
/// neighbourhoods of S and O from the words of its 9 rows, evaluated through the per-thread
/// memo tables of the dense form; per slice in parallel.
std::vector<CheckResult> check_local(const Planes& P, std::size_t max_examples) {
  const auto& t = detail::nb_tables();
  std::vector<LocalSlice> slices(static_cast<std::size_t>(P.nz));
  tbb::enumerable_thread_specific<detail::NbMemo> s_memo, o_memo;
  constexpr NbMask kNoCentre = ~(NbMask{1} << detail::kCentreBit);
  tbb::parallel_for(1, P.nz - 1, [&](int k) {
    LocalSlice& out = slices[static_cast<std::size_t>(k)];
    detail::NbMemo& sm = s_memo.local();
    detail::NbMemo& om = o_memo.local();
    std::uint64_t sp[9], sc[9], sn[9], op[9], oc[9], on[9];
    for (int j = 1; j + 1 < P.ny; ++j)
      for (int w = 0; w < P.W; ++w) {
        const std::uint64_t points = P.S(j, k, w);
        if (!points) continue;
        for (int r = 0; r < 9; ++r) {  // row (j + dy, k + dz), r = (dy + 1) + 3 (dz + 1)
          const std::size_t row = P.row(j + r % 3 - 1, k + r / 3 - 1);
          sc[r] = P.s[row + w];
          oc[r] = P.o[row + w];
          sp[r] = w > 0 ? P.s[row + w - 1] : 0;
          op[r] = w > 0 ? P.o[row + w - 1] : 0;
          sn[r] = w + 1 < P.W ? P.s[row + w + 1] : 0;
          on[r] = w + 1 < P.W ? P.o[row + w + 1] : 0;
        }
        for (std::uint64_t m = points; m; m &= m - 1) {
          const int b = std::countr_zero(m);
          NbMask S = 0, O = 0;
          for (int r = 0; r < 9; ++r) {
            S |= three(sp[r], sc[r], sn[r], b) << (3 * r);
            O |= three(op[r], oc[r], on[r], b) << (3 * r);
          }
          S &= kNoCentre;
          O &= kNoCentre;
          const NbMask I = O & ~S;
          const std::uint16_t sv = sm.get(S, detail::s_results);
          const std::uint16_t ov = om.get(O, detail::o_results);
          const auto mba26 = static_cast<detail::MbaClass>((sv >> 2) & 15);
          const auto mba6 = static_cast<detail::MbaClass>((sv >> 6) & 15);
          ++out.mba26[static_cast<std::size_t>(mba26)];
          ++out.mba6[static_cast<std::size_t>(mba6)];
          const bool ok[kLocalChecks] = {(I & t.n26) != 0,
                                         (I & t.n6) != 0,
                                         (sv & 1) != 0,
                                         (sv & 2) != 0,
                                         mba26 == detail::MbaClass::Surface,
                                         mba6 == detail::MbaClass::Surface,
                                         (ov & 1) != 0,
                                         (ov & 2) != 0};
          for (int c = 0; c < kLocalChecks; ++c)
            if (!ok[c]) out.fails[c].add(Coord{64 * w + b, j, k} + P.base, max_examples);
        }
      }
  });
  static constexpr const char* kNames[kLocalChecks] = {
      "s26_touches_inside", "s6_touches_inside", "mr(26,6)",     "mr(6,26)",
      "mba_class(26,6)",    "mba_class(6,26)",   "simple(26,6)", "simple(6,26)"};
  static constexpr const char* kWhat[kLocalChecks] = {
      "have no 26-neighbour in I", "have no 6-neighbour in I", "fail",           "fail",
      "are not of class surface",  "are not of class surface", "are not simple", "are not simple"};
  std::vector<CheckResult> out;
  std::vector<SliceFails> column(slices.size());
  for (int c = 0; c < kLocalChecks; ++c) {
    for (std::size_t k = 0; k < slices.size(); ++k) column[k] = std::move(slices[k].fails[c]);
    auto [failed, examples] = merge(column, max_examples);
    CheckResult r =
        detail::point_result(kNames[c], P.surface_voxels, failed, std::move(examples), kWhat[c]);
    if (c == kMba26 || c == kMba6)
      for (int m = 0; m < detail::kMbaClassCount; ++m) {
        std::size_t n = 0;
        for (const LocalSlice& sl : slices) n += c == kMba26 ? sl.mba26[m] : sl.mba6[m];
        if (n) r.histogram[detail::mba_class_cname(static_cast<detail::MbaClass>(m))] = n;
      }
    out.push_back(std::move(r));
  }
  return out;
}

/// well_composed of the set word(j, k, w) (O or I): the critical configurations of every window
/// (three 2×2 squares and the 2×2×2 cube) with min corner in the box but for its last layer
/// on each axis, 64 windows along x at a time.
template <class Word>
CheckResult check_well_composed(const Planes& P, Word&& word, std::string name,
                                std::size_t max_examples) {
  const int cx = P.nx - 1, cy = P.ny - 1, cz = P.nz - 1;  // corners per axis
  std::vector<SliceFails> slices(static_cast<std::size_t>(std::max(cz, 0)));
  tbb::parallel_for(0, std::max(cz, 0), [&](int k) {
    SliceFails& out = slices[static_cast<std::size_t>(k)];
    for (int j = 0; j < cy; ++j)
      for (int w = 0; w < P.W; ++w) {
        // Corners x with x + 1 < nx.
        const std::uint64_t lanes = w + 1 == P.W ? P.last >> 1 : ~std::uint64_t{0};
        std::uint64_t v[8];
        for (int q = 0; q < 4; ++q) {  // rows (j, k), (j + 1, k), (j, k + 1), (j + 1, k + 1)
          const int jj = j + (q & 1), kk = k + (q >> 1);
          const std::uint64_t x = word(jj, kk, w);
          v[2 * q] = x;
          v[2 * q + 1] = (x >> 1) | (w + 1 < P.W ? word(jj, kk, w + 1) << 63 : 0);
        }
        std::uint64_t any_in = 0, all_in = ~std::uint64_t{0};
        for (std::uint64_t x : v) any_in |= x, all_in &= x;
        if (!(any_in & lanes) || (all_in & lanes) == lanes) continue;
        auto checker = [&](int a, int b, int c, int d) {  // a,d and b,c diagonal
          return (v[a] & v[d] & ~v[b] & ~v[c]) | (v[b] & v[c] & ~v[a] & ~v[d]);
        };
        const std::uint64_t sq[3] = {checker(0, 1, 2, 3) & lanes, checker(0, 1, 4, 5) & lanes,
                                     checker(0, 2, 4, 6) & lanes};
        // The cube: exactly two antipodal voxels in, or exactly two antipodal voxels out.
        std::uint64_t cube = 0;
        for (int p = 0; p < 4; ++p) {
          std::uint64_t others_or = 0, others_and = ~std::uint64_t{0};
          for (int q = 0; q < 8; ++q)
            if (q != p && q != 7 - p) others_or |= v[q], others_and &= v[q];
          cube |= (v[p] & v[7 - p] & ~others_or) | (~v[p] & ~v[7 - p] & others_and);
        }
        cube &= lanes;
        const std::uint64_t any = sq[0] | sq[1] | sq[2] | cube;
        if (!any) continue;
        out.failed += static_cast<std::size_t>(std::popcount(sq[0]) + std::popcount(sq[1]) +
                                               std::popcount(sq[2]) + std::popcount(cube));
        for (std::uint64_t m = any; m && out.examples.size() < max_examples; m &= m - 1)
          out.examples.push_back(Coord{64 * w + std::countr_zero(m), j, k} + P.base);
      }
  });
  auto [failed, examples] = merge(slices, max_examples);
  const std::size_t tested = 4 * static_cast<std::size_t>(cx) * cy * cz;
  return detail::make_result(std::move(name), tested, failed, std::move(examples),
                             std::to_string(failed) + " critical configurations");
}

template <class Word>
CheckResult check_tunnels26(const Planes& P, Word&& word, const std::string& name,
                            const std::string& what, std::size_t max_examples) {
  const std::size_t nz = static_cast<std::size_t>(P.nz);
  std::vector<std::size_t> slice_failed(nz, 0), slice_tested(nz, 0);
  std::vector<std::vector<Coord>> slice_examples(nz);
  detail::tunnels26_words(P.nx, P.ny, P.nz, P.base, word, detail::tunnel_forward_offsets(),
                          slice_tested, slice_failed, slice_examples, max_examples);
  return detail::tunnels_result(name, what, slice_tested, slice_failed, slice_examples,
                                max_examples);
}

/// Edges (C, L) of the component graph of separating_components(α) from adjacent runs: an
/// S-run of C and a run of Z^3 − S of L in the same row touching at an end, or in an α-adjacent
/// row (6: (j±1, k), (j, k±1) with overlapping x ranges; 26: the 8 rows around with x ranges
/// within one voxel). The same pairs as the points of C α-adjacent to L.
std::vector<std::uint64_t> run_edges(const Planes& P, const BoxRuns& SR,
                                     const std::vector<std::int32_t>& scomp, const BoxRuns& NS,
                                     const std::vector<std::int32_t>& lcomp, Connectivity alpha) {
  const bool six = alpha == Connectivity::Six;
  std::vector<std::vector<std::uint64_t>> slices(static_cast<std::size_t>(P.nz));
  tbb::parallel_for(1, P.nz - 1, [&](int k) {
    std::vector<std::uint64_t>& out = slices[static_cast<std::size_t>(k)];
    std::uint64_t recent[2] = {UINT64_MAX, UINT64_MAX};  // never an edge (K, m < 2^32 - 1)
    for (int j = 1; j + 1 < P.ny; ++j) {
      const std::size_t r = static_cast<std::size_t>(j) + static_cast<std::size_t>(P.ny) * k;
      if (SR.row_start[r] == SR.row_start[r + 1]) continue;
      for (int dz = -1; dz <= 1; ++dz)
        for (int dy = -1; dy <= 1; ++dy) {
          const bool same = dy == 0 && dz == 0;
          if (six && dy != 0 && dz != 0) continue;
          const int slack = same || !six ? 1 : 0;
          const std::size_t r2 = static_cast<std::size_t>(j + dy) +
                                 static_cast<std::size_t>(P.ny) * static_cast<std::size_t>(k + dz);
          std::size_t a = SR.row_start[r], b = NS.row_start[r2];
          const std::size_t ae = SR.row_start[r + 1], be = NS.row_start[r2 + 1];
          while (a < ae && b < be) {
            const RowRun &x = SR.runs[a], &y = NS.runs[b];
            if (x.i0 < y.i1 + slack && y.i0 < x.i1 + slack) {
              const std::uint64_t e =
                  static_cast<std::uint64_t>(static_cast<std::uint32_t>(scomp[a])) << 32 |
                  static_cast<std::uint32_t>(lcomp[b]);
              // Neighbouring runs mostly repeat the last edges: skip those before sorting.
              if (e != recent[0] && e != recent[1]) {
                out.push_back(e);
                recent[1] = recent[0];
                recent[0] = e;
              }
            }
            if (x.i1 < y.i1)
              ++a;
            else
              ++b;
          }
        }
    }
    std::sort(out.begin(), out.end());
    out.erase(std::unique(out.begin(), out.end()), out.end());
  });
  std::vector<std::uint64_t> edges;
  for (std::vector<std::uint64_t>& e : slices) {
    edges.insert(edges.end(), e.begin(), e.end());
    std::vector<std::uint64_t>().swap(e);
  }
  return edges;
}

/// Up to 26 distinct component numbers.
struct SmallSet {
  std::int32_t v[26];
  int n = 0;
  void insert(std::int32_t x) {
    for (int q = 0; q < n; ++q)
      if (v[q] == x) return;
    v[n++] = x;
  }
};

/// separating(6), separating(26), separating_components(6), separating_components(26) (in this
/// order): the α-components L of Z^3 − S and the S-components C on row runs (union-find), the
/// graph of separating_components from adjacent runs, then per surface point the components of
/// its α-neighbours in Z^3 − S, found by walking the runs of its 9 rows along x.
std::array<CheckResult, 4> check_separating(const Planes& P, std::size_t max_examples) {
  const BoxRuns NS = extract_runs(P, [&](int j, int k, int w) { return P.notS(j, k, w); });
  std::vector<std::int32_t> lcomp[2];  // per α (6, 26): component of each run of Z^3 − S
  const int m[2] = {detail::number_components(NS, P.ny, P.nz, Connectivity::Six, lcomp[0]),
                    detail::number_components(NS, P.ny, P.nz, Connectivity::TwentySix, lcomp[1])};
  const BoxRuns SR = extract_runs(P, [&](int j, int k, int w) { return P.S(j, k, w); });
  std::vector<std::int32_t> scomp;
  const int K = detail::number_components(SR, P.ny, P.nz, Connectivity::TwentySix, scomp);
  const Connectivity alphas[2] = {Connectivity::Six, Connectivity::TwentySix};
  detail::ComponentGraph graph[2];
  for (int a = 0; a < 2; ++a)
    graph[a] = detail::component_graph(run_edges(P, SR, scomp, NS, lcomp[a], alphas[a]), m[a], K);

  // Per slice: failures of separating(6), (26), separating_components(6), (26).
  std::vector<std::array<SliceFails, 4>> slices(static_cast<std::size_t>(P.nz));
  std::vector<std::uint8_t> comp_fails[2] = {std::vector<std::uint8_t>(K, 0),
                                             std::vector<std::uint8_t>(K, 0)};
  tbb::parallel_for(1, P.nz - 1, [&](int k) {
    std::array<SliceFails, 4>& out = slices[static_cast<std::size_t>(k)];
    std::size_t cur[9], end[9];
    for (int j = 1; j + 1 < P.ny; ++j) {
      const std::size_t r = static_cast<std::size_t>(j) + static_cast<std::size_t>(P.ny) * k;
      if (SR.row_start[r] == SR.row_start[r + 1]) continue;
      for (int q = 0; q < 9; ++q) {  // row (j + dy, k + dz), q = (dy + 1) + 3 (dz + 1)
        const std::size_t r2 = static_cast<std::size_t>(j + q % 3 - 1) +
                               static_cast<std::size_t>(P.ny) * (k + q / 3 - 1);
        cur[q] = NS.row_start[r2];
        end[q] = NS.row_start[r2 + 1];
      }
      for (std::size_t sr = SR.row_start[r]; sr < SR.row_start[r + 1]; ++sr) {
        const int c = scomp[sr];
        for (int x = SR.runs[sr].i0; x < SR.runs[sr].i1; ++x) {
          SmallSet near[2];  // components of the α-neighbours in Z^3 − S
          for (int q = 0; q < 9; ++q) {
            // The first run that ends after x − 1; x − 1 .. x + 1 lie in it, the next or none.
            while (cur[q] < end[q] && NS.runs[cur[q]].i1 <= x - 1) ++cur[q];
            const int dy = q % 3 - 1, dz = q / 3 - 1;
            for (int dx = -1; dx <= 1; ++dx) {
              if (dx == 0 && q == 4) continue;
              const int y = x + dx;
              std::size_t n = cur[q];
              if (n < end[q] && NS.runs[n].i1 <= y) ++n;
              if (n >= end[q] || NS.runs[n].i0 > y) continue;  // y is in S
              near[1].insert(lcomp[1][n]);
              if (std::abs(dx) + std::abs(dy) + std::abs(dz) == 1) near[0].insert(lcomp[0][n]);
            }
          }
          const Coord p = Coord{x, j, k} + P.base;
          for (int a = 0; a < 2; ++a) {
            if (near[a].n != 2) out[a].add(p, max_examples);
            bool ok = graph[a].complement_comps[static_cast<std::size_t>(c)] == 2;
            if (ok) {
              bool seen[2] = {false, false};
              for (int q = 0; q < near[a].n; ++q) seen[graph[a].piece_of(c, near[a].v[q])] = true;
              ok = seen[0] && seen[1];
            }
            if (!ok) {
              out[2 + a].add(p, max_examples);
              std::atomic_ref<std::uint8_t>(comp_fails[a][static_cast<std::size_t>(c)])
                  .store(1, std::memory_order_relaxed);
            }
          }
        }
      }
    }
  });
  std::array<CheckResult, 4> res;
  std::vector<SliceFails> column(slices.size());
  for (int a = 0; a < 2; ++a) {
    const std::string an = std::to_string(neighbour_count(alphas[a]));
    for (std::size_t k = 0; k < slices.size(); ++k) column[k] = std::move(slices[k][a]);
    auto [failed, examples] = merge(column, max_examples);
    CheckResult r = detail::point_result("separating(" + an + ")", P.surface_voxels, failed,
                                         std::move(examples),
                                         "not " + an + "-adjacent to exactly two components");
    r.detail = "Z^3-S has " + std::to_string(m[a]) + " " + an + "-components; " + r.detail;
    r.pass = r.pass && m[a] == 2;
    res[a] = std::move(r);
    for (std::size_t k = 0; k < slices.size(); ++k) column[k] = std::move(slices[k][2 + a]);
    auto [sc_failed, sc_examples] = merge(column, max_examples);
    res[2 + a] = detail::separating_components_result(alphas[a], graph[a].complement_comps,
                                                      std::move(comp_fails[a]), P.surface_voxels,
                                                      sc_failed, std::move(sc_examples));
  }
  return res;
}

}  // namespace

std::vector<CheckResult> check_object(const PackedScene& scene, const LabelGrid2& labels,
                                      ObjectId object, const CheckOptions& options) {
  const Target t = find_target(scene, labels, object);
  if (options.reference) {
    std::vector<CheckResult> out = check_object(local_dense(t, labels, object), object, options);
    for (CheckResult& r : out)
      for (Coord& c : r.examples) c = c + t.extent.lo;
    return out;
  }
  const std::size_t max_examples = static_cast<std::size_t>(std::max(0, options.max_examples));
  ProgressScope progress("check", 8);  // phases
  const Planes P = make_planes(t, labels, object);
  progress.advance();
  const auto o_word = [&](int j, int k, int w) { return P.O(j, k, w); };
  const auto i_word = [&](int j, int k, int w) { return P.I(j, k, w); };
  std::vector<CheckResult> local = check_local(P, max_examples);
  progress.advance();
  std::vector<CheckResult> out;
  out.push_back(check_o6_connected(P, max_examples));
  progress.advance();
  out.push_back(std::move(local[kS26]));
  out.push_back(std::move(local[kS6]));
  std::array<CheckResult, 4> sep = check_separating(P, max_examples);
  progress.advance();
  out.push_back(std::move(sep[0]));
  out.push_back(std::move(sep[1]));
  for (int c = kMr26; c < kLocalChecks; ++c) out.push_back(std::move(local[c]));
  out.push_back(check_well_composed(P, o_word, "well_composed(O)", max_examples));
  progress.advance();
  out.push_back(check_well_composed(P, i_word, "well_composed(I)", max_examples));
  progress.advance();
  out.push_back(check_tunnels26(P, o_word, "tunnels26", "O", max_examples));
  progress.advance();
  out.push_back(std::move(sep[2]));
  out.push_back(std::move(sep[3]));
  out.push_back(check_tunnels26(P, i_word, "i_tunnels26", "I", max_examples));
  progress.advance();
  return out;
}

}  // namespace vox
