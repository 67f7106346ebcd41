// Flat leaves (methods/flat_leaves.hpp): which planar leaves lie in a
// coordinate plane of their cube, that the factored weights give the
// cube's weights' sums, and that mlfmm's P2M and L2P taking them give the
// full weights' sums.

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "boxes/normal_split.hpp"
#include "methods/chebyshev.hpp"
#include "methods/flat_leaves.hpp"
#include "methods/mlfmm.hpp"
#include "methods/planar_nodes.hpp"
#include "scene_fields.hpp"

namespace radfmm {
namespace {

TEST(FlatLeaves, BsFlatWallsAreFlatAlongTheirNormalsAxis) {
  // B's tree (leaves of 16): every planar leaf is of a flat wall or the
  // light (the bilinear left wall's leaves of two or more patches are not
  // planar, test_planar_nodes), and every one of them is flat, its axis
  // its normal's (B's walls lie along the axes; their centres' rounding
  // is 1e-13-ish, below the 1e-11 tolerance); a leaf of one patch along
  // the first axis
  const Patches& p = testing::cachedScene("b.json", 3000).patches;
  const NormalSplitTree split = normalSplitTree(p.centre, p.normal, 16);
  const BoxTree& t = split.tree;
  const auto n = testing::sortedRows<double>(t, p.normal);
  const auto c = testing::sortedRows<double>(t, p.centre);
  const PlanarNodes planar = planarNodes(t, n[0].data(), n[1].data(), n[2].data());
  const FlatLeaves flat = flatLeaves(t, planar, c[0].data(), c[1].data(), c[2].data());
  Index planarLeaves = 0;
  for (int node = 0; node < t.nodes(); ++node) {
    const auto u = static_cast<size_t>(node);
    if (!t.isLeaf(node)) {
      EXPECT_FALSE(flat.flat(node)) << "inner node " << node;
      continue;
    }
    if (!planar.planar[u]) {
      EXPECT_FALSE(flat.flat(node)) << "leaf " << node;
      continue;
    }
    ++planarLeaves;
    ASSERT_TRUE(flat.flat(node)) << "planar leaf " << node;
    // A leaf of one patch is flat along any axis (the first)
    if (t.patchEnd[u] - t.patchBegin[u] >= 2) {
      EXPECT_EQ(std::abs(planar.normal[u][flat.axis[u]]), 1.0) << "leaf " << node;
    } else {
      EXPECT_EQ(flat.axis[u], 0) << "leaf " << node;
    }
  }
  EXPECT_EQ(flat.count(), planarLeaves);
  EXPECT_GT(planarLeaves, 0);
}

TEST(FlatLeaves, ToleranceSeparatesRoundingFromAnOffset) {
  // Two coplanar patches with one normal (+z) in one leaf: a centre off
  // the plane by half the tolerance (in the cube's units) keeps the leaf
  // flat, by twice the tolerance (or by a tenth of the cube) does not
  Vec3Field centres(2, 3), normals(2, 3);
  normals << 0.0, 0.0, 1.0, 0.0, 0.0, 1.0;
  for (double off : {0.5 * kFlatTolerance, 2.0 * kFlatTolerance, 0.1}) {
    centres << 0.0, 0.0, 0.0, 1.0, 0.5, 0.0;
    const NormalSplitTree first = normalSplitTree(centres, normals, 4);
    // off in the cube's units: the half width of the one leaf
    centres(1, 2) = off * first.tree.halfWidth[0];
    const NormalSplitTree split = normalSplitTree(centres, normals, 4);
    ASSERT_EQ(split.tree.nodes(), 1);
    const auto n = testing::sortedRows<double>(split.tree, normals);
    const auto c = testing::sortedRows<double>(split.tree, centres);
    const PlanarNodes planar = planarNodes(split.tree, n[0].data(), n[1].data(), n[2].data());
    ASSERT_TRUE(planar.planar[0]);
    const FlatLeaves flat = flatLeaves(split.tree, planar, c[0].data(), c[1].data(), c[2].data());
    EXPECT_EQ(flat.flat(0), off < kFlatTolerance) << off;
    if (flat.flat(0)) {
      EXPECT_EQ(flat.axis[0], 2);
    }
  }
}

// Per axis k and precision: rows with a shared xi_k and random moments
// (every component non-zero), their factored weights' sums expanded against
// the sums of cubeWeights, and the contraction of a random local against
// cubeWeights times it. The same products in another order: 1e-13 of the
// largest in double, 2e-6 in float (a few ulps of sums of 16 terms).
template <typename Real>
void checkFactoredWeights(double bound) {
  using Matrix = Eigen::Matrix<Real, Eigen::Dynamic, Eigen::Dynamic>;
  const ChebyshevBasis basis(5);
  const int p = basis.order(), q = p * p, points = basis.points();
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  constexpr int kRows = 16, kCols = 3;
  for (bool moments : {false, true}) {
    for (int k = 0; k < 3; ++k) {
      SCOPED_TRACE(::testing::Message() << "axis " << k << " moments " << moments);
      const double xik = unit(rng);
      Matrix full = Matrix::Zero(points, kCols), sums = Matrix::Zero(moments ? 3 * q : q, kCols);
      Matrix rowsFull(kRows, points), rowsFlat(kRows, q);
      std::vector<Real> cube(static_cast<size_t>(points)), factored(static_cast<size_t>(3 * q));
      for (int r = 0; r < kRows; ++r) {
        Real xi[3], m[6], value[kCols];
        for (int d = 0; d < 3; ++d) xi[d] = static_cast<Real>(d == k ? xik : unit(rng));
        for (Real& e : m) e = static_cast<Real>(0.05 * unit(rng));
        for (Real& v : value) v = static_cast<Real>(unit(rng));
        const Real* moment = moments ? m : nullptr;
        basis.cubeWeights(xi, moment, cube.data());
        flatRowWeights(basis, k, xi, moment, factored.data());
        for (int c = 0; c < kCols; ++c) {
          for (int a = 0; a < points; ++a) full(a, c) += cube[static_cast<size_t>(a)] * value[c];
          for (int e = 0; e < sums.rows(); ++e) sums(e, c) += factored[static_cast<size_t>(e)] * value[c];
        }
        // For L2P: the weights without moments
        const Real* none = nullptr;
        basis.cubeWeights(xi, none, cube.data());
        flatRowWeights(basis, k, xi, none, factored.data());
        for (int a = 0; a < points; ++a) rowsFull(r, a) = cube[static_cast<size_t>(a)];
        for (int e = 0; e < q; ++e) rowsFlat(r, e) = factored[static_cast<size_t>(e)];
      }
      Matrix expanded(points, kCols);
      expandFlat<Real>(basis, k, xik, moments, sums, expanded);
      const double scale = static_cast<double>(full.cwiseAbs().maxCoeff());
      EXPECT_LT(static_cast<double>((expanded - full).cwiseAbs().maxCoeff()), bound * scale);
      // L2P
      Matrix local(points, kCols), contracted(q, kCols);
      for (Index i = 0; i < local.size(); ++i) local.data()[i] = static_cast<Real>(unit(rng));
      contractFlat<Real>(basis, k, xik, local, contracted);
      const Matrix viaFull = rowsFull * local, viaFlat = rowsFlat * contracted;
      EXPECT_LT(static_cast<double>((viaFlat - viaFull).cwiseAbs().maxCoeff()),
                bound * static_cast<double>(viaFull.cwiseAbs().maxCoeff()));
    }
  }
}

TEST(FlatLeaves, FactoredWeightsGiveTheCubesSums) {
  checkFactoredWeights<double>(1e-13);
  checkFactoredWeights<float>(2e-6);
}

TEST(FlatLeaves, MlfmmGivesTheFullWeightsSums) {
  // B at N = 3000 (most leaves flat), every facing separated pair through
  // the far field (tensorCost near 0), point sources and source moments,
  // against the same options with flatLeaves off. Double: the same sums in
  // another order and B's centres' 1e-13 rounding, bound 1e-12 of max |y|;
  // float: both float's rounding, 3e-6 as test_planar_nodes. The metrics
  // count the flat leaves.
  const Patches& p = testing::cachedScene("b.json", 3000).patches;
  const RgbField x = testing::testField(p.size());
  for (bool moments : {false, true}) {
    for (Precision precision : {Precision::Double, Precision::Float}) {
      SCOPED_TRACE(::testing::Message() << "moments " << moments << " float " << (precision == Precision::Float));
      MlfmmOptions o;
      o.leafSize = 16;
      o.tensorCost = 1e-9;
      o.mixedTolerance = 0.0;
      o.sourceMoments = moments;
      MlfmmOptions off = o;
      off.flatLeaves = false;
      auto flatOp = makeMlfmm(p, o, precision);
      const RgbField y = testing::applyOnce(*flatOp, x);
      const RgbField reference = testing::applyOnce(*makeMlfmm(p, off, precision), x);
      EXPECT_GT(flatOp->parameters()["flat_leaves"]["leaves"].get<Index>(), 0);
      const double err = (y - reference).cwiseAbs().maxCoeff() / reference.cwiseAbs().maxCoeff();
      EXPECT_LT(err, precision == Precision::Double ? 1e-12 : 3e-6);
    }
  }
}

}  // namespace
}  // namespace radfmm
