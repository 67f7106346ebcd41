#include "scene/icosphere.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <vector>

namespace radfmm {

namespace {

// The 12 vertices of an icosahedron, (0, +-1, +-phi) and its cyclic
// permutations, and its 20 faces.
std::array<Vec3, 12> icosahedronVertices() {
  const double phi = 0.5 * (1.0 + std::sqrt(5.0));
  return {Vec3(-1, phi, 0), Vec3(1, phi, 0), Vec3(-1, -phi, 0), Vec3(1, -phi, 0),
          Vec3(0, -1, phi), Vec3(0, 1, phi), Vec3(0, -1, -phi), Vec3(0, 1, -phi),
          Vec3(phi, 0, -1), Vec3(phi, 0, 1), Vec3(-phi, 0, -1), Vec3(-phi, 0, 1)};
}

constexpr std::array<std::array<int, 3>, 20> kIcosahedronFaces = {{
    {0, 11, 5},  {0, 5, 1},  {0, 1, 7},  {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
    {11, 10, 2}, {10, 7, 6}, {7, 1, 8},  {3, 9, 4},  {3, 4, 2},   {3, 2, 6}, {3, 6, 8},
    {3, 8, 9},   {4, 9, 5},  {2, 4, 11}, {6, 2, 10}, {8, 6, 7},   {9, 8, 1},
}};

// A lattice point named by its barycentric weights on the icosahedron's
// vertices: (vertex, weight) pairs with non-zero weight, sorted by vertex, so
// that a point on an edge shared by two faces gets one key, hence one vertex.
using LatticeKey = std::array<int, 6>;

LatticeKey latticeKey(const std::array<int, 3>& corner, const std::array<int, 3>& weight) {
  std::array<std::pair<int, int>, 3> pairs;
  for (int k = 0; k < 3; ++k) pairs[k] = {weight[k] == 0 ? -1 : corner[k], weight[k]};
  std::sort(pairs.begin(), pairs.end());
  LatticeKey key{};
  for (int k = 0; k < 3; ++k) {
    key[2 * k] = pairs[k].first;
    key[2 * k + 1] = pairs[k].first < 0 ? 0 : pairs[k].second;
  }
  return key;
}

}  // namespace

SceneMesh makeIcosphere(const SphereSpec& sphere, int frequency) {
  const std::array<Vec3, 12> ico = icosahedronVertices();
  const int f = frequency;
  SceneMesh mesh;
  std::map<LatticeKey, OpenMesh::VertexHandle> vertexOf;

  for (const std::array<int, 3>& corners : kIcosahedronFaces) {
    const Vec3& a = ico[corners[0]];
    Vec3 b = ico[corners[1]];
    Vec3 c = ico[corners[2]];
    std::array<int, 3> order = corners;
    // Orient each face outward, whatever the table's winding
    if ((b - a).cross(c - a).dot(a + b + c) < 0.0) {
      std::swap(b, c);
      std::swap(order[1], order[2]);
    }

    // Lattice point P(p, q) = a + p/f (b - a) + q/f (c - a), projected
    const auto vertex = [&](int p, int q) {
      const LatticeKey key = latticeKey(order, {f - p - q, p, q});
      auto it = vertexOf.find(key);
      if (it == vertexOf.end()) {
        const Vec3 flat = ((f - p - q) * a + p * b + q * c) / f;
        const Vec3 onSphere = sphere.center + sphere.radius * flat.normalized();
        it = vertexOf.emplace(key, mesh.add_vertex(toPoint(onSphere))).first;
      }
      return it->second;
    };

    // Up triangles P(p,q) P(p+1,q) P(p,q+1); down ones fill the gaps
    for (int q = 0; q < f; ++q) {
      for (int p = 0; p + q < f; ++p) {
        addTriangle(mesh, vertex(p, q), vertex(p + 1, q), vertex(p, q + 1), sphere.inward);
        if (p + q + 2 <= f) {
          addTriangle(mesh, vertex(p + 1, q), vertex(p + 1, q + 1), vertex(p, q + 1),
                      sphere.inward);
        }
      }
    }
  }
  return mesh;
}

}  // namespace radfmm
