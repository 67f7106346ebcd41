// Jacobi iteration, Eq. (6), over a dense test operator whose exact answer
// is known: fixed-step sums, convergence to (I - D F)^-1 E, and the errors
// it must raise.

#include <gtest/gtest.h>

#include <algorithm>
#include <random>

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

// y = F x with a relative perturbation of float's size (1e-7, fixed seed)
// that differs every apply, as a float pair loop's rounding does when its
// sums run in a varying order (threads); saying "float" in its parameters
// as the real operators do. (Plain rounding to float is deterministic and
// may land on an exact fixed point.)
class FloatRoundedOperator final : public GatherOperator {
 public:
  explicit FloatRoundedOperator(Eigen::MatrixXd f) : f_(std::move(f)) {}
  std::string name() const override { return "dense-float"; }
  void apply(const RgbField& x, RgbField& y) override {
    y = f_ * x;
    y.array() *= 1.0 + 1e-7 * RgbField::NullaryExpr(y.rows(), 3, [&] { return u_(rng_); }).array();
  }
  std::vector<StageTime> lastApplyStages() const override { return {{"dense", 0.0}}; }
  std::size_t setupBytes() const override { return 0; }
  nlohmann::json parameters() const override { return {{"precision", "float"}}; }

 private:
  Eigen::MatrixXd f_;
  std::mt19937_64 rng_{5};
  std::uniform_real_distribution<double> u_{-1.0, 1.0};
};

TEST(Jacobi, FloatFloorIsDetectedAndNamed) {
  // Spectral radius 0.5: the update halves per step down to float's floor
  // (about 1e-8 relative) within ~30 steps, then wanders there. A --tol of
  // 1e-12 is unreachable: the solver must say float rounding is the floor
  // and --precision double the cure, within the stall window (200 steps)
  // after the floor is reached, not after the 10,000-iteration cap.
  Patches p = uniformPatches(50, 0.5, 1.0);
  p.emission = (RgbField::Random(50, 3).array() + 1.5).matrix();  // not uniform: no exact fixed point
  FloatRoundedOperator op(stochastic(50, 1.0));
  std::vector<double> updates;
  try {
    solveJacobi(op, p, {.tolerance = 1e-12},
                [&](int, const IterationRecord& r) { updates.push_back(r.updateSize); });
    FAIL() << "no SolveError";
  } catch (const SolveError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("float rounding"), std::string::npos) << what;
    EXPECT_NE(what.find("--precision double"), std::string::npos) << what;
    EXPECT_EQ(what.find("spectral radius of D F"), std::string::npos) << what;
  }
  EXPECT_LT(updates.size(), 400u);
  // The floor is float's: the best update lies between 1e-10 and 1e-6.
  const double best = *std::min_element(updates.begin(), updates.end());
  EXPECT_GT(best, 1e-10);
  EXPECT_LT(best, 1e-6);
  // In double the same system reaches 1e-12 (the floor is float's, not the system's)
  DenseOperator exact(stochastic(50, 1.0));
  EXPECT_TRUE(solveJacobi(exact, p, {.tolerance = 1e-12}).converged);
}

TEST(Jacobi, SlowContractionIsNotAStall) {
  // Spectral radius 0.998: the update gains 1% every 5 steps, far inside
  // the stall window; it must converge to 1e-6 (measured 3,797 steps).
  const Patches p = uniformPatches(20, 0.998, 1.0);
  DenseOperator op(stochastic(20, 1.0));
  const JacobiResult r = solveJacobi(op, p, {.tolerance = 1e-6});
  EXPECT_TRUE(r.converged);
  EXPECT_GT(r.iterations.size(), 3000u);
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
