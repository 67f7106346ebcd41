#include "scene/grid.hpp"

#include <algorithm>
#include <cmath>
#include <map>

namespace radfmm {

namespace {

// The grid with `level` cells along the longest of `lengths`, and along each
// other side the count nearest to square cells.
template <std::size_t D>
std::array<int, D> proportionalCounts(const std::array<double, D>& lengths, int level) {
  const double longest = *std::max_element(lengths.begin(), lengths.end());
  std::array<int, D> counts{};
  for (std::size_t k = 0; k < D; ++k) {
    counts[k] = std::max(1, static_cast<int>(std::lround(level * lengths[k] / longest)));
  }
  return counts;
}

// In-plane axes (a, b) of each unit-cube face, ordered so that e_a x e_b is the
// face's outward normal; faces as kBoxFaceNames.
constexpr std::array<std::array<int, 2>, 6> kBoxFaceAxes = {
    {{2, 1}, {1, 2}, {0, 2}, {2, 0}, {1, 0}, {0, 1}}};

}  // namespace

std::array<double, 2> quadSideLengths(const QuadSpec& quad) {
  const auto& c = quad.corners;
  return {0.5 * ((c[1] - c[0]).norm() + (c[2] - c[3]).norm()),
          0.5 * ((c[3] - c[0]).norm() + (c[2] - c[1]).norm())};
}

double quadArea(const QuadSpec& quad) {
  const auto& c = quad.corners;
  return 0.5 * ((c[1] - c[0]).cross(c[2] - c[0]).norm() + (c[2] - c[0]).cross(c[3] - c[0]).norm());
}

QuadGrid quadGrid(const QuadSpec& quad, int level) {
  const std::array<int, 2> n = proportionalCounts(quadSideLengths(quad), level);
  return {n[0], n[1]};
}

SceneMesh makeQuadGrid(const QuadSpec& quad, const QuadGrid& grid) {
  const auto& c = quad.corners;
  SceneMesh mesh;
  // Bilinear lattice points, row j of v, column i of u
  std::vector<OpenMesh::VertexHandle> point;
  point.reserve(static_cast<std::size_t>((grid.u + 1) * (grid.v + 1)));
  for (int j = 0; j <= grid.v; ++j) {
    const double t = static_cast<double>(j) / grid.v;
    for (int i = 0; i <= grid.u; ++i) {
      const double s = static_cast<double>(i) / grid.u;
      const Vec3 p =
          (1 - s) * (1 - t) * c[0] + s * (1 - t) * c[1] + s * t * c[2] + (1 - s) * t * c[3];
      point.push_back(mesh.add_vertex(toPoint(p)));
    }
  }
  const auto at = [&](int i, int j) {
    return point[static_cast<std::size_t>(j * (grid.u + 1) + i)];
  };
  // Two triangles per cell, both (c1-c0) x (c3-c0)-facing
  for (int j = 0; j < grid.v; ++j) {
    for (int i = 0; i < grid.u; ++i) {
      addTriangle(mesh, at(i, j), at(i + 1, j), at(i + 1, j + 1));
      addTriangle(mesh, at(i, j), at(i + 1, j + 1), at(i, j + 1));
    }
  }
  return mesh;
}

std::array<double, 3> boxEdgeLengths(const BoxSpec& box) {
  const auto& m = box.worldFromUnit;
  return {m.col(0).norm(), m.col(1).norm(), m.col(2).norm()};
}

double boxArea(const BoxSpec& box) {
  double area = 0.0;
  for (int face = 0; face < 6; ++face) {
    if (box.open[face]) continue;
    const auto& axes = kBoxFaceAxes[face];
    area += box.worldFromUnit.col(axes[0]).cross(box.worldFromUnit.col(axes[1])).norm();
  }
  return area;
}

BoxGrid boxGrid(const BoxSpec& box, int level) {
  return proportionalCounts(boxEdgeLengths(box), level);
}

Index boxTriangles(const BoxSpec& box, const BoxGrid& grid) {
  Index count = 0;
  for (int face = 0; face < 6; ++face) {
    if (!box.open[face])
      count += 2 * Index{grid[kBoxFaceAxes[face][0]]} * grid[kBoxFaceAxes[face][1]];
  }
  return count;
}

SceneMesh makeBoxGrid(const BoxSpec& box, const BoxGrid& grid) {
  const Eigen::Matrix3d linear = box.worldFromUnit.leftCols<3>();
  const Vec3 offset = box.worldFromUnit.col(3);
  // A mirroring map turns outward triangles inward: undo it, then apply "inward"
  const bool flip = box.inward != (linear.determinant() < 0.0);
  SceneMesh mesh;
  // Lattice points on the surface, shared by the faces meeting at an edge
  std::map<std::array<int, 3>, OpenMesh::VertexHandle> vertexOf;
  const auto vertex = [&](const std::array<int, 3>& lattice) {
    auto it = vertexOf.find(lattice);
    if (it == vertexOf.end()) {
      const Vec3 unit(static_cast<double>(lattice[0]) / grid[0],
                      static_cast<double>(lattice[1]) / grid[1],
                      static_cast<double>(lattice[2]) / grid[2]);
      it = vertexOf.emplace(lattice, mesh.add_vertex(toPoint(linear * unit + offset))).first;
    }
    return it->second;
  };

  for (int face = 0; face < 6; ++face) {
    if (box.open[face]) continue;
    const int axis = face / 2;
    // Not a structured binding: clang before 16 cannot capture one in a lambda
    const int a = kBoxFaceAxes[face][0], b = kBoxFaceAxes[face][1];
    const auto at = [&](int i, int j) {
      std::array<int, 3> lattice{};
      lattice[axis] = face % 2 == 0 ? 0 : grid[axis];
      lattice[a] = i;
      lattice[b] = j;
      return vertex(lattice);
    };
    for (int j = 0; j < grid[b]; ++j) {
      for (int i = 0; i < grid[a]; ++i) {
        addTriangle(mesh, at(i, j), at(i + 1, j), at(i + 1, j + 1), flip);
        addTriangle(mesh, at(i, j), at(i + 1, j + 1), at(i, j + 1), flip);
      }
    }
  }
  return mesh;
}

}  // namespace radfmm
