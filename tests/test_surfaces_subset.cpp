// The subset strategy's choice of patches (coveringSubset) and the four
// surfaces of a box (method.md, section 3 and its Conventions): counts,
// radii, facing, the xyz check triangles, and subset triangles that are the
// box's own patches.

#include <gtest/gtest.h>

#include <algorithm>
#include <set>

#include "surfaces/box_surfaces.hpp"
#include "surfaces/covering_subset.hpp"
#include "test_expansions_setup.hpp"

namespace radfmm {
namespace {

using expansion_test::addTriangle;
using expansion_test::toSurface;

// A closed cube [-h, h]^3 around `centre`, outward normals, each face a
// grid x grid grid of squares cut in two.
Surface closedCube(const Vec3& centre, double h, int grid) {
  std::vector<Vec3> c, n;
  std::vector<double> area;
  for (int axis = 0; axis < 3; ++axis) {
    for (double side : {-1.0, 1.0}) {
      const int u = (axis + 1) % 3, v = (axis + 2) % 3;
      const auto point = [&](int i, int j) {
        Vec3 p = centre;
        p(axis) += side * h;
        p(u) += h * (-1.0 + 2.0 * i / grid);
        p(v) += h * (-1.0 + 2.0 * j / grid);
        return p;
      };
      for (int i = 0; i < grid; ++i) {
        for (int j = 0; j < grid; ++j) {
          // u x v = +axis: keep the winding on the + side, swap it on the - side
          const Vec3 a = point(i, j), b = point(i + 1, j), d = point(i + 1, j + 1),
                     e = point(i, j + 1);
          if (side > 0) {
            addTriangle(c, n, area, a, b, d);
            addTriangle(c, n, area, a, d, e);
          } else {
            addTriangle(c, n, area, a, d, b);
            addTriangle(c, n, area, a, e, d);
          }
        }
      }
    }
  }
  return toSurface(c, n, area);
}

TEST(SurfaceCoveringSubset, PicksOneOfEachDirectionOfACube) {
  const double h = 0.25;
  const Surface cube = closedCube(Vec3(1.0, 2.0, 3.0), h, 3);  // 108 patches
  const std::vector<Index> picks = coveringSubset(cube, 6, h);
  ASSERT_EQ(picks.size(), 6u);
  std::set<std::array<long, 3>> directions;
  for (Index i : picks) {
    const Vec3 n = cube.normal.row(i).transpose();
    directions.insert({std::lround(n.x()), std::lround(n.y()), std::lround(n.z())});
  }
  EXPECT_EQ(directions.size(), 6u) << "each of the six face normals exactly once";
}

TEST(SurfaceCoveringSubset, AllWhenAskedForAtLeastAllNoneForZero) {
  const Surface cube = closedCube(Vec3::Zero(), 1.0, 1);  // 12 patches
  for (Index count : {12, 13, 1000}) {
    const std::vector<Index> picks = coveringSubset(cube, count, 1.0);
    ASSERT_EQ(picks.size(), 12u);
    for (Index i = 0; i < 12; ++i) EXPECT_EQ(picks[static_cast<std::size_t>(i)], i);
  }
  EXPECT_TRUE(coveringSubset(cube, 0, 1.0).empty());
  EXPECT_THROW(coveringSubset(cube, 3, 0.0), std::invalid_argument);
}

TEST(SurfaceCoveringSubset, DeterministicAscendingAndDistinct) {
  const BoxPatches box = expansion_test::cornerAndBall(Vec3::Zero(), 1.0);
  const std::vector<Index> a = coveringSubset(box.patches, 80, 1.0);
  const std::vector<Index> b = coveringSubset(box.patches, 80, 1.0);
  EXPECT_EQ(a, b);
  ASSERT_EQ(a.size(), 80u);
  EXPECT_TRUE(std::is_sorted(a.begin(), a.end()));
  EXPECT_EQ(std::adjacent_find(a.begin(), a.end()), a.end()) << "no patch twice";
  EXPECT_GE(a.front(), 0);
  EXPECT_LT(a.back(), box.patches.size());
}

// On a plane (one normal) the picks spread: 16 of the 800 triangles of a
// 20 x 20 grid of spacing s. Sixteen points cannot cover a square of side
// 20 s with a radius under 20 s / (4 sqrt 2) = 3.5 s, and farthest-point
// picks are at least their covering radius apart; a clustered choice would
// have picks about s apart.
TEST(SurfaceCoveringSubset, PicksSpreadOverAPlane) {
  const int grid = 20;
  const double s = 0.1;
  std::vector<Vec3> c, n;
  std::vector<double> area;
  for (int i = 0; i < grid; ++i) {
    for (int j = 0; j < grid; ++j) {
      const Vec3 p(i * s, j * s, 0.0);
      addTriangle(c, n, area, p, p + Vec3(s, 0, 0), p + Vec3(s, s, 0));
      addTriangle(c, n, area, p, p + Vec3(s, s, 0), p + Vec3(0, s, 0));
    }
  }
  const Surface plane = toSurface(c, n, area);
  const std::vector<Index> picks = coveringSubset(plane, 16, 0.5 * grid * s);
  double closest = 1e300;
  for (Index i : picks) {
    for (Index j : picks) {
      if (i != j) closest = std::min(closest, (plane.centre.row(i) - plane.centre.row(j)).norm());
    }
  }
  EXPECT_GT(closest, 3.5 * s);
}

// A box of the sphere kind (320 distinct normals): 80 picks leave no patch
// normal far from a picked one. Bound: 80 directions evenly spread are about
// 23 degrees apart, so no direction need be more than ~15 degrees from one;
// 25 degrees leaves room for the position term's share of the distance.
TEST(SurfaceCoveringSubset, NormalsCoverTheDirectionsOfACurvedBox) {
  const BoxPatches box = expansion_test::ballBox(Vec3::Zero(), 1.0);
  const std::vector<Index> picks = coveringSubset(box.patches, 80, 1.0);
  Eigen::MatrixXd picked(static_cast<Index>(picks.size()), 3);
  for (std::size_t k = 0; k < picks.size(); ++k) {
    picked.row(static_cast<Index>(k)) = box.patches.normal.row(picks[k]);
  }
  const double cosBound = std::cos(25.0 * std::numbers::pi / 180.0);
  for (Index i = 0; i < box.patches.size(); ++i) {
    ASSERT_GT((picked * box.patches.normal.row(i).transpose()).maxCoeff(), cosBound) << i;
  }
}

}  // namespace
}  // namespace radfmm
