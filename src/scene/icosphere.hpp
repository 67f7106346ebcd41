#pragma once
// Sphere patches: the geodesic icosahedron of frequency f. Each of the 20
// faces of an icosahedron is cut into f^2 triangles by a regular barycentric
// lattice and the lattice points are projected onto the sphere, giving
// 20 f^2 nearly equal triangles (the usual "geodesic sphere", class I).

#include "scene/scene_file.hpp"
#include "scene/scene_mesh.hpp"

namespace radfmm {

inline Index icosphereTriangles(int frequency) {
  return 20 * static_cast<Index>(frequency) * frequency;
}

// Normals (v1-v0) x (v2-v0) point away from the centre, or into it when
// `sphere.inward`. Deterministic: faces by icosahedron face, then lattice row.
SceneMesh makeIcosphere(const SphereSpec& sphere, int frequency);

}  // namespace radfmm
