// The fit of Eq. (9): the form-factor matrix between two triangle sets is
// the pair kernel, and the regularised pseudo-inverse is the (minimum-norm)
// least-squares solution, with its rank and condition number right.

#include <gtest/gtest.h>

#include <Eigen/QR>
#include <limits>
#include <random>

#include "kernel/form_factor.hpp"
#include "surfaces/fit.hpp"
#include "surfaces/icosahedral_surface.hpp"
#include "test_expansions_setup.hpp"

namespace radfmm {
namespace {

Eigen::MatrixXd gaussianMatrix(Index rows, Index cols, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> gauss(0.0, 1.0);
  Eigen::MatrixXd m(rows, cols);
  for (Index j = 0; j < cols; ++j) {
    for (Index i = 0; i < rows; ++i) m(i, j) = gauss(rng);
  }
  return m;
}

// Entry by entry the one kernel: the same function on the same doubles, so
// equal to 4 ulps (EXPECT_DOUBLE_EQ), allowing only for different
// instruction selection where it is inlined.
TEST(FitFormFactorMatrix, EntriesArePointFormFactors) {
  const BoxPatches box = expansion_test::cornerAndBall(Vec3::Zero(), 1.0, 3);
  const Surface checks = icosahedralSurface(Vec3(0.1, 0.0, 0.0), 5.2, 1, true);
  const Eigen::MatrixXd f = formFactorMatrix(checks, box.patches);
  ASSERT_EQ(f.rows(), checks.size());
  ASSERT_EQ(f.cols(), box.patches.size());
  Index zeros = 0;
  for (Index i = 0; i < checks.size(); ++i) {
    const Vec3 ci = checks.centre.row(i).transpose(), ni = checks.normal.row(i).transpose();
    for (Index j = 0; j < box.patches.size(); ++j) {
      const Vec3 cj = box.patches.centre.row(j).transpose();
      const Vec3 nj = box.patches.normal.row(j).transpose();
      const double expected =
          pointFormFactor(ci.data(), ni.data(), cj.data(), nj.data(), box.patches.area(j));
      EXPECT_DOUBLE_EQ(f(i, j), expected) << i << ", " << j;
      zeros += expected == 0.0;
    }
  }
  // The clamps bite (walls face away from part of the sphere: 50% of the
  // pairs), and many pairs see each other
  EXPECT_GT(zeros, f.size() / 4);
  EXPECT_LT(zeros, 3 * f.size() / 4);
  EXPECT_EQ(formFactorMatrix(Surface{Vec3Field(0, 3), Vec3Field(0, 3), {}, {}}, box.patches).rows(),
            0);
}

// A well-conditioned tall system: x = pinv(A) b is the least-squares
// solution. 1e-10 relative: cond(A) is about 3 for a 60 x 20 Gaussian
// matrix, so both solutions agree to a few hundred eps.
TEST(FitPseudoInverse, EqualsLeastSquaresOnAWellConditionedTallMatrix) {
  const Eigen::MatrixXd a = gaussianMatrix(60, 20, 1);
  const Eigen::VectorXd b = gaussianMatrix(60, 1, 2);
  FitStats stats;
  const Eigen::MatrixXd pinv = regularisedPseudoInverse(a, kDefaultFitCutoff, stats);
  ASSERT_EQ(pinv.rows(), 20);
  ASSERT_EQ(pinv.cols(), 60);
  const Eigen::VectorXd x = pinv * b;
  const Eigen::VectorXd reference = a.colPivHouseholderQr().solve(b);
  EXPECT_LT((x - reference).norm(), 1e-10 * reference.norm());
  EXPECT_EQ(stats.rank, 20);
  EXPECT_EQ(stats.rows, 60);
  EXPECT_EQ(stats.cols, 20);
  EXPECT_GT(stats.conditionNumber, 1.0);
  EXPECT_LT(stats.conditionNumber, 10.0);
}

// Rank 5 of 12 columns: the cutoff drops the 7 rounding-level singular
// values and x is the minimum-norm least-squares solution (the complete
// orthogonal decomposition's). 1e-10 relative: the kept part has condition
// about 10, the dropped values are 1e-15 of sigma_max.
TEST(FitPseudoInverse, RankDeficientGivesTheMinimumNormSolution) {
  const Eigen::MatrixXd a = gaussianMatrix(40, 5, 3) * gaussianMatrix(5, 12, 4);
  const Eigen::VectorXd b = gaussianMatrix(40, 1, 5);
  FitStats stats;
  const Eigen::VectorXd x = regularisedPseudoInverse(a, kDefaultFitCutoff, stats) * b;
  EXPECT_EQ(stats.rank, 5);
  EXPECT_GT(stats.conditionNumber, 1e12) << "the discarded values are rounding noise";
  const Eigen::VectorXd reference = a.completeOrthogonalDecomposition().solve(b);
  EXPECT_LT((x - reference).norm(), 1e-10 * reference.norm());
  // Minimum norm: adding any null-space vector makes x longer
  const Eigen::MatrixXd nullSpace = a.fullPivLu().kernel();
  ASSERT_EQ(nullSpace.cols(), 7);
  EXPECT_LT((nullSpace.transpose() * x).norm(), 1e-10 * x.norm()) << "x is in the row space";
}

// Singular values of a diagonal matrix are its entries: the condition
// number, sigma_max and the rank at each cutoff are exact (to rounding:
// 1e-14 relative, a few ulps).
TEST(FitPseudoInverse, ConditionNumberAndRankOfADiagonalMatrix) {
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(6, 4);
  a.diagonal() << 2.0, 10.0, 1e-3, 0.5;
  FitStats stats;
  Eigen::MatrixXd pinv = regularisedPseudoInverse(a, 0.0, stats);
  EXPECT_NEAR(stats.conditionNumber, 1e4, 1e-14 * 1e4);
  EXPECT_DOUBLE_EQ(stats.sigmaMax, 10.0);
  EXPECT_EQ(stats.rank, 4);
  EXPECT_NEAR(pinv(2, 2), 1e3, 1e-14 * 1e3);

  // Cutoff 1e-3 of sigma_max = 1e-2 drops 1e-3 only; the condition number
  // still reports all singular values
  pinv = regularisedPseudoInverse(a, 1e-3, stats);
  EXPECT_EQ(stats.rank, 3);
  EXPECT_NEAR(stats.conditionNumber, 1e4, 1e-14 * 1e4);
  EXPECT_EQ(pinv(2, 2), 0.0);
  EXPECT_NEAR(pinv(0, 0), 0.5, 1e-14);
  EXPECT_NEAR(pinv(1, 1), 0.1, 1e-14);
  EXPECT_NEAR(pinv(3, 3), 2.0, 1e-14);
}

TEST(FitPseudoInverse, ZeroAndSingularMatrices) {
  FitStats stats;
  const Eigen::MatrixXd zero = Eigen::MatrixXd::Zero(5, 3);
  const Eigen::MatrixXd pinv = regularisedPseudoInverse(zero, kDefaultFitCutoff, stats);
  EXPECT_EQ(pinv.rows(), 3);
  EXPECT_EQ(pinv.cols(), 5);
  EXPECT_TRUE(pinv.isZero(0.0));
  EXPECT_EQ(stats.rank, 0);
  EXPECT_EQ(stats.conditionNumber, std::numeric_limits<double>::infinity());

  Eigen::MatrixXd singular = Eigen::MatrixXd::Zero(4, 3);
  singular.diagonal() << 1.0, 2.0, 0.0;  // an exact zero singular value
  regularisedPseudoInverse(singular, 0.0, stats);
  EXPECT_EQ(stats.rank, 2) << "cutoff 0 still drops exact zeros";
  EXPECT_EQ(stats.conditionNumber, std::numeric_limits<double>::infinity());

  const Eigen::MatrixXd empty(0, 4);
  EXPECT_EQ(regularisedPseudoInverse(empty, kDefaultFitCutoff, stats).rows(), 4);
  EXPECT_EQ(stats.rank, 0);
  EXPECT_THROW(regularisedPseudoInverse(zero, -1.0, stats), std::invalid_argument);
}

// The cutoff is relative: scaling A by 1e8 or 1e-8 scales the
// pseudo-inverse by the inverse and keeps the rank (1e-12 relative:
// rounding in an SVD of condition ~1e2).
TEST(FitPseudoInverse, ScaleInvariant) {
  const Eigen::MatrixXd a = gaussianMatrix(30, 10, 6);
  FitStats base, scaled;
  const Eigen::MatrixXd pinv = regularisedPseudoInverse(a, kDefaultFitCutoff, base);
  for (double scale : {1e-8, 1e8}) {
    const Eigen::MatrixXd p = regularisedPseudoInverse(scale * a, kDefaultFitCutoff, scaled);
    EXPECT_LT((scale * p - pinv).norm(), 1e-12 * pinv.norm()) << scale;
    EXPECT_EQ(scaled.rank, base.rank);
    EXPECT_NEAR(scaled.conditionNumber, base.conditionNumber, 1e-12 * base.conditionNumber);
  }
}

}  // namespace
}  // namespace radfmm
