#pragma once
// The mesh every shape generator builds: an OpenMesh triangle mesh with
// shared vertices and double-precision points (the default float points
// would lose digits in millimetre scenes and in the 1e8-scaled tests). Face
// order is patch order; each face keeps the vertex order it was added with,
// so (v1 - v0) x (v2 - v0) is its front normal.
//
// Internal to src/scene: users see Patches and GeneratedScene instead.

#include <OpenMesh/Core/IO/MeshIO.hh>
#include <OpenMesh/Core/Mesh/PolyMesh_ArrayKernelT.hh>
#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>
#include <stdexcept>

#include "core/types.hpp"

namespace radfmm {

struct SceneMeshTraits : OpenMesh::DefaultTraits {
  using Point = OpenMesh::Vec3d;
  using Normal = OpenMesh::Vec3d;
};
using SceneMesh = OpenMesh::TriMesh_ArrayKernelT<SceneMeshTraits>;
// For reading files whose faces may be polygons.
using ScenePolyMesh = OpenMesh::PolyMesh_ArrayKernelT<SceneMeshTraits>;

inline OpenMesh::Vec3d toPoint(const Vec3& v) { return {v.x(), v.y(), v.z()}; }
inline Vec3 toVec3(const OpenMesh::Vec3d& p) { return {p[0], p[1], p[2]}; }

// Adds triangle (a, b, c), or (a, c, b) when `flip`. Generators only make
// manifold meshes, so OpenMesh refusing a face is a bug, not an input error.
inline void addTriangle(SceneMesh& mesh, OpenMesh::VertexHandle a, OpenMesh::VertexHandle b,
                        OpenMesh::VertexHandle c, bool flip = false) {
  const OpenMesh::FaceHandle f = flip ? mesh.add_face(a, c, b) : mesh.add_face(a, b, c);
  if (!f.is_valid()) throw std::logic_error("scene mesh: OpenMesh rejected a triangle");
}

}  // namespace radfmm
