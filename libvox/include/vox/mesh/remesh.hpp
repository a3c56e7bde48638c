// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// \file Mesh families and smooth corner normals through OpenMesh's half-edge structure
/// (libvox/src/mesh/openmesh_tools.cpp, the only OpenMesh translation unit): Loop subdivision
/// and quadric decimation make a family of tessellations of one surface (`vox mesh`, the
/// `subdivide` / `decimate` keys of a mesh solid in a config); corner normals give the
/// `true:phong` normals (vox/normals/normals.hpp). Meshes enter and leave as vox::TriangleMesh;
/// OpenMesh's own readers and writers are not used (mesh.hpp says why).

#include <array>
#include <cstddef>
#include <string>
#include <vector>

#include "vox/mesh/mesh.hpp"

namespace vox {

/// Largest number of faces subdivide_loop produces (4^k growth: refused beyond this).
inline constexpr std::size_t kMaxRemeshFaces = std::size_t{1} << 25;

/// `iterations` steps of Loop subdivision (Loop 1987; OpenMesh's LoopT: every triangle split in
/// four, vertices moved by Loop's weights; boundary edges split at their midpoint, boundary
/// vertices moved by the 1-6-1 curve rule). Faces: F·4^iterations; the vertices approach the C²
/// limit surface, which lies inside the input's convex parts (an icosphere shrinks towards a
/// slightly smaller, almost round surface). 0 iterations returns the mesh unchanged.
///
/// Input and result are checked as load_scene checks a mesh (vox::validate): the input must be
/// manifold, consistently oriented, without duplicate faces or faces with a repeated vertex
/// (what a half-edge structure can hold; open boundaries are allowed), and the result must have
/// none of the defects the input did not have (open, non-manifold, inconsistent orientation,
/// duplicate faces, self-intersections). `name` names the mesh in messages.
/// \throws InvalidInput "subdivide_loop: mesh 'NAME': <defects> ..." for a refused input or a
/// broken result, iterations outside 0..8 or a result above kMaxRemeshFaces faces.
TriangleMesh subdivide_loop(const TriangleMesh& mesh, int iterations,
                            const std::string& name = "mesh");

/// Quadric edge-collapse decimation (Garland & Heckbert 1997; OpenMesh's DecimaterT with
/// ModQuadricT, plus ModNormalFlippingT so that no face turns over) down to `target_faces`
/// faces: a collapse removes two faces of a closed mesh, so the result has target_faces or
/// target_faces − 1 faces, more only when no legal collapse is left (OpenMesh keeps the mesh
/// manifold: a collapse that would break the link condition is skipped). Half-edge collapses:
/// every surviving vertex keeps its position (the vertex order is OpenMesh's after garbage
/// collection).
/// A mesh with at most target_faces faces is returned unchanged. Same input and result checks
/// as subdivide_loop ("decimate_quadric: mesh 'NAME' to N faces: the result is open: ...").
/// \throws InvalidInput for a refused input, a broken result or target_faces < 4.
TriangleMesh decimate_quadric(const TriangleMesh& mesh, std::size_t target_faces,
                              const std::string& name = "mesh");

/// Faces more than this far apart (angle between their normals, degrees) meet at a crease:
/// corner_normals does not smooth across it (a cube stays flat-faced, an icosahedron, 41.8°
/// between neighbours, is smooth).
inline constexpr double kCreaseAngleDegrees = 60.0;

/// Smooth normal of every face corner (per face f, corner i at vertex F(f, i)): the
/// angle-weighted average normalize(Σ_g angle_g(v)·n_g) of the unit face normals n_g of the
/// faces g around the vertex that are reachable from f without crossing a crease (an edge whose
/// two faces' normals are more than crease_degrees apart) or a boundary; at a vertex without
/// creases, the angle-weighted vertex normal of Thürmer & Wüthrich (= the Bærentzen–Aanæs vertex
/// pseudo-normal of `true`). The fans are walked on OpenMesh's half-edge structure. Faces with a
/// repeated vertex get zero vectors; a zero sum (zero-area fan) gives the face normal.
/// \throws InvalidInput "mesh 'NAME': <defects> ..." when the mesh is non-manifold,
/// inconsistently oriented or has duplicate faces (open boundaries are fine).
std::vector<std::array<Vec3, 3>> corner_normals(const TriangleMesh& mesh,
                                                double crease_degrees = kCreaseAngleDegrees,
                                                const std::string& name = "mesh");

}  // namespace vox
