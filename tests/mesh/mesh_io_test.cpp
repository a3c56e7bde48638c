// SPDX-License-Identifier: GPL-3.0-or-later
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <string>

#include "support/files.hpp"
#include "vox/mesh/mesh.hpp"
#include "vox/mesh/primitive.hpp"

namespace vox {
namespace {

namespace fs = std::filesystem;
using test::error_of;
using test::TempDir;
using test::write_bytes;

/// A mesh whose coordinates need all 17 significant digits.
TriangleMesh awkward_mesh() {
  TriangleMesh m = icosphere(Vec3(0.1, -0.3, 1.0 / 3.0), std::sqrt(2.0), 1);
  std::mt19937 g(7);
  std::uniform_real_distribution<double> u(-1e-3, 1e-3);
  for (Eigen::Index v = 0; v < m.V.rows(); ++v)
    for (int a = 0; a < 3; ++a) m.V(v, a) += u(g) * std::pow(10.0, static_cast<double>(v % 7) - 3);
  m.V(0, 0) = std::numeric_limits<double>::denorm_min();
  m.V(1, 1) = -0.0;
  m.V(2, 2) = 1e300;
  return m;
}

void expect_identical(const TriangleMesh& a, const TriangleMesh& b) {
  ASSERT_EQ(a.V.rows(), b.V.rows());
  ASSERT_EQ(a.F.rows(), b.F.rows());
  for (Eigen::Index v = 0; v < a.V.rows(); ++v)
    for (int c = 0; c < 3; ++c)
      EXPECT_EQ(std::memcmp(&a.V(v, c), &b.V(v, c), sizeof(double)), 0)
          << "vertex " << v << " coordinate " << c << ": " << a.V(v, c) << " vs " << b.V(v, c);
  EXPECT_EQ(a.F, b.F);
}

TEST(MeshIo, RoundTripIsBitExactForOffObjPly) {
  TempDir dir;
  const TriangleMesh m = awkward_mesh();
  for (const char* name : {"m.off", "m.obj", "m.ply", "M.OFF"}) {
    SCOPED_TRACE(name);
    write_mesh(dir / name, m);
    expect_identical(read_mesh(dir / name), m);
  }
}

TEST(MeshIo, WriteLeavesNoTemporaryFiles) {
  TempDir dir;
  write_mesh(dir / "a.off", box_mesh(Vec3::Zero(), Vec3::Ones()));
  write_mesh(dir / "a.off", box_mesh(Vec3::Zero(), Vec3(2, 2, 2)));  // replaces atomically
  int files = 0;
  for (const auto& e : fs::directory_iterator(dir.path())) {
    ++files;
    EXPECT_EQ(e.path().filename(), "a.off");
  }
  EXPECT_EQ(files, 1);
  EXPECT_EQ(read_mesh(dir / "a.off").V.maxCoeff(), 2.0);
}

TEST(MeshIo, FailedWriteKeepsTheOldFileAndNamesThePath) {
  TempDir dir;
  const fs::path missing_dir = dir / "no/such/dir/x.off";
  const std::string msg =
      error_of<IoError>([&] { write_mesh(missing_dir, box_mesh(Vec3::Zero(), Vec3::Ones())); });
  EXPECT_NE(msg.find(missing_dir.string()), std::string::npos) << msg;
  write_bytes(dir / "keep.off", "precious");
  TriangleMesh bad = box_mesh(Vec3::Zero(), Vec3::Ones());
  bad.V(3, 1) = std::nan("");
  EXPECT_THROW(write_mesh(dir / "keep.off", bad), Error);
  std::ifstream in(dir / "keep.off");
  std::string text;
  std::getline(in, text);
  EXPECT_EQ(text, "precious");
  EXPECT_THROW(write_mesh(dir / "x.stl", box_mesh(Vec3::Zero(), Vec3::Ones())), IoError);
}

TEST(MeshIo, OffPolygonsAreFanTriangulatedAndCommentsSkipped) {
  TempDir dir;
  write_bytes(dir / "quad.off",
              "OFF # a square pyramid\n"
              "5 2 0\n"
              "0 0 0\n1 0 0\n1 1 0\n0 1 0\n"
              "# apex\n"
              "0.5 0.5 1\n"
              "4 0 3 2 1   255 0 0\n"
              "3 0 1 4\n");
  const TriangleMesh m = read_mesh(dir / "quad.off");
  ASSERT_EQ(m.num_vertices(), 5u);
  ASSERT_EQ(m.num_faces(), 3u);
  EXPECT_EQ(m.F.row(0), Eigen::RowVector3i(0, 3, 2));
  EXPECT_EQ(m.F.row(1), Eigen::RowVector3i(0, 2, 1));
  EXPECT_EQ(m.F.row(2), Eigen::RowVector3i(0, 1, 4));
  EXPECT_EQ(m.V(4, 2), 1.0);
}

TEST(MeshIo, ObjReadsSlashFormsAndNegativeIndices) {
  TempDir dir;
  write_bytes(dir / "t.obj",
              "# tetra\n"
              "o t\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\n"
              "vn 0 0 1\nvt 0 0\n"
              "f 1/1/1 3//1 2\n"
              "f -4 -3 -1\n"
              "f 2/1 3/1 4/1\n"
              "f 1 4 3 \\\n"
              "\n");
  const TriangleMesh m = read_mesh(dir / "t.obj");
  ASSERT_EQ(m.num_faces(), 4u);
  EXPECT_EQ(m.F.row(0), Eigen::RowVector3i(0, 2, 1));
  EXPECT_EQ(m.F.row(1), Eigen::RowVector3i(0, 1, 3));
  EXPECT_EQ(m.F.row(2), Eigen::RowVector3i(1, 2, 3));
  EXPECT_EQ(m.F.row(3), Eigen::RowVector3i(0, 3, 2));
}

TEST(MeshIo, PlyAsciiAndBigEndianBinaryWithExtraProperties) {
  TempDir dir;
  const std::string header_tail =
      "element vertex 4\n"
      "property float x\nproperty float y\nproperty double z\nproperty uchar red\n"
      "element face 1\n"
      "property list uchar int vertex_indices\nproperty float quality\n"
      "element edge 1\nproperty list uchar ushort junk\n"
      "end_header\n";
  write_bytes(dir / "a.ply", "ply\nformat ascii 1.0\ncomment hi\n" + header_tail +
                                 "0 0 0 9\n2 0 0 9\n2 3 0 9\n0 3 0.25 9\n"
                                 "4 0 1 2 3 0.5\n"
                                 "2 7 8\n");
  // The same content, big-endian binary.
  std::string bin = "ply\nformat binary_big_endian 1.0\n" + header_tail;
  auto be = [&](const void* p, int n) {
    const auto* b = static_cast<const unsigned char*>(p);
    for (int k = n - 1; k >= 0; --k) bin += static_cast<char>(b[k]);
  };
  const float xy[4][2] = {{0, 0}, {2, 0}, {2, 3}, {0, 3}};
  const double z[4] = {0, 0, 0, 0.25};
  for (int v = 0; v < 4; ++v) {
    be(&xy[v][0], 4);
    be(&xy[v][1], 4);
    be(&z[v], 8);
    bin += static_cast<char>(9);
  }
  bin += static_cast<char>(4);
  for (std::int32_t i : {0, 1, 2, 3}) be(&i, 4);
  const float q = 0.5f;
  be(&q, 4);
  bin += static_cast<char>(2);
  for (std::uint16_t j : {7, 8}) be(&j, 2);
  write_bytes(dir / "b.ply", bin);
  for (const char* name : {"a.ply", "b.ply"}) {
    SCOPED_TRACE(name);
    const TriangleMesh m = read_mesh(dir / name);
    ASSERT_EQ(m.num_vertices(), 4u);
    ASSERT_EQ(m.num_faces(), 2u);
    EXPECT_EQ(m.V(2, 0), 2.0);
    EXPECT_EQ(m.V(2, 1), 3.0);
    EXPECT_EQ(m.V(3, 2), 0.25);
    EXPECT_EQ(m.F.row(1), Eigen::RowVector3i(0, 2, 3));
  }
  // Cut inside the face element: truncated.
  write_bytes(dir / "c.ply", bin.substr(0, bin.size() - 9));
  EXPECT_NE(error_of<IoError>([&] { read_mesh(dir / "c.ply"); }).find("truncated"),
            std::string::npos);
}

/// Binary STL of a tetrahedron, every triangle stored with its own corners; `header` fills
/// the 80-byte header (a binary STL may start with "solid").
std::string tetra_stl(const std::string& header) {
  const float P[4][3] = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  const int T[4][3] = {{0, 2, 1}, {0, 1, 3}, {1, 2, 3}, {0, 3, 2}};
  std::string s = header;
  s.resize(80, ' ');
  const std::uint32_t n = 4;
  s.append(reinterpret_cast<const char*>(&n), 4);
  for (const auto& t : T) {
    const float normal[3] = {0, 0, 0};
    s.append(reinterpret_cast<const char*>(normal), 12);
    for (int c : t) s.append(reinterpret_cast<const char*>(P[c]), 12);
    s.append(2, '\0');
  }
  return s;
}

TEST(MeshIo, BinaryStlStartingWithSolidIsWelded) {
  TempDir dir;
  write_bytes(dir / "t.stl", tetra_stl("solid but binary"));
  const TriangleMesh m = read_mesh(dir / "t.stl");
  EXPECT_EQ(m.num_vertices(), 4u);
  EXPECT_EQ(m.num_faces(), 4u);
  const std::string full = tetra_stl("solid but binary");
  write_bytes(dir / "cut.stl", full.substr(0, full.size() - 20));
  const std::string msg = error_of<IoError>([&] { read_mesh(dir / "cut.stl"); });
  EXPECT_NE(msg.find("truncated"), std::string::npos) << msg;
}

TEST(MeshIo, AsciiStlIsWeldedAndTruncationDetected) {
  TempDir dir;
  const std::string facet =
      "facet normal 0 0 0\n outer loop\n  vertex 0 0 0\n  vertex 1 0 0\n  vertex 0 1 0\n "
      "endloop\nendfacet\n";
  const std::string facet2 =
      "facet normal 0 0 0\n outer loop\n  vertex 1 0 0\n  vertex 0 0 0\n  vertex 0 0 1\n "
      "endloop\nendfacet\n";
  write_bytes(dir / "a.stl", "solid x\n" + facet + facet2 + "endsolid x\n");
  const TriangleMesh m = read_mesh(dir / "a.stl");
  EXPECT_EQ(m.num_vertices(), 4u);
  EXPECT_EQ(m.num_faces(), 2u);
  write_bytes(dir / "b.stl", "solid x\n" + facet + "facet normal 0 0 0\n outer loop\n");
  EXPECT_NE(error_of<IoError>([&] { read_mesh(dir / "b.stl"); }).find("truncated"),
            std::string::npos);
}

TEST(MeshIo, SharedPlateHolesStlWeldsTo618Vertices) {
  const fs::path p = fs::path(VOX_SHARED_MESHES) / "plate_holes.stl";
  if (!fs::exists(p)) GTEST_SKIP() << "shared meshes not found at " << VOX_SHARED_MESHES;
  const TriangleMesh m = read_mesh(p);
  EXPECT_EQ(m.num_vertices(), 618u);  // README: 3756 corners welded to 618 vertices
  EXPECT_EQ(m.num_faces(), 1252u);
}

// --- bad inputs: each throws, naming the file --------------------------------------------------

struct BadCase {
  const char* name;
  std::string content;
  bool io;             // IoError (else InvalidInput)
  const char* defect;  // part of the message
};

TEST(MeshIo, BadInputsThrowWithPathAndDefect) {
  TempDir dir;
  const std::vector<BadCase> cases = {
      {"empty.off", "", true, "empty"},
      {"blank.obj", "  \n\n", true, "empty"},
      {"trunc.off", "OFF\n100 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n", true, "truncated"},
      {"trunc_faces.off", "OFF\n3 2 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n", true, "truncated"},
      {"nan.off", "OFF\n3 1 0\n0 0 0\nnan 0 0\n0 1 0\n3 0 1 2\n", false, "non-finite"},
      {"inf.obj", "v 0 0 0\nv 1 inf 0\nv 0 1 0\nf 1 2 3\n", false, "non-finite"},
      {"huge.obj", "v 0 0 0\nv 1 1e999 0\nv 0 1 0\nf 1 2 3\n", false, "non-finite"},
      {"range.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n", false, "references vertex 3"},
      {"range.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n", false, "references vertex 4"},
      {"zero.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n", false, "index 0"},
      {"nofaces.obj", "v 0 0 0\nv 1 0 0\n", false, "no faces"},
      {"nofaces.off", "OFF\n1 0 0\n0 0 0\n", false, "no faces"},
      {"words.off", "OFF\n3 1 0\n0 0 0\n1 zero 0\n0 1 0\n3 0 1 2\n", true, "bad coordinate"},
      {"notoff.off", "PLY\n3 1 0\n", true, "not an OFF file"},
      {"extra.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n3 0 1 2\n", true, "unexpected"},
      {"short.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n4 0 1 2\n", true, "declares 4"},
      {"noend.ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n", true,
       "end_header"},
      {"trunc.ply",
       "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty "
       "float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 "
       "0\n",
       true, "truncated"},
      {"tiny.stl", "abc", true, "truncated"},
      {"unknown.xyz", "v 0 0 0\n", true, "unknown mesh file extension"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.name);
    const fs::path p = dir / c.name;
    write_bytes(p, c.content);
    std::string msg;
    if (c.io) {
      msg = error_of<IoError>([&] { read_mesh(p); });
    } else {
      msg = error_of<InvalidInput>([&] { read_mesh(p); });
    }
    EXPECT_EQ(msg.rfind(p.string() + ": ", 0), 0u) << msg;
    EXPECT_NE(msg.find(c.defect), std::string::npos) << msg;
    EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
  }
}

TEST(MeshIo, MissingPathThrowsIoErrorNamingIt) {
  TempDir dir;
  const fs::path p = dir / "nothing_here.obj";
  const std::string msg = error_of<IoError>([&] { read_mesh(p); });
  EXPECT_EQ(msg, p.string() + ": no such file");
  EXPECT_THROW(read_mesh(dir.path() / "."), IoError);  // directory (and no known extension)
}

}  // namespace
}  // namespace vox

namespace vox {
namespace {

TEST(MeshIo, EveryTruncationOrByteFlipFailsCleanly) {
  TempDir dir;
  const TriangleMesh m = icosphere(Vec3(0.5, 0.25, -1), 0.75, 0);
  for (const char* ext : {".off", ".obj", ".ply"}) write_mesh(dir / (std::string("full") + ext), m);
  write_bytes(dir / "full.stl", tetra_stl("solid x"));
  std::mt19937 g(5);
  for (const char* ext : {".off", ".obj", ".ply", ".stl"}) {
    SCOPED_TRACE(ext);
    std::ifstream in(dir / (std::string("full") + ext), std::ios::binary);
    const std::string full{std::istreambuf_iterator<char>(in), {}};
    const fs::path p = dir / (std::string("cut") + ext);
    auto attempt = [&](const std::string& bytes) {
      write_bytes(p, bytes);
      try {
        const TriangleMesh r = read_mesh(p);
        EXPECT_GT(r.num_faces(), 0u);
        EXPECT_LE(r.F.maxCoeff(), static_cast<int>(r.num_vertices()) - 1);
      } catch (const Error& e) {
        EXPECT_EQ(std::string(e.what()).rfind(p.string() + ": ", 0), 0u) << e.what();
      }
    };
    // Every cut in the header, then every 7th byte; random single-byte corruptions.
    for (std::size_t n = 0; n < full.size(); n += n < 200 ? 1 : 7) attempt(full.substr(0, n));
    for (int k = 0; k < 150; ++k) {
      std::string bytes = full;
      bytes[g() % bytes.size()] = static_cast<char>(g());
      attempt(bytes);
    }
  }
}

}  // namespace
}  // namespace vox
