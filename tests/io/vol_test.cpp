// SPDX-License-Identifier: GPL-3.0-or-later
#include <gtest/gtest.h>
#include <unistd.h>
#include <zlib.h>

#include <filesystem>
#include <fstream>
#include <random>
#include <string>

#include "support/files.hpp"
#include "vox/io/volume.hpp"

namespace vox {
namespace {

namespace fs = std::filesystem;
using test::error_of;
using test::slurp;
using test::TempDir;
using test::write_bytes;

/// A scene with a few objects and awkward world parameters.
Scene sample_scene() {
  GridSpec spec{{7, 5, 3}, Vec3(-1.25, 0.1, 1.0 / 3.0), 0.1};
  Scene s;
  s.ids = IdGrid(spec, 0);
  std::mt19937 g(17);
  for (std::size_t v = 0; v < s.ids.size(); ++v) {
    const unsigned r = g() % 10;
    s.ids[v] = r < 5 ? 0 : (r < 8 ? 1 : (r < 9 ? 7 : 255));
  }
  s.recount();
  return s;
}

TEST(Vol, RoundTripPlainAndCompressedIsExact) {
  TempDir dir;
  const Scene s = sample_scene();
  for (bool compress : {false, true}) {
    SCOPED_TRACE(compress ? "compressed" : "raw");
    const fs::path p = dir / (compress ? "z.vol" : "r.vol");
    write_vol(p, s, {.compress = compress});
    const Scene t = read_vol(p);
    EXPECT_EQ(t.spec(), s.spec());  // dims, origin and h bit-exact
    EXPECT_EQ(t.ids.data(), s.ids.data());
    ASSERT_EQ(t.objects.size(), 3u);
    std::size_t counted = 0;
    for (const auto& o : t.objects) {
      std::size_t n = 0;
      for (ObjectId v : s.ids.data()) n += v == o.id;
      EXPECT_EQ(o.voxels, n) << "object " << o.id;
      counted += n;
    }
    EXPECT_EQ(counted,
              static_cast<std::size_t>(std::count_if(s.ids.data().begin(), s.ids.data().end(),
                                                     [](ObjectId v) { return v != 0; })));
  }
}

TEST(Vol, HeaderMatchesDGtalWriterLayout) {
  TempDir dir;
  const Scene s = sample_scene();
  write_vol(dir / "a.vol", s);
  const std::string bytes = slurp(dir / "a.vol");
  const std::string expected_header =
      "Center-X: 3\nCenter-Y: 2\nCenter-Z: 1\nX: 7\nY: 5\nZ: 3\nVoxel-Size: 1\nAlpha-Color: 0\n"
      "Voxel-Endian: 0\nInt-Endian: 0123\nVersion: 2\nVox-Labels: object-id\n"
      "Vox-Origin: -1.25 0.1 0.3333333333333333\nVox-Voxel-Size: 0.1\n.\n";
  ASSERT_EQ(bytes.substr(0, expected_header.size()), expected_header);
  ASSERT_EQ(bytes.size(), expected_header.size() + 7 * 5 * 3);
  // Data: one byte per voxel, x fastest.
  for (std::size_t v = 0; v < s.ids.size(); ++v)
    EXPECT_EQ(static_cast<unsigned char>(bytes[expected_header.size() + v]), s.ids[v]);
  // DGtal's reader limits: every header line (with '\n') at most 127 bytes.
  std::size_t start = 0;
  while (start < expected_header.size()) {
    const std::size_t nl = expected_header.find('\n', start);
    EXPECT_LE(nl + 1 - start, 127u);
    start = nl + 1;
  }
}

TEST(Vol, HandWrittenDGtalFileDecodes) {
  TempDir dir;
  // 3 x 2 x 2 volume as DGtal writes it (no Vox- fields), domain centred at (1, 0, 0):
  // lower corner = Center − (size − 1)/2 = (0, 0, 0) in DGtal's reader.
  std::string bytes =
      "Center-X: 1\nCenter-Y: 0\nCenter-Z: 0\nX: 3\nY: 2\nZ: 2\nVoxel-Size: 1\nAlpha-Color: 0\n"
      "Voxel-Endian: 0\nInt-Endian: 0123\nVersion: 2\n.\n";
  const unsigned char data[12] = {0, 1, 0,   // z=0, y=0
                                  0, 0, 0,   // z=0, y=1
                                  9, 0, 0,   // z=1, y=0
                                  0, 0, 1};  // z=1, y=1
  bytes.append(reinterpret_cast<const char*>(data), sizeof data);
  write_bytes(dir / "hand.vol", bytes);
  const Scene s = read_vol(dir / "hand.vol");
  EXPECT_EQ(s.spec().dims, (std::array<int, 3>{3, 2, 2}));
  EXPECT_EQ(s.spec().origin, Vec3(0, 0, 0));
  EXPECT_EQ(s.spec().h, 1.0);
  EXPECT_EQ(s.ids.at({1, 0, 0}), 1);
  EXPECT_EQ(s.ids.at({0, 0, 1}), 9);
  EXPECT_EQ(s.ids.at({2, 1, 1}), 1);
  EXPECT_EQ(s.ids.at({2, 0, 0}), 0);
  ASSERT_EQ(s.objects.size(), 2u);
  EXPECT_EQ(s.objects[0].id, 1);
  EXPECT_EQ(s.objects[0].voxels, 2u);
  EXPECT_EQ(s.objects[1].id, 9);
  EXPECT_EQ(s.objects[1].voxels, 1u);
}

TEST(Vol, HandWrittenCompressedFileDecodes) {
  TempDir dir;
  std::string raw(4 * 3 * 2, '\0');
  raw[5] = 3;   // voxel (1, 1, 0)
  raw[23] = 2;  // voxel (3, 2, 1)
  uLongf len = compressBound(raw.size());
  std::string z(len, '\0');
  ASSERT_EQ(compress(reinterpret_cast<Bytef*>(z.data()), &len,
                     reinterpret_cast<const Bytef*>(raw.data()), raw.size()),
            Z_OK);
  z.resize(len);
  write_bytes(dir / "z.vol",
              "X: 4\nY: 3\nZ: 2\nVoxel-Size: 1\nAlpha-Color: 0\nVersion: 3\n.\n" + z);
  const Scene s = read_vol(dir / "z.vol");
  EXPECT_EQ(s.ids.at({1, 1, 0}), 3);
  EXPECT_EQ(s.ids.at({3, 2, 1}), 2);
  EXPECT_EQ(s.objects.size(), 2u);
  // Without Center fields DGtal's reader puts the domain at (0, 0, 0).
  EXPECT_EQ(s.spec().origin, Vec3(0, 0, 0));
}

TEST(Vol, TruncatedOrCorruptFilesThrowNamingTheFile) {
  TempDir dir;
  const Scene s = sample_scene();
  write_vol(dir / "r.vol", s);
  write_vol(dir / "z.vol", s, {.compress = true});
  const std::string raw = slurp(dir / "r.vol"), zipped = slurp(dir / "z.vol");
  const std::size_t zhead = zipped.find("\n.\n") + 3;
  const std::string head = raw.substr(0, raw.find("\n.\n") + 3);
  auto replace = [](std::string text, const std::string& from, const std::string& to) {
    return text.replace(text.find(from), from.size(), to);
  };
  std::string flipped = zipped;
  flipped[zhead + 4] = static_cast<char>(flipped[zhead + 4] ^ 0x5a);
  struct Case {
    const char* name;
    std::string bytes;
    const char* defect;
  };
  const std::vector<Case> cases = {
      {"empty.vol", "", "empty"},
      {"raw_cut.vol", raw.substr(0, raw.size() - 1), "truncated"},
      {"raw_long.vol", raw + "x", "unexpected bytes"},
      {"z_cut.vol", zipped.substr(0, zhead + (zipped.size() - zhead) / 2), "truncated"},
      {"z_long.vol", zipped + "junk", "unexpected bytes"},
      {"z_bad.vol", flipped, "compressed data"},
      {"z_garbage.vol", zipped.substr(0, zhead) + std::string(40, 'x'), "corrupt compressed"},
      {"no_dot.vol", head.substr(0, head.size() - 2), "terminator"},
      {"no_x.vol", replace(raw, "X: 7\n", ""), "missing header field 'X'"},
      {"bad_x.vol", replace(raw, "X: 7\n", "X: seven\n"), "bad number"},
      {"zero_y.vol", replace(raw, "Y: 5\n", "Y: 0\n"), "out of range"},
      {"neg_z.vol", replace(raw, "Z: 3\n", "Z: -3\n"), "out of range"},
      {"huge.vol", replace(replace(raw, "X: 7\n", "X: 1000000\n"), "Y: 5\n", "Y: 1000000\n"),
       "absurd"},
      {"version.vol", replace(raw, "Version: 2", "Version: 9"), "Version"},
      {"no_version.vol", replace(raw, "Version: 2\n", ""), "missing header field 'Version'"},
      {"dup.vol", replace(raw, "X: 7\n", "X: 7\nX: 7\n"), "duplicate"},
      {"colon.vol", replace(raw, "X: 7\n", "X 7\n"), "Key: value"},
      {"origin.vol", replace(raw, "Vox-Origin: -1.25", "Vox-Origin: nan"), "Vox-Origin"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.name);
    const fs::path p = dir / c.name;
    write_bytes(p, c.bytes);
    const std::string msg = error_of<IoError>([&] { read_vol(p); });
    EXPECT_EQ(msg.rfind(p.string() + ": ", 0), 0u) << msg;
    EXPECT_NE(msg.find(c.defect), std::string::npos) << msg;
    EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
  }
  EXPECT_EQ(error_of<IoError>([&] { read_vol(dir / "missing.vol"); }),
            (dir / "missing.vol").string() + ": no such file");
}

TEST(Vol, WriteRejectsIdsAbove255AndKeepsOldFile) {
  TempDir dir;
  Scene s = sample_scene();
  write_vol(dir / "a.vol", s);
  const std::string before = slurp(dir / "a.vol");
  s.ids[3] = 256;
  const std::string msg = error_of<InvalidInput>([&] { write_vol(dir / "a.vol", s); });
  EXPECT_NE(msg.find("256"), std::string::npos) << msg;
  EXPECT_EQ(slurp(dir / "a.vol"), before);
  EXPECT_THROW(write_vol(dir / "no/such/dir/a.vol", sample_scene()), IoError);
  int files = 0;
  for (const auto& e : fs::directory_iterator(dir.path())) files += e.is_regular_file();
  EXPECT_EQ(files, 1);  // no temporary left behind
  EXPECT_THROW(write_vol(dir / "e.vol", Scene{}), InvalidInput);
}

}  // namespace
}  // namespace vox

namespace vox {
namespace {

TEST(Vol, EveryTruncationOrByteFlipFailsCleanly) {
  TempDir dir;
  const Scene s = sample_scene();
  std::mt19937 g(8);
  for (bool compress : {false, true}) {
    write_vol(dir / "full.vol", s, {.compress = compress});
    const std::string full = slurp(dir / "full.vol");
    const fs::path p = dir / "cut.vol";
    auto attempt = [&](const std::string& bytes) {
      write_bytes(p, bytes);
      try {
        const Scene t = read_vol(p);
        EXPECT_EQ(t.ids.size(), t.spec().size());
      } catch (const IoError& e) {
        EXPECT_EQ(std::string(e.what()).rfind(p.string() + ": ", 0), 0u) << e.what();
      }
    };
    for (std::size_t n = 0; n < full.size(); n += n < 250 ? 1 : 3) {
      write_bytes(p, full.substr(0, n));
      EXPECT_THROW(read_vol(p), IoError) << n;  // every proper prefix is incomplete
    }
    for (int k = 0; k < 250; ++k) {
      std::string bytes = full;
      bytes[g() % bytes.size()] = static_cast<char>(g());
      attempt(bytes);
    }
  }
}

}  // namespace
}  // namespace vox
