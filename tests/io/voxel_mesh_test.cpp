// SPDX-License-Identifier: GPL-3.0-or-later
// The cube model's boundary mesh: outward orientation, closedness, Euler characteristic
// against the cubical complex of the voxels (an independent count), our mesh reader and
// validate() on the written files, and re-voxelization giving back the same voxels.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <set>
#include <tuple>

#include "support/files.hpp"
#include "vox/io/voxel_mesh.hpp"
#include "vox/mesh/primitive.hpp"
#include "vox/voxelize/voxelize.hpp"

namespace vox {
namespace {

namespace fs = std::filesystem;
using test::TempDir;

Scene from_mask(const Grid3<std::uint8_t>& m, ObjectId id = 1) {
  Scene s;
  s.ids = IdGrid(m.spec(), 0);
  for (std::size_t n = 0; n < m.size(); ++n) s.ids[n] = m[n] ? id : 0;
  s.recount();
  return s;
}

/// Euler characteristic V − E + F − C of the union of the closed unit cubes of `id`, counted
/// on the doubled lattice (cells are identified by their centres, coordinates 0..2n).
long cubical_euler(const Scene& s, ObjectId id) {
  std::set<std::tuple<int, int, int>> cells[4];  // by dimension
  const GridSpec& g = s.spec();
  for (std::size_t n = 0; n < s.ids.size(); ++n) {
    if (s.ids[n] != id) continue;
    const Coord c = g.coord(n);
    for (int dx = 0; dx < 3; ++dx)
      for (int dy = 0; dy < 3; ++dy)
        for (int dz = 0; dz < 3; ++dz) {
          const int dim = (dx == 1) + (dy == 1) + (dz == 1);
          cells[dim].insert({2 * c.i + dx, 2 * c.j + dy, 2 * c.k + dz});
        }
  }
  return static_cast<long>(cells[0].size()) - static_cast<long>(cells[1].size()) +
         static_cast<long>(cells[2].size()) - static_cast<long>(cells[3].size());
}

/// True if the object has an edge-only or corner-only contact (the boundary is then not a
/// 2-manifold there): brute force over every 2x2x2 block.
bool has_critical_contact(const Scene& s, ObjectId id) {
  const GridSpec& g = s.spec();
  for (int k = -1; k < g.dims[2]; ++k)
    for (int j = -1; j < g.dims[1]; ++j)
      for (int i = -1; i < g.dims[0]; ++i) {
        bool b[2][2][2];
        int count = 0;
        for (int a = 0; a < 8; ++a) {
          const bool in = s.ids.get({i + (a & 1), j + (a >> 1 & 1), k + (a >> 2)}, 0) == id;
          b[a & 1][a >> 1 & 1][a >> 2] = in;
          count += in;
        }
        // Edge contact: in one of the 2x2 squares of the block, a diagonal pair in, the other out.
        for (int f = 0; f < 2; ++f) {
          if (b[f][0][0] == b[f][1][1] && b[f][0][1] == b[f][1][0] && b[f][0][0] != b[f][0][1])
            return true;
          if (b[0][f][0] == b[1][f][1] && b[0][f][1] == b[1][f][0] && b[0][f][0] != b[0][f][1])
            return true;
          if (b[0][0][f] == b[1][1][f] && b[0][1][f] == b[1][0][f] && b[0][0][f] != b[0][1][f])
            return true;
        }
        // Corner contact: exactly two opposite corners in, or their complement.
        for (int a = 0; a < 8; ++a) {
          const int o = 7 - a;
          bool only = true;
          for (int x = 0; x < 8; ++x) {
            const bool in = b[x & 1][x >> 1 & 1][x >> 2];
            if (in != (x == a || x == o)) only = false;
          }
          bool only_out = true;
          for (int x = 0; x < 8; ++x) {
            const bool in = b[x & 1][x >> 1 & 1][x >> 2];
            if (in != !(x == a || x == o)) only_out = false;
          }
          if (only || only_out) return true;
        }
        (void)count;
      }
  return false;
}

TEST(VoxelMesh, SingleVoxelIsAnOutwardCube) {
  Scene s;
  s.ids = IdGrid(GridSpec{{3, 3, 3}, Vec3(1, 2, 3), 0.5}, 0);
  s.ids.at({1, 1, 1}) = 4;
  s.recount();
  const VoxelMesh m = boundary_mesh(s);
  ASSERT_EQ(m.quads.size(), 6u);
  ASSERT_EQ(m.vertices.size(), 8u);
  const Vec3 centre = s.spec().world(Coord{1, 1, 1});
  for (std::size_t f = 0; f < 6; ++f) {
    const auto& q = m.quads[f];
    const Vec3 a = m.vertices[q[0]], b = m.vertices[q[1]], c = m.vertices[q[2]],
               d = m.vertices[q[3]];
    const Vec3 n = (b - a).cross(c - a);
    const Vec3 mid = 0.25 * (a + b + c + d);
    EXPECT_NEAR(n.norm(), 0.25, 1e-12);               // unit square of side h = 0.5
    EXPECT_GT(n.dot(mid - centre), 0) << f;           // outward
    EXPECT_NEAR((mid - centre).norm(), 0.25, 1e-12);  // on the half-integer plane
    EXPECT_EQ(m.face_object[f], 4);
  }
}

/// Directed-edge balance: every directed edge (a, b) is matched by one (b, a).
void expect_closed_oriented(const VoxelMesh& m) {
  std::map<std::pair<int, int>, int> e;
  for (const auto& q : m.quads)
    for (int n = 0; n < 4; ++n) ++e[{q[n], q[(n + 1) % 4]}];
  for (const auto& [ab, count] : e) {
    const auto it = e.find({ab.second, ab.first});
    ASSERT_NE(it, e.end());
    EXPECT_EQ(it->second, count);
  }
}

TEST(VoxelMesh, EulerCharacteristicMatchesTheVoxelsOnRandomBlobs) {
  std::mt19937 g(5);
  int manifold_cases = 0;
  for (int trial = 0; trial < 200; ++trial) {
    Scene s;
    s.ids = IdGrid(GridSpec{{4, 4, 3}, Vec3::Zero(), 1.0}, 0);
    for (std::size_t n = 0; n < s.ids.size(); ++n) s.ids[n] = g() % 3 == 0 ? 1 + g() % 2 : 0;
    s.recount();
    for (const auto& o : s.objects) {
      const VoxelMesh m = boundary_mesh(s, o.id);
      expect_closed_oriented(m);
      std::set<std::pair<int, int>> edges;
      for (const auto& q : m.quads)
        for (int n = 0; n < 4; ++n) edges.insert(std::minmax(q[n], q[(n + 1) % 4]));
      const long chi = static_cast<long>(m.vertices.size()) - static_cast<long>(edges.size()) +
                       static_cast<long>(m.quads.size());
      if (!has_critical_contact(s, o.id)) {
        ++manifold_cases;
        EXPECT_EQ(chi, 2 * cubical_euler(s, o.id)) << "trial " << trial;
      }
    }
  }
  EXPECT_GT(manifold_cases, 20);
}

TEST(VoxelMesh, EdgeContactGivesAFourFaceEdge) {
  Scene s;
  s.ids = IdGrid(GridSpec{{2, 2, 1}, Vec3::Zero(), 1.0}, 0);
  s.ids.at({0, 0, 0}) = 1;
  s.ids.at({1, 1, 0}) = 1;
  s.recount();
  const VoxelMesh m = boundary_mesh(s);
  EXPECT_EQ(m.quads.size(), 12u);
  EXPECT_EQ(m.vertices.size(), 14u);  // the shared edge's two vertices are merged
  expect_closed_oriented(m);
  const MeshReport rep = validate(to_triangle_mesh(m));
  EXPECT_TRUE(rep.is_closed());
  EXPECT_GT(rep.nonmanifold_edges, 0u);
}

TEST(VoxelMesh, WrittenMeshesValidateAndRevoxelizeToTheSameVoxels) {
  TempDir dir;
  const GridSpec spec{{20, 18, 14}, Vec3(-1, -0.9, -0.7), 0.1};
  const Primitive solids[] = {make_ball(Vec3(0, 0, 0), 0.75), make_torus(Vec3(0, 0, 0), 0.6, 0.25)};
  for (const auto& p : solids) {
    const Scene s = from_mask(rasterize(p, spec));
    ASSERT_FALSE(has_critical_contact(s, 1));
    const VoxelMesh m = boundary_mesh(s);
    for (const char* ext : {".off", ".obj", ".ply"}) {
      SCOPED_TRACE(std::string(p.describe()) + ext);
      const fs::path f = dir / (std::string("m") + ext);
      VoxelMeshWriteOptions o;
      for (ObjectId id : m.face_object) o.face_colours.push_back(mesh_object_colour(id));
      write_voxel_mesh(f, m, o);
      const TriangleMesh t = read_mesh(f);
      EXPECT_EQ(t.num_faces(), 2 * m.quads.size());
      const MeshReport rep = validate(t);
      EXPECT_TRUE(rep.is_watertight()) << rep.defects();
      EXPECT_GT(rep.signed_volume, 0);  // outward
      EXPECT_NEAR(rep.signed_volume, s.objects[0].voxels * 1e-3, 1e-9);
      // Faces lie on half-integer planes: voxel centres are never on them, so the centre rule
      // gives back exactly the voxels.
      EXPECT_EQ(voxelize_mesh(t, spec).data(), rasterize(p, spec).data());
    }
    // The torus has genus 1: χ = 0; the ball χ = 2.
    std::set<std::pair<int, int>> edges;
    for (const auto& q : m.quads)
      for (int n = 0; n < 4; ++n) edges.insert(std::minmax(q[n], q[(n + 1) % 4]));
    const long chi = static_cast<long>(m.vertices.size()) - static_cast<long>(edges.size()) +
                     static_cast<long>(m.quads.size());
    EXPECT_EQ(chi, p.kind == Primitive::Kind::Torus ? 0 : 2);
  }
}

TEST(VoxelMesh, TouchingObjectsGetSeparateClosedSurfaces) {
  Scene s;
  s.ids = IdGrid(GridSpec{{2, 1, 1}, Vec3::Zero(), 1.0}, 0);
  s.ids[0] = 1;
  s.ids[1] = 2;
  s.recount();
  const VoxelMesh m = boundary_mesh(s);
  EXPECT_EQ(m.quads.size(), 12u);     // the shared face appears once per object
  EXPECT_EQ(m.vertices.size(), 16u);  // no vertex shared between objects
  expect_closed_oriented(m);
  EXPECT_EQ(boundary_mesh(s, 2).quads.size(), 6u);
}

}  // namespace
}  // namespace vox
