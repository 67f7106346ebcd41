#pragma once
// Scenes of axis-aligned square plates for the visibility tests (issue 12):
// a plate is an m x m grid of triangle pairs at height z, facing up (+z) or
// down, one shape.

#include <array>
#include <string>
#include <vector>

#include "scene/patches.hpp"

namespace radfmm::testing {

using Triangles = Eigen::Matrix<double, Eigen::Dynamic, 9>;

// An m x m grid on the square [x0, x0 + side]^2 at height z, facing +z
// (up) or -z, as shape `shape`.
inline void addSquare(std::vector<std::array<double, 9>>& out, std::vector<int>& shapes, int shape,
                      int m, double x0, double side, double z, bool up) {
  const double h = side / m;
  for (int a = 0; a < m; ++a) {
    for (int b = 0; b < m; ++b) {
      const double x = x0 + a * h, y = x0 + b * h;
      const std::array<std::array<double, 3>, 4> c{
          {{x, y, z}, {x + h, y, z}, {x + h, y + h, z}, {x, y + h, z}}};
      for (const auto& tri : {std::array<int, 3>{0, 1, 2}, std::array<int, 3>{0, 2, 3}}) {
        std::array<double, 9> t{};
        const int order[3] = {tri[0], up ? tri[1] : tri[2], up ? tri[2] : tri[1]};
        for (int k = 0; k < 3; ++k) {
          for (int d = 0; d < 3; ++d) t[3 * k + d] = c[order[k]][d];
        }
        out.push_back(t);
        shapes.push_back(shape);
      }
    }
  }
}

// An m x m grid of bilinear cells on the quad c0 c1 c2 c3 (c0 + s (c1 -
// c0) + t (c3 - c0) + s t (c0 - c1 + c2 - c3)), two triangles a cell,
// facing (c1 - c0) x (c3 - c0); twisted when the corners are not coplanar.
inline void addBilinear(std::vector<std::array<double, 9>>& out, std::vector<int>& shapes, int shape, int m,
                 const Vec3& c0, const Vec3& c1, const Vec3& c2, const Vec3& c3) {
  const auto at = [&](int a, int b) {
    const double s = static_cast<double>(a) / m, t = static_cast<double>(b) / m;
    return Vec3((1 - s) * (1 - t) * c0 + s * (1 - t) * c1 + s * t * c2 + (1 - s) * t * c3);
  };
  for (int a = 0; a < m; ++a) {
    for (int b = 0; b < m; ++b) {
      const Vec3 p00 = at(a, b), p10 = at(a + 1, b), p11 = at(a + 1, b + 1), p01 = at(a, b + 1);
      for (const auto& t : {std::array<Vec3, 3>{p00, p10, p11}, std::array<Vec3, 3>{p00, p11, p01}}) {
        std::array<double, 9> v{};
        for (int k = 0; k < 3; ++k) {
          for (int d = 0; d < 3; ++d) v[static_cast<std::size_t>(3 * k + d)] = t[static_cast<std::size_t>(k)][d];
        }
        out.push_back(v);
        shapes.push_back(shape);
      }
    }
  }
}

// Patches of the triangles, reflectance 0.5, shape `emitter` emitting 1.
inline Patches platePatches(const std::vector<std::array<double, 9>>& t,
                            const std::vector<int>& shape, int emitter,
                            std::vector<std::string> names) {
  const Index n = static_cast<Index>(t.size());
  Triangles v(n, 9);
  RgbField emission = RgbField::Zero(n, 3);
  for (Index i = 0; i < n; ++i) {
    for (int m = 0; m < 9; ++m) v(i, m) = t[static_cast<std::size_t>(i)][static_cast<std::size_t>(m)];
    if (shape[static_cast<std::size_t>(i)] == emitter) emission.row(i).setOnes();
  }
  return makePatches(v, RgbField::Constant(n, 3, 0.5), emission, shape, std::move(names));
}

}  // namespace radfmm::testing
