#pragma once
// Mesh shapes: a triangle mesh read from a file (OBJ, PLY, OFF, STL, through
// OpenMesh's IO), refined by 1-to-4 midpoint splits: s splits give 4^s F0
// triangles on the same flat facets, so the area is exact at every s.

#include <filesystem>
#include <string>

#include "scene/scene_file.hpp"
#include "scene/scene_mesh.hpp"

namespace radfmm {

// Reads `file`, triangulates polygons as fans from their first vertex and maps
// the vertices by `worldFromFile` (reversing windings if it mirrors).
// `where` (e.g. "x.json: shapes[3].file") prefixes every InputError.
MeshSpec readMeshFile(const std::filesystem::path& file, const Affine3x4& worldFromFile,
                      const std::string& where);

double meshArea(const MeshSpec& mesh);

inline Index meshTriangles(const MeshSpec& mesh, int splits) {
  return static_cast<Index>(mesh.faces.rows()) << (2 * splits);
}

// The mesh after `splits` rounds of midpoint subdivision. Children of a face
// (a, b, c) come in its place, as (a, ab, ca), (ab, b, bc), (ca, bc, c),
// (ab, bc, ca): same winding, deterministic order.
SceneMesh refineMesh(const MeshSpec& mesh, int splits);

}  // namespace radfmm
