// SPDX-License-Identifier: GPL-3.0-or-later
// Volume formats: round trips for every format and label encoding, the cross-format chain,
// fixtures whose bytes are written out by hand (binvox's y-fastest order, NRRD, VTI), and
// truncated / corrupted / oversized files that must fail with one line naming the file.
#include <gtest/gtest.h>

#include <unistd.h>
#include <zlib.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>

#include "support/files.hpp"
#include "vox/io/volume.hpp"
#include "vox/surface/surface.hpp"

namespace vox {
namespace {

namespace fs = std::filesystem;
using test::slurp;
using test::TempDir;
using test::write_bytes;

/// Random ids on an awkward grid; `max_id` up to 65535.
Scene random_scene(std::array<int, 3> dims, unsigned max_id, unsigned seed) {
  GridSpec spec{dims, Vec3(-1.25, 0.1, 1.0 / 3.0), 0.1};
  Scene s;
  s.ids = IdGrid(spec, 0);
  std::mt19937 g(seed);
  const ObjectId few[] = {1, 2, 7, static_cast<ObjectId>(max_id)};
  for (std::size_t v = 0; v < s.ids.size(); ++v) s.ids[v] = g() % 2 ? 0 : few[g() % 4];
  s.recount();
  return s;
}

const VolumeFormat kAll[] = {VolumeFormat::Vol, VolumeFormat::Binvox, VolumeFormat::Nrrd,
                             VolumeFormat::Vti, VolumeFormat::Raw};

/// "stem.<format>" (appends: GCC 12 -O2 warns falsely (-Wrestrict) on "literal" + string).
std::string named(const char* stem, VolumeFormat f) {
  std::string e = stem;
  e += '.';
  e += to_string(f);
  return e;
}

TEST(VolumeFormats, ObjectIdRoundTripIsExactInEveryFormat) {
  TempDir dir;
  for (VolumeFormat f : kAll) {
    for (bool compress : {false, true}) {
      SCOPED_TRACE(to_string(f) + (compress ? " compressed" : ""));
      // binvox is cubic; others get a non-cubic grid.
      const Scene s = random_scene(
          f == VolumeFormat::Binvox ? std::array{6, 6, 6} : std::array{7, 5, 3}, 255, 3);
      const fs::path p = dir / named("a", f);
      const auto notes = write_volume(p, s, {.compress = compress});
      const Volume v = read_volume(p);
      EXPECT_EQ(v.format, f);
      if (f == VolumeFormat::Binvox) {
        // scale/D cannot always reproduce h exactly (x/6 skips doubles): values exact, the
        // world frame within a few ulps (the writer says so in a note).
        EXPECT_EQ(v.scene.ids.data(), s.ids.data());
        EXPECT_EQ(v.scene.spec().dims, s.spec().dims);
        EXPECT_NEAR(v.scene.spec().h, s.spec().h, 1e-15);
        EXPECT_LT((v.scene.spec().origin - s.spec().origin).norm(), 1e-14);
      } else {
        EXPECT_EQ(v.scene.ids, s.ids);  // values, dims, origin and h bit for bit
      }
      EXPECT_EQ(v.scene.objects.size(), s.objects.size());
      EXPECT_FALSE(v.classes.has_value());
    }
  }
}

TEST(VolumeFormats, WideIdsNeedSixteenBitFormats) {
  TempDir dir;
  const Scene s = random_scene({5, 4, 3}, 40000, 5);
  for (VolumeFormat f : {VolumeFormat::Nrrd, VolumeFormat::Vti, VolumeFormat::Raw}) {
    SCOPED_TRACE(to_string(f));
    const fs::path p = dir / named("w", f);
    write_volume(p, s);
    EXPECT_EQ(read_volume(p).scene.ids, s.ids);
  }
  EXPECT_THROW(write_volume(dir / "w.vol", s), InvalidInput);
  EXPECT_THROW(write_volume(dir / "w.binvox", random_scene({4, 4, 4}, 40000, 5)), InvalidInput);
}

TEST(VolumeFormats, ClassLabelsRoundTrip) {
  TempDir dir;
  const ClassifiedScene cs = classify(random_scene({6, 5, 4}, 9, 11), Border::Six);
  for (VolumeFormat f :
       {VolumeFormat::Vol, VolumeFormat::Nrrd, VolumeFormat::Vti, VolumeFormat::Raw}) {
    SCOPED_TRACE(to_string(f));
    const fs::path p = dir / named("c", f);
    write_volume(p, cs.scene, {.labels = VolumeLabels::Class, .classes = &cs.labels});
    const Volume v = read_volume(p);
    ASSERT_TRUE(v.classes.has_value());
    EXPECT_EQ(*v.classes, cs.labels);
    // Class files carry no ids: one object of every non-empty voxel.
    for (std::size_t n = 0; n < cs.labels.size(); ++n)
      EXPECT_EQ(v.scene.ids[n], cs.labels[n] == Label::Empty ? 0 : 1);
  }
  EXPECT_THROW(write_volume(dir / "c.binvox", cs.scene,
                            {.labels = VolumeLabels::Class, .classes = &cs.labels}),
               InvalidInput);
}

TEST(VolumeFormats, VtiCarriesIdsAndClassesTogether) {
  TempDir dir;
  const ClassifiedScene cs = classify(random_scene({6, 5, 4}, 300, 12), Border::TwentySix);
  write_volume(dir / "b.vti", cs.scene, {.classes = &cs.labels});
  const Volume v = read_volume(dir / "b.vti");
  EXPECT_EQ(v.scene.ids, cs.scene.ids);
  ASSERT_TRUE(v.classes.has_value());
  EXPECT_EQ(*v.classes, cs.labels);
}

TEST(VolumeFormats, CrossFormatChainIsTheIdentity) {
  TempDir dir;
  const Scene s = random_scene({8, 8, 8}, 200, 21);
  write_volume(dir / "0.vol", s);
  const char* chain[] = {"0.vol", "1.binvox", "2.nrrd", "3.vti", "4.raw", "5.vol"};
  for (int n = 1; n < 6; ++n) write_volume(dir / chain[n], read_volume(dir / chain[n - 1]).scene);
  EXPECT_EQ(read_volume(dir / "5.vol").scene.ids, s.ids);
  EXPECT_EQ(slurp(dir / "5.vol"), slurp(dir / "0.vol"));
}

TEST(VolumeFormats, BinvoxPadsNonCubicGridsAndSaysSo) {
  TempDir dir;
  const Scene s = random_scene({5, 3, 4}, 1, 2);
  const auto notes = write_volume(dir / "p.binvox", s);
  EXPECT_TRUE(std::any_of(notes.begin(), notes.end(),
                          [](const std::string& n) { return n.find("padded") != n.npos; }));
  const Scene t = read_volume(dir / "p.binvox").scene;
  ASSERT_EQ(t.spec().dims, (std::array{5, 5, 5}));
  EXPECT_EQ(t.spec().origin, s.spec().origin);
  for (int k = 0; k < 5; ++k)
    for (int j = 0; j < 5; ++j)
      for (int i = 0; i < 5; ++i) EXPECT_EQ(t.ids.at({i, j, k}), s.ids.get({i, j, k}, 0));
}

// The binvox order is index = x·D² + z·D + y (y fastest, then z, then x). Each fixture sets one
// voxel by hand: the run before it has length = its index.
TEST(VolumeFormats, BinvoxHandWrittenLayoutIsYFastest) {
  TempDir dir;
  const std::string head = "#binvox 1\ndim 2 2 2\ntranslate 10 20 30\nscale 4\ndata\n";
  struct Case {
    int index;
    Coord voxel;
  };
  const Case cases[] = {{1, {0, 1, 0}}, {2, {0, 0, 1}}, {4, {1, 0, 0}}, {6, {1, 0, 1}}};
  for (const auto& c : cases) {
    SCOPED_TRACE(c.index);
    std::string bytes = head;
    bytes += {'\x00', static_cast<char>(c.index),    '\x01', '\x01',
              '\x00', static_cast<char>(7 - c.index)};
    write_bytes(dir / "h.binvox", bytes);
    const Scene s = read_volume(dir / "h.binvox").scene;
    ASSERT_EQ(s.spec().dims, (std::array{2, 2, 2}));
    EXPECT_EQ(s.spec().h, 2.0);                    // scale / D
    EXPECT_EQ(s.spec().origin, Vec3(11, 21, 31));  // translate + h/2
    for (int k = 0; k < 2; ++k)
      for (int j = 0; j < 2; ++j)
        for (int i = 0; i < 2; ++i)
          EXPECT_EQ(s.ids.at({i, j, k}), (Coord{i, j, k} == c.voxel ? 1 : 0)) << i << j << k;
    // Writing the same voxel gives these bytes back.
    Scene w;
    w.ids = IdGrid(GridSpec{{2, 2, 2}, Vec3(11, 21, 31), 2.0}, 0);
    w.ids.at(c.voxel) = 1;
    w.recount();
    write_volume(dir / "w.binvox", w);
    EXPECT_EQ(slurp(dir / "w.binvox"), bytes);
  }
}

TEST(VolumeFormats, BinvoxVersion2KeepsIds) {
  TempDir dir;
  write_bytes(dir / "v2.binvox", std::string("#binvox 2\ndim 1 1 1\ndata\n") + "\x05\x01");
  const Volume v = read_volume(dir / "v2.binvox");
  EXPECT_EQ(v.scene.ids[0], 5);
  EXPECT_FALSE(v.notes.empty());  // no translate/scale: unit cube assumed
  EXPECT_EQ(v.scene.spec().h, 1.0);
  EXPECT_EQ(v.scene.spec().origin, Vec3(0.5, 0.5, 0.5));
}

TEST(VolumeFormats, NrrdHandWrittenVariants) {
  TempDir dir;
  // 2 x 2 x 1, big-endian uint16, spacings (not space directions), no origin.
  std::string a =
      "NRRD0001\n# hand-made\ntype: unsigned short\ndimension: 3\nsizes: 2 2 1\n"
      "spacings: 0.5 0.5 0.5\nendian: big\nencoding: raw\n\n";
  a += std::string("\x00\x00\x01\x02\x00\x03\x00\x00", 8);
  write_bytes(dir / "a.nrrd", a);
  const Scene s = read_volume(dir / "a.nrrd").scene;
  EXPECT_EQ(s.spec().dims, (std::array{2, 2, 1}));
  EXPECT_EQ(s.spec().h, 0.5);
  EXPECT_EQ(s.ids.at({0, 0, 0}), 0);
  EXPECT_EQ(s.ids.at({1, 0, 0}), 258);
  EXPECT_EQ(s.ids.at({0, 1, 0}), 3);
  EXPECT_EQ(s.ids.at({1, 1, 0}), 0);
  // ASCII encoding with space directions and origin.
  write_bytes(dir / "b.nrrd",
              "NRRD0005\ntype: int\ndimension: 3\nsizes: 3 1 1\nspace: left-posterior-superior\n"
              "space directions: (2, 0, 0) (0,2,0) (0,0,2)\nspace origin: (1,-2,3.5)\n"
              "encoding: ascii\n\n0 4\n 1\n");
  const Scene b = read_volume(dir / "b.nrrd").scene;
  EXPECT_EQ(b.spec().origin, Vec3(1, -2, 3.5));
  EXPECT_EQ(b.spec().h, 2.0);
  EXPECT_EQ(b.ids.at({1, 0, 0}), 4);
  EXPECT_EQ(b.ids.at({2, 0, 0}), 1);
  // gzip written by zlib here (not by libvox's writer).
  const std::string samples("\x01\x00\x02", 3);
  z_stream zs{};
  deflateInit2(&zs, 9, Z_DEFLATED, 16 + MAX_WBITS, 8, Z_DEFAULT_STRATEGY);
  unsigned char buf[256];
  zs.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(samples.data()));
  zs.avail_in = 3;
  zs.next_out = buf;
  zs.avail_out = sizeof buf;
  ASSERT_EQ(deflate(&zs, Z_FINISH), Z_STREAM_END);
  const std::string gz(reinterpret_cast<char*>(buf), sizeof buf - zs.avail_out);
  deflateEnd(&zs);
  write_bytes(dir / "c.nrrd",
              "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 1 3 1\nencoding: gzip\n\n" + gz);
  const Scene c = read_volume(dir / "c.nrrd").scene;
  EXPECT_EQ(c.ids.at({0, 0, 0}), 1);
  EXPECT_EQ(c.ids.at({0, 2, 0}), 2);
}

std::string base64(const std::string& in) {
  static const char* t = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  for (std::size_t i = 0; i < in.size(); i += 3) {
    unsigned v = static_cast<unsigned char>(in[i]) << 16;
    if (i + 1 < in.size()) v |= static_cast<unsigned char>(in[i + 1]) << 8;
    if (i + 2 < in.size()) v |= static_cast<unsigned char>(in[i + 2]);
    out += t[(v >> 18) & 63];
    out += t[(v >> 12) & 63];
    out += i + 1 < in.size() ? t[(v >> 6) & 63] : '=';
    out += i + 2 < in.size() ? t[v & 63] : '=';
  }
  return out;
}

TEST(VolumeFormats, VtiHandWrittenVariants) {
  TempDir dir;
  // ASCII point data: samples are voxel centres, extent 0..2 x 0..0 x 0..1 = 3 x 1 x 2 points.
  write_bytes(
      dir / "a.vti",
      "<?xml version=\"1.0\"?>\n<VTKFile type='ImageData' version='0.1'>\n"
      "<ImageData WholeExtent='0 2 0 0 0 1' Origin='1 2 3' Spacing='0.5 0.5 0.5'>\n"
      "<Piece Extent='0 2 0 0 0 1'><PointData>\n"
      "<DataArray type='Float32' Name='occupancy' format='ascii'>0 1 2\n 3 0 1</DataArray>\n"
      "</PointData></Piece></ImageData></VTKFile>\n");
  const Volume a = read_volume(dir / "a.vti");
  EXPECT_EQ(a.scene.spec().dims, (std::array{3, 1, 2}));
  EXPECT_EQ(a.scene.spec().origin, Vec3(1, 2, 3));
  EXPECT_EQ(a.scene.ids.at({1, 0, 0}), 1);
  EXPECT_EQ(a.scene.ids.at({0, 0, 1}), 3);
  EXPECT_EQ(a.notes.size(), 1u);  // "array 'occupancy' read as object ids"
  // Inline base64 cell data with a UInt32 header, as VTK writes without compression.
  std::string payload("\x04\x00\x00\x00", 4);
  payload += std::string("\x00\x05\x00\x06", 4);
  write_bytes(dir / "b.vti",
              "<VTKFile type=\"ImageData\" byte_order=\"LittleEndian\">\n"
              "<ImageData WholeExtent=\"0 2 0 2 0 1\" Origin=\"0 0 0\" Spacing=\"1 1 1\">\n"
              "<Piece Extent=\"0 2 0 2 0 1\"><CellData Scalars=\"object\">\n"
              "<DataArray type=\"UInt8\" Name=\"object\" format=\"binary\">" +
                  base64(payload) + "</DataArray></CellData></Piece></ImageData></VTKFile>");
  const Volume b = read_volume(dir / "b.vti");
  EXPECT_EQ(b.scene.spec().dims, (std::array{2, 2, 1}));
  EXPECT_EQ(b.scene.spec().origin, Vec3(0.5, 0.5, 0.5));  // cell centres
  EXPECT_EQ(b.scene.ids.at({1, 0, 0}), 5);
  EXPECT_EQ(b.scene.ids.at({1, 1, 0}), 6);
  // zlib-compressed appended raw data (vtkZLibDataCompressor layout: nblocks, block size,
  // last block size, compressed sizes; then the blocks), UInt64 header, two blocks.
  const std::string samples("\x01\x02\x03\x04\x05\x06\x07\x00", 8);
  auto zblock = [](const std::string& in) {
    uLongf len = compressBound(in.size());
    std::string out(len, '\0');
    compress(reinterpret_cast<Bytef*>(out.data()), &len, reinterpret_cast<const Bytef*>(in.data()),
             in.size());
    out.resize(len);
    return out;
  };
  const std::string b0 = zblock(samples.substr(0, 5)), b1 = zblock(samples.substr(5));
  std::string app;
  auto u64 = [&](std::uint64_t v) {
    for (int k = 0; k < 8; ++k) app += static_cast<char>((v >> (8 * k)) & 0xff);
  };
  u64(2), u64(5), u64(3), u64(b0.size()), u64(b1.size());
  app += b0 + b1;
  write_bytes(dir / "c.vti",
              "<?xml version=\"1.0\"?><VTKFile type=\"ImageData\" version=\"1.0\" "
              "byte_order=\"LittleEndian\" header_type=\"UInt64\" "
              "compressor=\"vtkZLibDataCompressor\"><ImageData WholeExtent=\"0 2 0 2 0 2\" "
              "Origin=\"0 0 0\" Spacing=\"2 2 2\" Direction=\"1 0 0 0 1 0 0 0 1\"><Piece "
              "Extent=\"0 2 0 2 0 2\"><CellData><DataArray type=\"UInt8\" Name=\"object\" "
              "format=\"appended\" offset=\"0\"/></CellData></Piece></ImageData><AppendedData "
              "encoding=\"raw\">_" +
                  app + "</AppendedData></VTKFile>");
  const Scene c = read_volume(dir / "c.vti").scene;
  for (int n = 0; n < 8; ++n) EXPECT_EQ(c.ids[n], static_cast<unsigned char>(samples[n]));
  EXPECT_EQ(c.spec().origin, Vec3(1, 1, 1));
}

TEST(VolumeFormats, FormatIsDetectedByMagicWhenTheExtensionIsUnknown) {
  TempDir dir;
  const Scene s = random_scene({4, 4, 4}, 3, 1);
  for (VolumeFormat f :
       {VolumeFormat::Vol, VolumeFormat::Binvox, VolumeFormat::Nrrd, VolumeFormat::Vti}) {
    write_volume(dir / named("m", f), s);
    fs::rename(dir / named("m", f), dir / "m.dat");
    EXPECT_EQ(detect_volume_format(dir / "m.dat"), f);
    EXPECT_EQ(read_volume(dir / "m.dat").scene.ids, s.ids);
  }
  write_bytes(dir / "junk.dat", "hello");
  EXPECT_THROW(read_volume(dir / "junk.dat"), IoError);
}

void expect_clean_failure(const fs::path& p, const std::string& defect = {}) {
  try {
    read_volume(p);
    ADD_FAILURE() << "no error for " << p;
  } catch (const IoError& e) {
    const std::string m = e.what();
    EXPECT_EQ(m.rfind(p.string() + ": ", 0), 0u) << m;
    EXPECT_EQ(m.find('\n'), std::string::npos) << m;
    if (!defect.empty()) {
      EXPECT_NE(m.find(defect), std::string::npos) << m;
    }
  }
}

TEST(VolumeFormats, EveryTruncationFailsAndByteFlipsNeverCrash) {
  TempDir dir;
  const Scene s = random_scene({5, 5, 5}, 9, 4);
  std::mt19937 g(99);
  for (VolumeFormat f : kAll) {
    for (bool compress : {false, true}) {
      if (compress && f != VolumeFormat::Vol && f != VolumeFormat::Nrrd) continue;
      SCOPED_TRACE(to_string(f) + (compress ? " compressed" : ""));
      const fs::path full = dir / named("full", f);
      write_volume(full, s, {.compress = compress});
      const std::string bytes = slurp(full);
      const fs::path p = dir / named("cut", f);
      if (f == VolumeFormat::Raw)
        fs::copy_file(full.string() + ".json", p.string() + ".json",
                      fs::copy_options::overwrite_existing);
      for (std::size_t n = 0; n < bytes.size(); n += n < 300 ? 1 : 7) {
        write_bytes(p, bytes.substr(0, n));
        expect_clean_failure(p);
      }
      for (int k = 0; k < 150; ++k) {
        std::string b = bytes;
        for (int m = 0; m < 1 + k % 3; ++m) b[g() % b.size()] = static_cast<char>(g());
        write_bytes(p, b);
        try {
          const Volume v = read_volume(p);
          EXPECT_EQ(v.scene.ids.size(), v.scene.spec().size());
        } catch (const IoError& e) {
          EXPECT_EQ(std::string(e.what()).rfind(p.string() + ": ", 0), 0u) << e.what();
        }
      }
    }
  }
}

TEST(VolumeFormats, RawSidecarDefectsAreNamed) {
  TempDir dir;
  const Scene s = random_scene({3, 2, 2}, 2, 4);
  write_volume(dir / "r.raw", s);
  const nlohmann::ordered_json side = nlohmann::ordered_json::parse(slurp(dir / "r.raw.json"));
  EXPECT_EQ(side.at("format"), "libvox-raw");
  EXPECT_EQ(side.at("dims"), nlohmann::json::array({3, 2, 2}));
  EXPECT_EQ(side.at("type"), "uint8");
  auto with = [&](const std::string& key, const nlohmann::ordered_json& value) {
    nlohmann::ordered_json t = side;
    t[key] = value;
    write_bytes(dir / "r.raw.json", t.dump(2));
  };
  with("type", "float32");
  expect_clean_failure(dir / "r.raw", "type");
  {
    nlohmann::ordered_json t = side;
    t["dimz"] = t["dims"];
    t.erase("dims");
    write_bytes(dir / "r.raw.json", t.dump(2));
  }
  expect_clean_failure(dir / "r.raw", "unknown key");
  with("dims", {3, 2});
  expect_clean_failure(dir / "r.raw", "dims");
  with("dims", {3, 2.5, 2});
  expect_clean_failure(dir / "r.raw", "dims");
  with("voxel_size", -1);
  expect_clean_failure(dir / "r.raw", "voxel_size");
  with("origin", {0, "x", 0});
  expect_clean_failure(dir / "r.raw", "origin");
  write_bytes(dir / "r.raw.json", "[" + side.dump().substr(1));
  expect_clean_failure(dir / "r.raw", "JSON");
  // Two equal keys (a JSON library keeps the last silently) and deep nesting are refused.
  write_bytes(dir / "r.raw.json",
              side.dump().substr(0, side.dump().size() - 1) + ",\n\"type\": \"uint16\"}");
  expect_clean_failure(dir / "r.raw", "duplicate key 'type'");
  write_bytes(dir / "r.raw.json",
              "{\"dims\": " + std::string(50, '[') + std::string(50, ']') + "}");
  expect_clean_failure(dir / "r.raw", "nested too deeply");
  write_bytes(dir / "r.raw.json", "{\"dims\": [3, 2, 2], \"type\": \"uint8\"} trailing\n");
  expect_clean_failure(dir / "r.raw", "JSON");
  write_bytes(dir / "r.raw.json", "{\"dims\": [3, 2, 2], \"type\": \"uint8\", \"x\": \"\xff\n\"}");
  expect_clean_failure(dir / "r.raw", "JSON");  // invalid UTF-8 and a newline: still one line
  with("dims", {3, 2, 3});
  expect_clean_failure(dir / "r.raw", "truncated");
  // Only dims and type are required.
  write_bytes(dir / "r.raw.json", "{\"type\": \"uint8\", \"dims\": [3, 2, 2]}");
  EXPECT_EQ(read_volume(dir / "r.raw").scene.spec().dims, (std::array<int, 3>{3, 2, 2}));
  fs::remove(dir / "r.raw.json");
  expect_clean_failure(dir / "r.raw", "r.raw.json");
}

// Small files that declare enormous grids must fail before any allocation (ASan's allocator
// and libFuzzer's RSS limit would catch a large one).
TEST(VolumeFormats, HugeDeclaredGridsFailBeforeAllocating) {
  TempDir dir;
  struct Case {
    const char* name;
    std::string bytes;
    const char* defect;
  };
  const std::string z = std::string("x\x9c\x03\x00\x00\x00\x00\x01", 8);  // empty zlib stream
  const Case cases[] = {
      {"a.binvox", "#binvox 1\ndim 1290 1290 1290\ndata\n\x00\xff", "truncated"},
      {"b.binvox", "#binvox 1\ndim 99999 99999 99999\ndata\n", "absurd"},
      {"c.nrrd",
       "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 1200 1200 1200\nencoding: gzip\n\n" + z,
       "truncated"},
      {"d.nrrd", "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 1200 1200 1200\nencoding: ascii\n\n1",
       "truncated"},
      {"e.vol", "X: 1200\nY: 1200\nZ: 1200\nVersion: 3\n.\n" + z, "truncated"},
      {"f.vti",
       "<VTKFile type='ImageData'><ImageData WholeExtent='0 1200 0 1200 0 1200'><Piece><CellData>"
       "<DataArray type='UInt8' Name='object' format='binary'>AAAA</DataArray></CellData></Piece>"
       "</ImageData></VTKFile>",
       "truncated"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.name);
    write_bytes(dir / c.name, c.bytes);
    expect_clean_failure(dir / c.name, c.defect);
  }
}

}  // namespace
}  // namespace vox
