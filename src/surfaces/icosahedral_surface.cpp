#include "surfaces/icosahedral_surface.hpp"

#include <array>
#include <cmath>
#include <stdexcept>
#include <vector>

namespace radfmm {

namespace {

// 20 * 4^12 = 335 million triangles: far beyond any proxy count, and the
// largest level whose count a caller could still allocate.
constexpr int kMaxLevel = 12;

using Triangle = std::array<Vec3, 3>;  // unit vectors, counter-clockwise seen from outside

// The 20 faces of the icosahedron with vertices (0, +-1, +-phi) and their
// cyclic permutations, on the unit sphere, each wound outward.
std::vector<Triangle> icosahedron() {
  const double phi = 0.5 * (1.0 + std::sqrt(5.0));
  const std::array<Vec3, 12> v = {Vec3(-1, phi, 0),  Vec3(1, phi, 0),   Vec3(-1, -phi, 0),
                                  Vec3(1, -phi, 0),  Vec3(0, -1, phi),  Vec3(0, 1, phi),
                                  Vec3(0, -1, -phi), Vec3(0, 1, -phi),  Vec3(phi, 0, -1),
                                  Vec3(phi, 0, 1),   Vec3(-phi, 0, -1), Vec3(-phi, 0, 1)};
  constexpr std::array<std::array<int, 3>, 20> kFaces = {{
      {0, 11, 5},  {0, 5, 1},  {0, 1, 7},  {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
      {11, 10, 2}, {10, 7, 6}, {7, 1, 8},  {3, 9, 4},  {3, 4, 2},   {3, 2, 6}, {3, 6, 8},
      {3, 8, 9},   {4, 9, 5},  {2, 4, 11}, {6, 2, 10}, {8, 6, 7},   {9, 8, 1},
  }};
  std::vector<Triangle> faces;
  faces.reserve(kFaces.size());
  for (const auto& f : kFaces) {
    Triangle t = {v[f[0]].normalized(), v[f[1]].normalized(), v[f[2]].normalized()};
    if ((t[1] - t[0]).cross(t[2] - t[0]).dot(t[0] + t[1] + t[2]) < 0.0) std::swap(t[1], t[2]);
    faces.push_back(t);
  }
  return faces;
}

// Each triangle into four at its edge midpoints, pushed onto the sphere.
// The midpoint of an edge is computed from the same two vectors by both
// triangles sharing it (a + b == b + a exactly), so the surface stays closed.
std::vector<Triangle> subdivide(const std::vector<Triangle>& coarse) {
  std::vector<Triangle> fine;
  fine.reserve(4 * coarse.size());
  for (const Triangle& t : coarse) {
    const Vec3 ab = (t[0] + t[1]).normalized();
    const Vec3 bc = (t[1] + t[2]).normalized();
    const Vec3 ca = (t[2] + t[0]).normalized();
    fine.push_back({t[0], ab, ca});
    fine.push_back({ab, t[1], bc});
    fine.push_back({ca, bc, t[2]});
    fine.push_back({ab, bc, ca});
  }
  return fine;
}

// The unit sphere's triangles at `level`, after checking the arguments.
std::vector<Triangle> unitTriangles(double radius, int level) {
  if (level < 0 || level > kMaxLevel) {
    throw std::invalid_argument("icosahedralSurface: level outside [0, 12]");
  }
  if (!(radius > 0.0) || !std::isfinite(radius)) {
    throw std::invalid_argument("icosahedralSurface: radius not positive and finite");
  }
  std::vector<Triangle> unit = icosahedron();
  for (int k = 0; k < level; ++k) unit = subdivide(unit);
  return unit;
}

}  // namespace

int icosahedralLevelFor(Index count) {
  int level = 0;
  Index triangles = 20;
  while (triangles < count && level < kMaxLevel) {
    triangles *= 4;
    ++level;
  }
  return level;
}

Surface icosahedralSurface(const Vec3& centre, double radius, int level, bool facingCentre) {
  // The subdivided unit icosahedron
  const std::vector<Triangle> unit = unitTriangles(radius, level);

  // Place each triangle's sample on the sphere (centre, radius)
  const Index n = static_cast<Index>(unit.size());
  const double facing = facingCentre ? -1.0 : 1.0;
  Surface s;
  s.centre.resize(n, 3);
  s.normal.resize(n, 3);
  s.area.resize(n);
  for (Index i = 0; i < n; ++i) {
    const Triangle& t = unit[static_cast<std::size_t>(i)];
    const Vec3 direction = (t[0] + t[1] + t[2]).normalized();
    s.centre.row(i) = (centre + radius * direction).transpose();
    s.normal.row(i) = facing * direction.transpose();
    s.area(i) = 0.5 * radius * radius * (t[1] - t[0]).cross(t[2] - t[0]).norm();
  }
  return s;
}

Eigen::Matrix<double, Eigen::Dynamic, 9> icosahedralTriangles(const Vec3& centre, double radius,
                                                              int level) {
  const std::vector<Triangle> unit = unitTriangles(radius, level);
  Eigen::Matrix<double, Eigen::Dynamic, 9> triangles(static_cast<Index>(unit.size()), 9);
  for (Index i = 0; i < triangles.rows(); ++i) {
    for (int v = 0; v < 3; ++v) {
      triangles.row(i).segment<3>(3 * v) =
          (centre + radius * unit[static_cast<std::size_t>(i)][static_cast<std::size_t>(v)])
              .transpose();
    }
  }
  return triangles;
}

}  // namespace radfmm
