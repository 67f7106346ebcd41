#include "surfaces/covering_subset.hpp"

#include <algorithm>
#include <limits>
#include <numeric>
#include <stdexcept>

namespace radfmm {

namespace {

// The weight of a change of normal against a change of position (in units
// of lengthScale = h). At 2, a right angle (|dn| = sqrt 2) weighs 2 sqrt(2) h,
// the diagonal of a box face, so the faces of a box-filling cube are all
// picked before any face gets a second patch; smaller turns weigh less, so
// that on curved or mixed boxes, with more distinct normals than picks,
// positions are covered too. Measured (S-expansion, subset / icosa-xyz,
// seed radius, cutoff kDefaultFitCutoff, relative L2 error at receivers
// 8 h away; boxes of tests/test_expansions_setup.hpp):
//   weight            0.5     1       2       4       8       16      64
//   corner,  P = 40   1.6e-4  3.1e-4  3.3e-4  3.3e-4  3.3e-4  3.3e-4  3.3e-4
//   corner,  P = 80   1.7e-4  7.8e-5  1.1e-4  1.1e-4  1.1e-4  1.1e-4  1.1e-4
//   mixed,   P = 40   6.1e-3  4.3e-3  7.0e-3  1.3e-2  6.5e-2  6.6e-2  6.6e-2
//   mixed,   P = 80   2.3e-3  1.6e-3  1.1e-3  1.2e-2  5.5e-2  5.7e-2  5.7e-2
//   mixed,   P = 160  1.5e-4  6.9e-5  6.8e-5  6.6e-5  5.8e-5  6.6e-5  6.4e-5
//   ball,    P = 80   3.7e-3 at every weight
// (the mixed box has 83 distinct normals: with P < 83 a dominant normal
// term spends every pick on directions and leaves each wall one proxy).
// 1 and 2 are close; 2 keeps the cube property.
constexpr double kNormalWeight = 2.0;

// Candidates whose distances differ by less than this (relative) tie, and
// the lowest index wins. Regular grids are full of exact ties, which
// rounding would otherwise break differently for the same patches shifted
// or scaled, so two boxes with the same content would pick different
// subsets (measured: the S-expansion error of the corner box moved by 2x).
constexpr double kTieTolerance = 1e-9;

}  // namespace

std::vector<Index> coveringSubset(const Surface& patches, Index count, double lengthScale) {
  if (!(lengthScale > 0.0)) throw std::invalid_argument("coveringSubset: lengthScale <= 0");
  const Index n = patches.size();
  std::vector<Index> picks;
  if (count <= 0 || n == 0) return picks;
  if (count >= n) {
    picks.resize(static_cast<std::size_t>(n));
    std::iota(picks.begin(), picks.end(), Index{0});
    return picks;
  }

  const double invLength = 1.0 / lengthScale;
  const auto distance = [&](Index i, Index j) {
    return kNormalWeight * (patches.normal.row(i) - patches.normal.row(j)).norm() +
           invLength * (patches.centre.row(i) - patches.centre.row(j)).norm();
  };

  // Start from the patch nearest the centroid of the centres
  const Eigen::RowVector3d centroid = patches.centre.colwise().mean();
  Index first = 0;
  (patches.centre.rowwise() - centroid).rowwise().squaredNorm().minCoeff(&first);

  // Farthest-point sampling: nearest[i] is the distance from i to the picks
  std::vector<double> nearest(static_cast<std::size_t>(n), std::numeric_limits<double>::infinity());
  picks.reserve(static_cast<std::size_t>(count));
  Index next = first;
  for (Index k = 0; k < count; ++k) {
    picks.push_back(next);
    nearest[static_cast<std::size_t>(next)] = -1.0;  // never picked again
    Index farthest = -1;
    double farthestDistance = -1.0;
    for (Index i = 0; i < n; ++i) {
      double& d = nearest[static_cast<std::size_t>(i)];
      if (d < 0.0) continue;
      d = std::min(d, distance(i, next));
      if (d > farthestDistance * (1.0 + kTieTolerance)) {  // ties keep the lowest index
        farthestDistance = d;
        farthest = i;
      }
    }
    next = farthest;
  }

  std::sort(picks.begin(), picks.end());
  return picks;
}

}  // namespace radfmm
