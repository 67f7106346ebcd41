#pragma once
// Mesh shapes: a triangle mesh read from a file (OBJ, PLY, OFF, STL, through
// OpenMesh's IO), refined by 1-to-4 midpoint splits: s splits give 4^s F0
// triangles on the same flat facets, so the area is exact at every s.

#include <filesystem>
#include <string>

#include "scene/scene_file.hpp"
#include "scene/scene_mesh.hpp"

namespace radfmm {

struct MeshReadOptions {
  // Refuse zero-area triangles (the scene file's "strict": true) instead
  // of dropping them
  bool strict = false;
};

// A triangle whose |(b - a) x (c - a)| is at most this times its longest
// edge squared has zero area: the bound of makePatches (patches.cpp), which
// would refuse it; midpoint splits keep the ratio, so no child is refused.
inline constexpr double kMeshDegenerateRelativeArea = 1e-12;

// Reads `file`, triangulates polygons as fans from their first vertex and maps
// the vertices by `worldFromFile` (reversing windings if it mirrors).
// Zero-area triangles (and faces with a repeated vertex, which OpenMesh
// drops) are dropped and counted in MeshSpec::degenerateDropped, or refused
// with options.strict. A non-manifold mesh loads: its triangles are what
// radiosity needs (refineMesh splits each).
// `where` (e.g. "x.json: shapes[3].file") prefixes every InputError.
MeshSpec readMeshFile(const std::filesystem::path& file, const Affine3x4& worldFromFile,
                      const std::string& where, const MeshReadOptions& options = {});

double meshArea(const MeshSpec& mesh);

inline Index meshTriangles(const MeshSpec& mesh, int splits) {
  return static_cast<Index>(mesh.faces.rows()) << (2 * splits);
}

// The mesh after `splits` rounds of midpoint subdivision. Children of a face
// (a, b, c) come in its place, as (a, ab, ca), (ab, b, bc), (ca, bc, c),
// (ab, bc, ca): same winding, deterministic order. Triangles that share no
// manifold edge (a non-manifold file) split on their own.
SceneMesh refineMesh(const MeshSpec& mesh, int splits);

}  // namespace radfmm
