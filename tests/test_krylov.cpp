// BiCGSTAB on the gather operator (solver/bicgstab.hpp) against exact dense
// solves and against Jacobi; the extremes of issue 7 for both solvers
// (rho = 0, zero emission, rho = 0.999 in a closed sphere); the errors it
// must raise; and `radfmm solve --solver` end to end.

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <omp.h>
#include <sys/wait.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <nlohmann/json.hpp>

#include "core/error.hpp"
#include "methods/direct.hpp"
#include "scene/generate.hpp"
#include "scene/random_patches.hpp"
#include "scene/scene_file.hpp"
#include "solver/bicgstab.hpp"
#include "solver/jacobi.hpp"
#include "test_dense_operator.hpp"
#include "temp_dir.hpp"

namespace radfmm {
namespace {

// n patches with rho and E uniform random in [0, rhoMax) and [0, 2) per
// channel (fixed seed): a coloured scene.
Patches colouredPatches(Index n, double rhoMax) {
  Patches p = randomPatches(n, 12);
  std::srand(5);
  p.emission = (RgbField::Random(n, 3).array() + 1.0).matrix();
  p.rho = ((RgbField::Random(n, 3).array() + 1.0) * 0.5 * rhoMax).matrix();
  return p;
}

// (I - D_c F)^-1 E_c per channel by dense LU: the exact answer.
RgbField exactSolve(const Eigen::MatrixXd& f, const Patches& p) {
  RgbField r(p.size(), 3);
  for (int c = 0; c < 3; ++c) {
    const Eigen::MatrixXd a =
        Eigen::MatrixXd::Identity(p.size(), p.size()) - p.rho.col(c).asDiagonal() * f;
    r.col(c) = a.partialPivLu().solve(p.emission.col(c));
  }
  return r;
}

// A coloured scene on a closed-scene F, with its exact answer.
struct DenseProblem {
  DenseProblem(Index n, double rhoMax)
      : patches(colouredPatches(n, rhoMax)),
        f(stochastic(n, 1.0)),
        op(f),
        exact(exactSolve(f, patches)) {}
  Patches patches;
  Eigen::MatrixXd f;
  DenseOperator op;
  RgbField exact;
};

double relativeError(const RgbField& r, const RgbField& exact) {
  return (r - exact).norm() / exact.norm();
}

// The message of the SolveError that `solve` throws; "(no SolveError)" if
// it returns.
std::string solveError(const std::function<void()>& solve) {
  try {
    solve();
  } catch (const SolveError& e) {
    return e.what();
  }
  return "(no SolveError)";
}

// OpenMP limited to one thread while in scope.
class OneThread {
 public:
  OneThread() : saved_(omp_get_max_threads()) { omp_set_num_threads(1); }
  ~OneThread() { omp_set_num_threads(saved_); }
  OneThread(const OneThread&) = delete;
  OneThread& operator=(const OneThread&) = delete;

 private:
  int saved_;
};

// The furnace: a closed sphere facing in, uniform rho and E = 1, about n
// triangles. The point rule inside a sphere gives F_ij = A_j / (4 pi r^2)
// for every pair, so every row of F sums to just under 1 and D F's
// spectral radius is just under rho.
GeneratedScene closedSphere(Index n, double rho) {
  const std::string text = fmt::format(
      R"({{"format": "radfmm-scene", "version": 1, "shapes": [
           {{"type": "sphere", "center": [0,0,0], "radius": 1, "inward": true,
             "reflectance": [{0}, {0}, {0}], "emission": [1, 1, 1]}}]}})",
      rho);
  return generateScene(parseScene(text, "sphere", "."), n);
}

TEST(Bicgstab, ConvergesToTheLinearSolve) {
  // Coloured rho up to 0.9 and random E on a closed-scene F: the row sums of
  // D F are below 0.9, so in the max norm I - D F has condition number below
  // (1 + 0.9) / (1 - 0.9) = 19 and a relative residual of tol leaves a
  // relative error below 19 tol; asserted in the Frobenius norm the solver
  // uses (measured: 7e-12 for tol 1e-10, in 6 iterations).
  DenseProblem d(60, 0.9);
  const double tol = 1e-10;
  const BicgstabResult r = solveBicgstab(d.op, d.patches, {.tolerance = tol});
  ASSERT_TRUE(r.converged);
  EXPECT_LE(r.residual, tol);
  EXPECT_LT(relativeError(r.radiosity, d.exact), 19 * tol);
  // Two applies per iteration, one for the initial residual, restarts aside.
  EXPECT_GE(r.applies.size(), static_cast<size_t>(2 * r.iterations + 1));
}

TEST(Bicgstab, AgreesWithJacobisConvergedResult) {
  // Both at tol 1e-10 on the furnace with rho = 0.9, direct method in
  // double. Jacobi's error after an update of size u is at most
  // u q / (1 - q) = 9.5u for the spectral radius q = 0.905 of D F;
  // BiCGSTAB's after a relative residual of tol at most
  // cond(I - D F) tol <= (1 + q) / (1 - q) tol = 20 tol. So they agree to
  // 3e-9; asserted 1e-8.
  const OneThread oneThread;  // about 200 products of 500 patches
  const GeneratedScene scene = closedSphere(500, 0.9);
  auto op = makeDirectOperator(scene.patches, Precision::Double);
  const JacobiResult jacobi = solveJacobi(*op, scene.patches, {.tolerance = 1e-10});
  const BicgstabResult bicgstab = solveBicgstab(*op, scene.patches, {.tolerance = 1e-10});
  ASSERT_TRUE(jacobi.converged);
  EXPECT_LT(relativeError(bicgstab.radiosity, jacobi.radiosity), 1e-8);
  // The furnace's answer, R = E / (1 - rho s), about 10.5 for row sums s of
  // 1.005 at this N.
  EXPECT_GT(bicgstab.radiosity.minCoeff(), 10.4);
  EXPECT_LT(bicgstab.radiosity.maxCoeff(), 10.6);
}

TEST(Bicgstab, RhoZeroGivesTheEmissionExactly) {
  // R = E solves (I - 0 F) R = E; started from E the residual is exactly 0.
  Patches p = colouredPatches(40, 0.5);
  p.rho.setZero();
  DenseOperator op(stochastic(40, 1.0));
  const BicgstabResult r = solveBicgstab(op, p, {.tolerance = 1e-12});
  EXPECT_EQ(r.iterations, 0);
  EXPECT_TRUE((r.radiosity.array() == p.emission.array()).all());
}

TEST(Jacobi, RhoZeroOneStepIsExact) {
  // R^(1) = E + 0 (F E) = E to the bit, and the update size is exactly 0.
  Patches p = colouredPatches(40, 0.5);
  p.rho.setZero();
  DenseOperator op(stochastic(40, 1.0));
  const JacobiResult fixed = solveJacobi(op, p, {.iterations = 1});
  EXPECT_TRUE((fixed.radiosity.array() == p.emission.array()).all());
  const JacobiResult tol = solveJacobi(op, p, {.tolerance = 1e-12});
  ASSERT_TRUE(tol.converged);
  EXPECT_EQ(tol.iterations.size(), 1u);
  EXPECT_EQ(tol.iterations[0].updateSize, 0.0);
  EXPECT_TRUE((tol.radiosity.array() == p.emission.array()).all());
}

TEST(Bicgstab, ZeroEmissionGivesExactlyZero) {
  Patches p = colouredPatches(30, 0.9);
  p.emission.setZero();
  DenseOperator op(stochastic(30, 1.0));
  for (ChannelCoupling c : {ChannelCoupling::Stacked, ChannelCoupling::Separate}) {
    const BicgstabResult r = solveBicgstab(op, p, {.tolerance = 1e-6, .channels = c});
    EXPECT_TRUE(r.converged);
    EXPECT_EQ(r.iterations, 0);
    EXPECT_EQ(r.residual, 0.0);
    EXPECT_EQ(r.radiosity.cwiseAbs().maxCoeff(), 0.0);
  }
}

TEST(Jacobi, ZeroEmissionUpdateSizesAreZeroNotNaN) {
  // |R^(k+1)| = 0 every step: the update size 0 / 0 is defined as 0.
  Patches p = colouredPatches(30, 0.9);
  p.emission.setZero();
  DenseOperator op(stochastic(30, 1.0));
  const JacobiResult r = solveJacobi(op, p, {.iterations = 5});
  for (const IterationRecord& it : r.iterations) EXPECT_EQ(it.updateSize, 0.0);
  EXPECT_EQ(r.radiosity.cwiseAbs().maxCoeff(), 0.0);
}

TEST(Bicgstab, StackedChannelsTakeAThirdOfTheApplies) {
  // Eigen's solver takes one vector: solving the channels one by one pays a
  // whole apply of F (three channels wide) per product for one channel.
  // Stacked in one 3N system, the coloured channels share one Krylov space
  // whose spectrum is the union of theirs, which can cost iterations.
  // Measured: 6 iterations (13 applies) stacked against 13 over the three
  // channels alone (29 applies).
  DenseProblem d(80, 0.95);
  const double tol = 1e-10;
  const BicgstabResult stacked = solveBicgstab(d.op, d.patches, {.tolerance = tol});
  const BicgstabResult separate =
      solveBicgstab(d.op, d.patches, {.tolerance = tol, .channels = ChannelCoupling::Separate});
  // cond(I - D F) <= (1 + 0.95) / (1 - 0.95) = 39 in the max norm.
  EXPECT_LT(relativeError(stacked.radiosity, d.exact), 39 * tol);
  EXPECT_LT(relativeError(separate.radiosity, d.exact), 39 * tol);
  EXPECT_LT(2 * stacked.applies.size(), separate.applies.size())
      << "stacked " << stacked.applies.size() << " applies, separate " << separate.applies.size();
}

TEST(Bicgstab, TrueResidualIsCheckedAndReported) {
  // The true residual from one more apply, per channel, against a dense
  // recomputation; the check's apply is counted with the others.
  DenseProblem d(60, 0.9);
  const double tol = 1e-10;
  const BicgstabResult r = solveBicgstab(d.op, d.patches, {.tolerance = tol});
  double worst = 0.0;
  for (int c = 0; c < 3; ++c) {
    const Eigen::VectorXd res = d.patches.emission.col(c) - r.radiosity.col(c) +
                                d.patches.rho.col(c).cwiseProduct(d.f * r.radiosity.col(c));
    worst = std::max(worst, res.norm() / d.patches.emission.col(c).norm());
  }
  EXPECT_GT(r.trueResidual, 0.0);
  EXPECT_LE(r.trueResidual, tol);
  EXPECT_NEAR(r.trueResidual, worst, 1e-3 * worst);
  // Two per iteration, the initial residual's and the check's
  EXPECT_GE(r.applies.size(), static_cast<size_t>(2 * r.iterations + 2));
}

TEST(Bicgstab, StackedHoldsEveryChannelToTheTolerance) {
  // Emissions four orders apart across the channels: the stacked solve must
  // not meet --tol on the bright channel's residual alone.
  DenseProblem d(60, 0.9);
  d.patches.emission.col(1) *= 1e-4;
  d.patches.emission.col(2).setZero();
  const double tol = 1e-8;
  const BicgstabResult r = solveBicgstab(d.op, d.patches, {.tolerance = tol});
  for (int c = 0; c < 2; ++c) {
    const Eigen::VectorXd e = d.patches.emission.col(c);
    const Eigen::VectorXd res =
        e - r.radiosity.col(c) + d.patches.rho.col(c).cwiseProduct(d.f * r.radiosity.col(c));
    EXPECT_LE(res.norm() / e.norm(), tol) << "channel " << c;
  }
  EXPECT_EQ(r.radiosity.col(2).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_LE(r.trueResidual, tol);
}

// F x, but apply number `skewed` (1-based) returns (1 + 1e-4) F x: products
// that are not one linear operator's.
class SkewedOperator final : public GatherOperator {
 public:
  SkewedOperator(Eigen::MatrixXd f, int skewed) : f_(std::move(f)), skewed_(skewed) {}
  std::string name() const override { return "skewed"; }
  void apply(const RgbField& x, RgbField& y) override {
    y = f_ * x;
    if (++count_ == skewed_) y *= 1.0 + 1e-4;
  }
  std::vector<StageTime> lastApplyStages() const override { return {}; }
  std::size_t setupBytes() const override { return 0; }
  nlohmann::json parameters() const override { return nlohmann::json::object(); }
  int count() const { return count_; }

 private:
  Eigen::MatrixXd f_;
  int skewed_;
  int count_ = 0;
};

TEST(Bicgstab, TrueResidualAboveTheToleranceIsAClearError) {
  // The same products as a clean solve up to the last, the check's, which is
  // off by 1e-4 relative: Eigen's recursive estimate met the tolerance, the
  // true residual (about 1e-4 |D F R| / |E|) does not.
  DenseProblem d(60, 0.9);
  SkewedOperator clean(d.f, 0);
  solveBicgstab(clean, d.patches, {.tolerance = 1e-10});
  SkewedOperator skewed(d.f, clean.count());
  const std::string e = solveError([&] { solveBicgstab(skewed, d.patches, {.tolerance = 1e-10}); });
  EXPECT_NE(e.find("true residual"), std::string::npos) << e;
  EXPECT_NE(e.find("--precision double"), std::string::npos) << e;
}

// The row sums of F, #N.
Eigen::VectorXd rowSums(GatherOperator& op, const Patches& p) {
  const RgbField ones = RgbField::Ones(p.size(), 3);
  RgbField y;
  op.apply(ones, y);
  return y.col(0);
}

TEST(SlowConvergence, ClosedSphereAtSpectralRadius0999) {
  // The spectral radius q of D F set to about 0.999: reflectance 0.999 / s
  // for the mean row sum s = 1.0083 of F at N = 320 (measured below:
  // q = 0.99906). Jacobi's error shrinks by q per step: ln(1/tol) / (1 - q)
  // = 14,700 steps to cut it by tol = 1e-6. Its stopping measure, the update
  // over |R| with |R| = |E| / (1 - q), is met ln(1 / (1 - q)) / (1 - q)
  // = 7,400 steps earlier. BiCGSTAB: F is nearly rank one inside a sphere
  // (F_ij = A_j / (4 pi r^2) for every pair), so a handful of iterations.
  // One thread: 16,000 products of 320 patches are too small to share
  // (measured 0.7 s on one thread, 29 s on two on a loaded machine).
  const OneThread oneThread;
  GeneratedScene scene = closedSphere(320, 0.5);
  Patches& p = scene.patches;
  auto op = makeDirectOperator(p, Precision::Double);
  const Eigen::VectorXd s = rowSums(*op, p);
  const double rho = 0.999 / s.mean();
  p.rho.setConstant(rho);

  // Within a cap it cannot meet, Jacobi stops with a message naming the cap
  const std::string cap =
      solveError([&] { solveJacobi(*op, p, {.tolerance = 1e-6, .maxIterations = 1000}); });
  EXPECT_NE(cap.find("cap of 1000 iterations"), std::string::npos) << cap;
  // Within the default cap it converges (measured: 7,263 steps)
  const JacobiResult jacobi = solveJacobi(*op, p, {.tolerance = 1e-6});
  ASSERT_TRUE(jacobi.converged);
  EXPECT_GT(jacobi.iterations.size(), 6000u);
  EXPECT_LT(jacobi.iterations.size(), 8000u);

  const BicgstabResult bicgstab = solveBicgstab(*op, p, {.tolerance = 1e-6});
  ASSERT_TRUE(bicgstab.converged);
  // Measured: 2 iterations, 5 applies
  EXPECT_LT(bicgstab.applies.size() * 100, jacobi.iterations.size())
      << bicgstab.applies.size() << " applies against Jacobi's " << jacobi.iterations.size();
  // The furnace's answer: with row sums of D F in [a, b], R = (I - D F)^-1 E
  // lies in [1 / (1 - a), 1 / (1 - b)] (row sums 0.99825 to 0.999997 here;
  // R measured 1059.9 to 1061.8, so q = 0.99906). Jacobi stopped with a
  // relative error of about its tol / (1 - q) = 1.06e-3 (measured 1.06e-3
  // against BiCGSTAB, whose residual rule leaves about tol).
  EXPECT_GE(bicgstab.radiosity.minCoeff(), 1.0 / (1.0 - rho * s.minCoeff()) * (1 - 1e-3));
  EXPECT_LE(bicgstab.radiosity.maxCoeff(), 1.0 / (1.0 - rho * s.maxCoeff()) * (1 + 1e-3));
  EXPECT_LT(relativeError(jacobi.radiosity, bicgstab.radiosity), 2e-3);
}

TEST(SlowConvergence, ClosedSphereAboveSpectralRadiusOneIsRefusedByBoth) {
  // Reflectance 0.999 at N = 320: row sums 1.0083, spectral radius 1.0073.
  const GeneratedScene scene = closedSphere(320, 0.999);
  auto op = makeDirectOperator(scene.patches, Precision::Double);
  const std::string jacobi =
      solveError([&] { solveJacobi(*op, scene.patches, {.tolerance = 1e-6}); });
  EXPECT_NE(jacobi.find("diverges"), std::string::npos) << jacobi;
  EXPECT_NE(jacobi.find("1.007"), std::string::npos) << jacobi;
  // BiCGSTAB finds the linear system's solution, R = 1 / (1 - 1.0073) < 0
  const std::string bicgstab =
      solveError([&] { solveBicgstab(*op, scene.patches, {.tolerance = 1e-6}); });
  EXPECT_NE(bicgstab.find("negative"), std::string::npos) << bicgstab;
  // The solvers do not know the form-factor rule: the messages name both
  for (const std::string& m : {jacobi, bicgstab}) {
    EXPECT_NE(m.find("spectral radius of D F exceeds 1"), std::string::npos) << m;
    EXPECT_NE(m.find("--form-factor point"), std::string::npos) << m;
    EXPECT_NE(m.find("--polygon-threshold inf"), std::string::npos) << m;
  }
}

TEST(Bicgstab, CapIsAClearError) {
  const Patches p = colouredPatches(60, 0.99);
  DenseOperator op(stochastic(60, 1.0));
  const std::string e =
      solveError([&] { solveBicgstab(op, p, {.tolerance = 1e-14, .maxIterations = 2}); });
  EXPECT_NE(e.find("cap of 2 iterations"), std::string::npos) << e;
}

// F x = NaN: the next product's input is not finite.
class NanOperator final : public GatherOperator {
 public:
  std::string name() const override { return "nan"; }
  void apply(const RgbField& x, RgbField& y) override {
    y.setConstant(x.rows(), 3, std::numeric_limits<double>::quiet_NaN());
  }
  std::vector<StageTime> lastApplyStages() const override { return {}; }
  std::size_t setupBytes() const override { return 0; }
  nlohmann::json parameters() const override { return nlohmann::json::object(); }
};

TEST(Bicgstab, BreakdownIsAClearError) {
  const Patches p = colouredPatches(10, 0.5);
  NanOperator op;
  const std::string e = solveError([&] { solveBicgstab(op, p, {.tolerance = 1e-6}); });
  EXPECT_NE(e.find("broke down"), std::string::npos) << e;
}

TEST(Bicgstab, NeedsAPositiveToleranceAndCap) {
  const Patches p = colouredPatches(5, 0.5);
  DenseOperator op(stochastic(5, 1.0));
  EXPECT_THROW(solveBicgstab(op, p, {.tolerance = 0.0}), InputError);
  EXPECT_THROW(solveBicgstab(op, p, {.tolerance = 1e-6, .maxIterations = 0}), InputError);
  EXPECT_THROW(parseChannelCoupling("both"), InputError);
}

// `radfmm solve ARGS` in a fresh folder: the exit code and stderr.
struct CliRun {
  int exitCode;
  std::string err;
};

class SolveCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = testing::freshTestDir("radfmm_krylov");
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  CliRun solve(const std::string& args) const {
    const std::string cmd = fmt::format("{} solve -q --scene {}/scenes/b.json --n 300 {} 2> {}",
                                        RADFMM_BINARY, RADFMM_SOURCE_DIR, args, path("err"));
    const int status = std::system(cmd.c_str());
    std::ifstream in(path("err"));
    return {WIFEXITED(status) ? WEXITSTATUS(status) : -1,
            std::string(std::istreambuf_iterator<char>(in), {})};
  }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  nlohmann::json metrics(const std::string& name) const {
    std::ifstream in(path(name));
    return nlohmann::json::parse(in);
  }

  std::filesystem::path dir_;
};

TEST_F(SolveCli, MetricsSayWhichSolverRan) {
  for (const char* solver : {"jacobi", "bicgstab"}) {
    const std::string m = std::string(solver) + ".json";
    const CliRun r = solve(fmt::format("--solver {} --tol 1e-8 --out {} --metrics {}", solver,
                                       path("r.csv"), path(m)));
    ASSERT_EQ(r.exitCode, 0) << r.err;
    const nlohmann::json j = metrics(m);
    EXPECT_EQ(j["solver"], solver);
    EXPECT_TRUE(j["converged"].get<bool>());
    EXPECT_DOUBLE_EQ(j["tolerance"].get<double>(), 1e-8);
    EXPECT_EQ(j["applies"].get<std::size_t>(), j["apply_seconds"].size());
    EXPECT_GT(j["solve_seconds"].get<double>(), 0.0);
  }
  const nlohmann::json jacobi = metrics("jacobi.json"), bicgstab = metrics("bicgstab.json");
  EXPECT_EQ(jacobi["applies"], jacobi["iterations"]);
  EXPECT_EQ(bicgstab["channels"], "stacked");
  EXPECT_LE(bicgstab["residual"].get<double>(), 1e-8);
  EXPECT_GT(bicgstab["true_residual"].get<double>(), 0.0);
  EXPECT_LE(bicgstab["true_residual"].get<double>(), 1e-8);
  EXPECT_EQ(jacobi.count("true_residual"), 0u);
}

TEST_F(SolveCli, ContradictingSolverOptionsAreRefused) {
  const std::string out = " --out " + path("r.csv");
  for (const char* args :
       {"--solver gmres", "--solver bicgstab --iterations 3", "--bicgstab-channels separate",
        "--solver bicgstab --tol 0 --max-iterations 0",
        "--solver bicgstab --bicgstab-channels both"}) {
    const CliRun r = solve(args + out);
    EXPECT_EQ(r.exitCode, 2) << args << ": " << r.err;
    EXPECT_NE(r.err.find("--"), std::string::npos) << args << ": " << r.err;
    EXPECT_FALSE(std::filesystem::exists(path("r.csv"))) << args;
  }
}

TEST_F(SolveCli, CapIsAFailedSolveWithNoOutput) {
  const CliRun r = solve("--solver bicgstab --tol 1e-12 --max-iterations 1 --out " + path("r.csv"));
  EXPECT_EQ(r.exitCode, 3) << r.err;
  EXPECT_NE(r.err.find("cap of 1 iterations"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(path("r.csv")));
}

}  // namespace
}  // namespace radfmm
