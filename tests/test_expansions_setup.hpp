#pragma once
// The two-box hand-built case of the expansion tests (exafmm-t's ladder of
// tests against direct sums): one box of patches, its S- and R-expansions,
// and receivers or sources in far boxes, all evaluated against the direct
// sum of Eq. (2). Used by tests/test_expansions.cpp (and for fixtures by
// the other surface and fit tests); the measurements quoted in
// surfaces/fit.hpp and surfaces/covering_subset.cpp were made on it.

#include <Eigen/Geometry>
#include <cmath>
#include <random>
#include <vector>

#include "surfaces/box_surfaces.hpp"
#include "surfaces/fit.hpp"
#include "surfaces/icosahedral_surface.hpp"

namespace radfmm::expansion_test {

// Appends the triangle (a, b, c) as a patch: centroid, (b-a)x(c-a) normal, area.
inline void addTriangle(std::vector<Vec3>& c, std::vector<Vec3>& n, std::vector<double>& area,
                        const Vec3& a, const Vec3& b, const Vec3& d) {
  const Vec3 cross = (b - a).cross(d - a);
  c.push_back((a + b + d) / 3.0);
  n.push_back(cross.normalized());
  area.push_back(0.5 * cross.norm());
}

inline Surface toSurface(const std::vector<Vec3>& c, const std::vector<Vec3>& n,
                         const std::vector<double>& area) {
  Surface s;
  const Index count = static_cast<Index>(c.size());
  s.centre.resize(count, 3);
  s.normal.resize(count, 3);
  s.area.resize(count);
  for (Index i = 0; i < count; ++i) {
    s.centre.row(i) = c[static_cast<std::size_t>(i)].transpose();
    s.normal.row(i) = n[static_cast<std::size_t>(i)].transpose();
    s.area(i) = area[static_cast<std::size_t>(i)];
  }
  return s;
}

// The box [-h, h]^3 around `centre` holding a room corner: three walls at
// 0.8 h from the centre, facing into the corner (normals +x, +y, +z), each a
// grid x grid grid of squares cut in two; grid = 8 gives 384 patches with
// three distinct normals (a box of the seed's scene B, the Cornell box).
inline BoxPatches roomCorner(const Vec3& centre, double h, int grid = 8) {
  std::vector<Vec3> c, n;
  std::vector<double> area;
  const double w = 0.8 * h;
  for (int axis = 0; axis < 3; ++axis) {
    const int u = (axis + 1) % 3, v = (axis + 2) % 3;
    const auto point = [&](int i, int j) {
      Vec3 p = centre;
      p(axis) -= w;
      p(u) += -w + 2.0 * w * i / grid;
      p(v) += -w + 2.0 * w * j / grid;
      return p;
    };
    // u x v = +axis, so counter-clockwise in (u, v) faces into the box
    for (int i = 0; i < grid; ++i) {
      for (int j = 0; j < grid; ++j) {
        addTriangle(c, n, area, point(i, j), point(i + 1, j), point(i + 1, j + 1));
        addTriangle(c, n, area, point(i, j), point(i + 1, j + 1), point(i, j + 1));
      }
    }
  }
  return {centre, h, toSurface(c, n, area)};
}

// Appends to `box` a ball of 20 * 4^level outward triangles (centre
// box.centre + offset, radius in h), turned by a fixed rotation so that its
// normals are not those of the icosahedral proxies (which would make icosa
// proxies exact for it).
inline void addBall(BoxPatches& box, const Vec3& offset, double radius, int level) {
  const double h = box.halfWidth;
  const Surface ball = icosahedralSurface(Vec3::Zero(), radius * h, level, false);
  const Eigen::Matrix3d turn = Eigen::AngleAxisd(0.7, Vec3(1.0, 2.0, 3.0).normalized()).matrix();
  const Vec3 ballCentre = box.centre + offset * h;
  Surface& s = box.patches;
  const Index first = s.size();
  s.centre.conservativeResize(first + ball.size(), 3);
  s.normal.conservativeResize(first + ball.size(), 3);
  s.area.conservativeResize(first + ball.size());
  for (Index i = 0; i < ball.size(); ++i) {
    s.centre.row(first + i) = (ballCentre + turn * ball.centre.row(i).transpose()).transpose();
    s.normal.row(first + i) = (turn * ball.normal.row(i).transpose()).transpose();
    s.area(first + i) = ball.area(i);
  }
}

// The room corner plus a ball of 80 triangles (radius 0.4 h): 464 patches
// with 83 distinct normals, a few more than the P = 80 proxies.
inline BoxPatches cornerAndBall(const Vec3& centre, double h, int grid = 8) {
  BoxPatches box = roomCorner(centre, h, grid);
  addBall(box, Vec3(0.2, 0.15, 0.1), 0.4, 1);
  return box;
}

// A ball of 320 triangles (radius 0.8 h) filling the box: a box of the
// seed's scene A, 320 distinct normals, four times the P = 80 proxies.
inline BoxPatches ballBox(const Vec3& centre, double h) {
  BoxPatches box{centre, h, Surface{}};
  box.patches.centre.resize(0, 3);
  box.patches.normal.resize(0, 3);
  box.patches.area.resize(0);
  addBall(box, Vec3::Zero(), 0.8, 2);
  return box;
}

// The 26 boxes of the ring at Chebyshev distance `distance` (in h) around the
// origin box, i.e. the offsets D * {-1, 0, 1}^3 without 0: D = 4 is the
// nearest ring of far boxes. In each, `perBox` triangles of area (0.1 h)^2
// at random points of the box: the first half with normals facing the origin
// box (tilted by up to 17 degrees), the rest with random normals
// (oblique receivers or sources). Fixed seed.
inline Surface farRing(const Vec3& centre, double h, double distance, int perBox,
                       unsigned seed = 7) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::vector<Vec3> c, n;
  std::vector<double> area;
  for (int dx = -1; dx <= 1; ++dx) {
    for (int dy = -1; dy <= 1; ++dy) {
      for (int dz = -1; dz <= 1; ++dz) {
        if (dx == 0 && dy == 0 && dz == 0) continue;
        const Vec3 boxCentre = centre + distance * h * Vec3(dx, dy, dz);
        for (int k = 0; k < perBox; ++k) {
          const Vec3 p = boxCentre + h * Vec3(uniform(rng), uniform(rng), uniform(rng));
          const Vec3 noise(gauss(rng), gauss(rng), gauss(rng));
          const Vec3 normal =
              k < perBox / 2 ? ((centre - p).normalized() + 0.3 * noise.normalized()) : noise;
          c.push_back(p);
          n.push_back(normal.normalized());
          area.push_back(0.01 * h * h);
        }
      }
    }
  }
  return toSurface(c, n, area);
}

inline Eigen::VectorXd randomValues(Index n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  Eigen::VectorXd x(n);
  for (Index i = 0; i < n; ++i) x(i) = uniform(rng);
  return x;
}

struct ExpansionError {
  double relativeL2 = 0.0;   // |y - y_direct| / |y_direct|
  double relativeMax = 0.0;  // max |y - y_direct| / max |y_direct|
  FitStats fit;
};

inline ExpansionError compare(const Eigen::VectorXd& y, const Eigen::VectorXd& direct) {
  ExpansionError e;
  e.relativeL2 = (y - direct).norm() / direct.norm();
  e.relativeMax = (y - direct).cwiseAbs().maxCoeff() / direct.cwiseAbs().maxCoeff();
  return e;
}

// S-expansion of the box's patches with values x (P2M), seen by `receivers`
// (M2P), against the direct sum.
inline ExpansionError sExpansionError(const SurfaceOptions& o, const BoxPatches& box,
                                      const Eigen::VectorXd& x, const Surface& receivers,
                                      double cutoff) {
  const Surface proxies = makeSProxy(o, box);
  const Surface checks = makeSCheck(o, box);
  FitStats stats;
  const Eigen::MatrixXd proxyFromCheck =
      regularisedPseudoInverse(formFactorMatrix(checks, proxies), cutoff, stats);
  const Eigen::VectorXd xProxy = proxyFromCheck * (formFactorMatrix(checks, box.patches) * x);
  ExpansionError e = compare(formFactorMatrix(receivers, proxies) * xProxy,
                             formFactorMatrix(receivers, box.patches) * x);
  e.fit = stats;
  return e;
}

// R-expansion of the far `sources` with values xFar (P2L), seen by the box's
// own patches (L2P), against the direct sum.
inline ExpansionError rExpansionError(const SurfaceOptions& o, const BoxPatches& box,
                                      const Surface& sources, const Eigen::VectorXd& xFar,
                                      double cutoff) {
  const Surface proxies = makeRProxy(o, box);
  const Surface checks = makeRCheck(o, box);
  FitStats stats;
  const Eigen::MatrixXd proxyFromCheck =
      regularisedPseudoInverse(formFactorMatrix(checks, proxies), cutoff, stats);
  const Eigen::VectorXd xProxy = proxyFromCheck * (formFactorMatrix(checks, sources) * xFar);
  ExpansionError e = compare(formFactorMatrix(box.patches, proxies) * xProxy,
                             formFactorMatrix(box.patches, sources) * xFar);
  e.fit = stats;
  return e;
}

}  // namespace radfmm::expansion_test
