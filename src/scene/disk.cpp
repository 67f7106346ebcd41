#include "scene/disk.hpp"

#include <cmath>
#include <numbers>
#include <vector>

namespace radfmm {

namespace {

// Vertices on each ring's outer circle per unit of ring index (hexagonal).
constexpr int kSectors = 6;

// Two unit vectors with e1 x e2 = n, so angles grow counter-clockwise about n.
std::pair<Vec3, Vec3> planeAxes(const Vec3& n) {
  const Vec3 helper = std::abs(n.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY();
  const Vec3 e1 = helper.cross(n).normalized();
  return {e1, n.cross(e1)};
}

}  // namespace

SceneMesh makeDisk(const DiskSpec& disk, int rings) {
  // Not a structured binding: clang before 16 cannot capture one in a lambda
  const std::pair<Vec3, Vec3> axes = planeAxes(disk.normal);
  const Vec3& e1 = axes.first;
  const Vec3& e2 = axes.second;
  SceneMesh mesh;
  const auto circle = [&](int k) {
    // The 6k vertices of circle k, from angle 0 counter-clockwise
    std::vector<OpenMesh::VertexHandle> vs;
    const int count = kSectors * k;
    const double r = disk.radius * k / rings;
    for (int j = 0; j < count; ++j) {
      const double angle = 2.0 * std::numbers::pi * j / count;
      vs.push_back(mesh.add_vertex(
          toPoint(disk.center + r * (std::cos(angle) * e1 + std::sin(angle) * e2))));
    }
    return vs;
  };

  // Ring 1: a fan about the centre
  const OpenMesh::VertexHandle centre = mesh.add_vertex(toPoint(disk.center));
  std::vector<OpenMesh::VertexHandle> inner = circle(1);
  for (int j = 0; j < kSectors; ++j) {
    addTriangle(mesh, centre, inner[j], inner[(j + 1) % kSectors]);
  }

  // Rings 2..m: zip the inner circle (6(k-1) vertices) to the outer one (6k),
  // always advancing the side whose next vertex comes first in angle
  for (int k = 2; k <= rings; ++k) {
    std::vector<OpenMesh::VertexHandle> outer = circle(k);
    const int nIn = static_cast<int>(inner.size());
    const int nOut = static_cast<int>(outer.size());
    int i = 0, o = 0;
    while (i < nIn || o < nOut) {
      // Next angles as fractions of a turn; compare i+1 / nIn with o+1 / nOut exactly
      const bool advanceOuter = i == nIn || (o < nOut && (o + 1) * nIn <= (i + 1) * nOut);
      if (advanceOuter) {
        addTriangle(mesh, inner[i % nIn], outer[o], outer[(o + 1) % nOut]);
        ++o;
      } else {
        addTriangle(mesh, inner[i], outer[o % nOut], inner[(i + 1) % nIn]);
        ++i;
      }
    }
    inner = std::move(outer);
  }
  return mesh;
}

}  // namespace radfmm
