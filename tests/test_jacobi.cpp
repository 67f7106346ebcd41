// Jacobi iteration, Eq. (6), over a dense test operator whose exact answer
// is known: fixed-step sums, convergence to (I - D F)^-1 E, and the errors
// it must raise.

#include <gtest/gtest.h>

#include "core/error.hpp"
#include "scene/random_patches.hpp"
#include "solver/jacobi.hpp"
#include "test_dense_operator.hpp"

namespace radfmm {
namespace {

Patches uniformPatches(Index n, double rho, double e) {
  Patches p = randomPatches(n, 11);
  p.rho.setConstant(rho);
  p.emission.setConstant(e);
  return p;
}

TEST(Jacobi, FixedStepsGiveTheGeometricSeries) {
  // Row sums 1 and uniform E, rho: R after k steps is E (1 + rho + ... + rho^k).
  const Patches p = uniformPatches(30, 0.6, 2.0);
  DenseOperator op(stochastic(30, 1.0));
  for (int k : {1, 3, 7}) {
    const JacobiResult r = solveJacobi(op, p, {.iterations = k});
    double series = 0.0;
    for (int m = 0; m <= k; ++m) series += std::pow(0.6, m);
    ASSERT_EQ(r.iterations.size(), static_cast<size_t>(k));
    // Exact up to the rounding of k dense products.
    EXPECT_NEAR((r.radiosity.array() - 2.0 * series).abs().maxCoeff(), 0.0, 1e-13);
  }
}

TEST(Jacobi, ToleranceModeConvergesToTheLinearSolve) {
  const Index n = 40;
  Patches p = randomPatches(n, 12);
  p.emission = (RgbField::Random(n, 3).array() + 1.0).matrix();
  p.rho = ((RgbField::Random(n, 3).array() + 1.0) * 0.45).matrix();
  const Eigen::MatrixXd f = stochastic(n, 1.0);
  DenseOperator op(f);
  const double tol = 1e-10;
  const JacobiResult r = solveJacobi(op, p, {.tolerance = tol});
  ASSERT_TRUE(r.converged);
  EXPECT_LE(r.iterations.back().updateSize, tol);
  for (int c = 0; c < 3; ++c) {
    const Eigen::MatrixXd a =
        Eigen::MatrixXd::Identity(n, n) - p.rho.col(c).asDiagonal() * f;
    const Eigen::VectorXd exact = a.partialPivLu().solve(p.emission.col(c));
    // Spectral radius <= 0.9: the remaining error is below tol * rho / (1 - rho)
    // relative, i.e. 1e-9 with margin.
    EXPECT_LT((r.radiosity.col(c) - exact).norm() / exact.norm(), 1e-8) << "channel " << c;
  }
}

TEST(Jacobi, DivergenceIsDetectedAndExplained) {
  // Row sums 1.5 with rho 0.9: spectral radius of D F is 1.35.
  const Patches p = uniformPatches(20, 0.9, 1.0);
  DenseOperator op(stochastic(20, 1.5));
  try {
    solveJacobi(op, p, {.tolerance = 1e-8});
    FAIL() << "no SolveError";
  } catch (const SolveError& e) {
    EXPECT_NE(std::string(e.what()).find("diverges"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("1.35"), std::string::npos) << e.what();
  }
}

TEST(Jacobi, CapIsAClearError) {
  const Patches p = uniformPatches(20, 0.99, 1.0);
  DenseOperator op(stochastic(20, 1.0));
  EXPECT_THROW(solveJacobi(op, p, {.tolerance = 1e-12, .maxIterations = 10}), SolveError);
}

TEST(Jacobi, NeedsIterationsOrTolerance) {
  const Patches p = uniformPatches(5, 0.5, 1.0);
  DenseOperator op(stochastic(5, 1.0));
  EXPECT_THROW(solveJacobi(op, p, {}), InputError);
}

TEST(Jacobi, ZeroEmissionGivesExactlyZero) {
  const Patches p = uniformPatches(10, 0.5, 0.0);
  DenseOperator op(stochastic(10, 1.0));
  const JacobiResult r = solveJacobi(op, p, {.tolerance = 1e-6});
  EXPECT_TRUE(r.converged);
  EXPECT_EQ(r.radiosity.cwiseAbs().maxCoeff(), 0.0);
}

}  // namespace
}  // namespace radfmm
