#include "solver/bicgstab.hpp"

#include <fmt/format.h>

#include <Eigen/IterativeLinearSolvers>
#include <algorithm>
#include <cmath>

#include "core/error.hpp"
#include "core/timer.hpp"
#include "solver/divergence_hint.hpp"

namespace radfmm {
namespace {

// Below spectral radius 1, R = sum_k (D F)^k E >= E >= 0. Above it the
// linear system still has a solution, which BiCGSTAB finds, but it is not
// radiosity: with v > 0 the left Perron vector of D F (radius q > 1),
// v.(I - D F) R = v.E gives (1 - q) v.R = v.E > 0, so v.R < 0: R is
// negative on a weight comparable with its size. A result with an entry
// below -this times the largest |R| is refused; smaller negative entries
// can come from an approximate F (the box methods' fits).
constexpr double kNegativeFraction = 1e-2;

// The applies of one run, with the budget that enforces the cap. Eigen
// resets its iteration count at its first restart (a residual nearly
// orthogonal to the shadow residual), so the cap is kept here, on applies.
struct ApplyLog {
  std::vector<ApplyRecord> records;
  std::size_t budget = 0;  // applies allowed in the current solve
  std::size_t solveStart = 0;
  int maxIterations = 0;
  const ApplyCallback* onApply = nullptr;
};

// y = (I - D F) x as Eigen's iterative solvers see it: a square operator of
// size 3N (Stacked: the channels one after the other, which is how a
// column-major #N by 3 RgbField lies in memory) or N (one channel).
class RadiosityOperator;

}  // namespace
}  // namespace radfmm

namespace Eigen::internal {
// Eigen's matrix-free protocol: the operator borrows a sparse matrix's traits.
template <>
struct traits<radfmm::RadiosityOperator> : public traits<SparseMatrix<double>> {};
}  // namespace Eigen::internal

namespace radfmm {
namespace {

class RadiosityOperator : public Eigen::EigenBase<RadiosityOperator> {
 public:
  using Scalar = double;
  using RealScalar = double;
  using StorageIndex = int;
  enum {
    ColsAtCompileTime = Eigen::Dynamic,
    MaxColsAtCompileTime = Eigen::Dynamic,
    IsRowMajor = false
  };

  // channel < 0: all three channels stacked; otherwise that channel alone.
  RadiosityOperator(GatherOperator& gather, const RgbField& rho, int channel, ApplyLog& log)
      : gather_(&gather), rho_(&rho), channel_(channel), log_(&log) {}

  Index rows() const { return channel_ < 0 ? 3 * rho_->rows() : rho_->rows(); }
  Index cols() const { return rows(); }

  template <typename Rhs>
  Eigen::Product<RadiosityOperator, Rhs, Eigen::AliasFreeProduct> operator*(
      const Eigen::MatrixBase<Rhs>& x) const {
    return Eigen::Product<RadiosityOperator, Rhs, Eigen::AliasFreeProduct>(*this, x.derived());
  }

  // dst += alpha * (x - D F x)
  void addProduct(Eigen::Ref<Eigen::VectorXd> dst, const Eigen::VectorXd& x, double alpha) const {
    // Health and cap checks before paying for the apply
    ApplyLog& log = *log_;
    const std::size_t done = log.records.size() - log.solveStart;
    if (!x.allFinite()) {
      throw SolveError(fmt::format(
          "BiCGSTAB broke down at apply {}: the iterate became non-finite (a zero denominator "
          "r0.v in the recurrence, or a non-finite product F x)",
          done + 1));
    }
    if (done >= log.budget) {
      throw SolveError(fmt::format(
          "no convergence: BiCGSTAB used its budget of {} applies (the cap of {} iterations, "
          "two applies each, restarts included) above --tol; raise --max-iterations",
          log.budget, log.maxIterations));
    }

    // One apply of F to all three channels
    const Index n = rho_->rows();
    if (channel_ < 0) {
      in_ = Eigen::Map<const RgbField>(x.data(), n, 3);
    } else {
      in_.setZero(n, 3);
      in_.col(channel_) = x;
    }
    Timer timer;
    gather_->apply(in_, out_);
    ApplyRecord record{timer.seconds(), gather_->lastApplyStages()};

    if (channel_ < 0) {
      const RgbField reflected = rho_->cwiseProduct(out_);
      dst += alpha * (x - Eigen::Map<const Eigen::VectorXd>(reflected.data(), 3 * n));
    } else {
      dst += alpha * (x - rho_->col(channel_).cwiseProduct(out_.col(channel_)));
    }
    log.records.push_back(std::move(record));
    if (*log.onApply) (*log.onApply)(static_cast<int>(log.records.size()), log.records.back());
  }

 private:
  GatherOperator* gather_;
  const RgbField* rho_;
  int channel_;
  ApplyLog* log_;
  mutable RgbField in_, out_;  // #N by 3 buffers, reused across applies
};

}  // namespace
}  // namespace radfmm

namespace Eigen::internal {
template <typename Rhs>
struct generic_product_impl<radfmm::RadiosityOperator, Rhs, SparseShape, DenseShape, GemvProduct>
    : generic_product_impl_base<radfmm::RadiosityOperator, Rhs,
                                generic_product_impl<radfmm::RadiosityOperator, Rhs>> {
  template <typename Dest>
  static void scaleAndAddTo(Dest& dst, const radfmm::RadiosityOperator& lhs, const Rhs& rhs,
                            const double& alpha) {
    lhs.addProduct(dst, rhs, alpha);
  }
};
}  // namespace Eigen::internal

namespace radfmm {

namespace {

struct OneSolve {
  Eigen::VectorXd x;
  int iterations = 0;
  double residual = 0.0;
};

// Eigen's BiCGSTAB on one system A x = b from x = b (for A = I - D F this is
// Jacobi's start R^(0) = E), stopping when Eigen's |r| / |b| <= eigenTolerance.
OneSolve solveOne(const RadiosityOperator& a, const Eigen::VectorXd& b, double eigenTolerance,
                  const BicgstabOptions& options, ApplyLog& log) {
  // b = 0: x = 0 exactly. (Eigen returns zero too, but after one apply and
  // with its iteration count left at the cap.)
  if (b.isZero(0.0)) return {Eigen::VectorXd::Zero(b.size()), 0, 0.0};

  log.solveStart = log.records.size();
  log.budget = 2 * static_cast<std::size_t>(options.maxIterations) + 1;
  Eigen::BiCGSTAB<RadiosityOperator, Eigen::IdentityPreconditioner> solver;
  solver.setTolerance(eigenTolerance);
  solver.setMaxIterations(options.maxIterations);
  solver.compute(a);
  OneSolve done;
  done.x = solver.solveWithGuess(b, b);
  done.iterations = static_cast<int>(solver.iterations());
  done.residual = solver.error();
  if (!done.x.allFinite() || !std::isfinite(done.residual)) {
    throw SolveError(fmt::format(
        "BiCGSTAB broke down after {} iterations: the iterate became non-finite (a zero "
        "denominator in the recurrence)",
        done.iterations));
  }
  if (solver.info() != Eigen::Success) {
    throw SolveError(fmt::format(
        "no convergence: BiCGSTAB residual {:.3e} after the cap of {} iterations is above --tol "
        "{:.3e} (raise --max-iterations)",
        done.residual, options.maxIterations, options.tolerance));
  }
  return done;
}

// The true residual of every channel, |E_c - (I - D_c F) R_c| / |E_c| (0
// where E_c = 0 and R_c = 0), from one more apply of F to all three channels,
// recorded like the solver's own.
Eigen::Vector3d trueResiduals(GatherOperator& gather, const Patches& patches, const RgbField& r,
                              ApplyLog& log) {
  RgbField fr;
  Timer timer;
  gather.apply(r, fr);
  log.records.push_back({timer.seconds(), gather.lastApplyStages()});
  if (*log.onApply) (*log.onApply)(static_cast<int>(log.records.size()), log.records.back());
  const RgbField residual = patches.emission - r + patches.rho.cwiseProduct(fr);
  Eigen::Vector3d rel;
  for (int c = 0; c < 3; ++c) {
    const double e = patches.emission.col(c).norm();
    const double res = residual.col(c).norm();
    rel(c) = e > 0.0 ? res / e : (res > 0.0 ? INFINITY : 0.0);
  }
  return rel;
}

}  // namespace

BicgstabResult solveBicgstab(GatherOperator& gather, const Patches& patches,
                             const BicgstabOptions& options, const ApplyCallback& onApply) {
  if (!(options.tolerance > 0.0)) throw InputError("BiCGSTAB needs --tol > 0");
  if (options.maxIterations < 1) throw InputError("--max-iterations must be positive");
  ApplyLog log;
  log.maxIterations = options.maxIterations;
  log.onApply = &onApply;
  const Index n = patches.size();
  BicgstabResult result;
  result.radiosity.resize(n, 3);

  if (options.channels == ChannelCoupling::Stacked) {
    // The 3N system: RgbField is column-major, so its data are the channels
    // in turn. Each channel's block is scaled by a power of two near 1 / |E_c|
    // (exact, and the operator is block diagonal, so this changes only b and
    // x), and Eigen's |r| / |b| is asked for tol min_c |b_c| / |b|: then
    // every channel's |r_c| / |E_c| = |r_c'| / |b_c| <= |r'| / min_c |b_c|
    // <= tol, however different their emissions.
    Eigen::Vector3i exponent = Eigen::Vector3i::Zero();
    for (int c = 0; c < 3; ++c) {
      const double e = patches.emission.col(c).norm();
      if (e > 0.0) std::frexp(e, &exponent(c));
    }
    RgbField scaled(n, 3);
    double smallest = INFINITY;
    for (int c = 0; c < 3; ++c) {
      scaled.col(c) =
          patches.emission.col(c).unaryExpr([&](double x) { return std::ldexp(x, -exponent(c)); });
      const double e = scaled.col(c).norm();
      if (e > 0.0) smallest = std::min(smallest, e);
    }
    const RadiosityOperator a(gather, patches.rho, -1, log);
    const Eigen::VectorXd b = Eigen::Map<const Eigen::VectorXd>(scaled.data(), 3 * n);
    const double shrink = b.norm() > 0.0 ? smallest / b.norm() : 1.0;
    const OneSolve s = solveOne(a, b, options.tolerance * shrink, options, log);
    result.radiosity = Eigen::Map<const RgbField>(s.x.data(), n, 3);
    for (int c = 0; c < 3; ++c) {
      result.radiosity.col(c) =
          result.radiosity.col(c).unaryExpr([&](double x) { return std::ldexp(x, exponent(c)); });
    }
    result.iterations = s.iterations;
    result.residual = s.residual / shrink;
  } else {
    for (int c = 0; c < 3; ++c) {
      const RadiosityOperator a(gather, patches.rho, c, log);
      const OneSolve s = solveOne(a, patches.emission.col(c), options.tolerance, options, log);
      result.radiosity.col(c) = s.x;
      result.iterations += s.iterations;
      result.residual = std::max(result.residual, s.residual);
    }
  }
  if (patches.emission.isZero(0.0)) {
    // R = 0 exactly, without an apply
    result.applies = std::move(log.records);
    result.converged = true;
    return result;
  }
  // A solution, but not radiosity: the spectral radius of D F exceeds 1
  const double largest = result.radiosity.cwiseAbs().maxCoeff();
  if (result.radiosity.minCoeff() < -kNegativeFraction * largest) {
    throw SolveError(fmt::format(
        "BiCGSTAB solved (I - D F) R = E, but R has negative entries (down to {:.3e}, largest "
        "|R| {:.3e}): {}.",
        result.radiosity.minCoeff(), largest, kSpectralRadiusAboveOneHint));
  }
  // Eigen stops on its recursively updated residual, which drifts from the
  // true one when the products are not those of one linear operator to
  // working accuracy: check the true residual with one more apply.
  const Eigen::Vector3d truth = trueResiduals(gather, patches, result.radiosity, log);
  Index worst = 0;
  result.trueResidual = truth.maxCoeff(&worst);
  if (!(result.trueResidual <= options.tolerance)) {
    static constexpr const char* kChannel[] = {"red", "green", "blue"};
    throw SolveError(fmt::format(
        "BiCGSTAB's recursive residual estimate {:.3e} met --tol {:.3e}, but the true residual "
        "|E - (I - D F) R| / |E| of the {} channel, from one more apply, is {:.3e}: the products "
        "F x are not those of one linear operator to that accuracy. With --precision float each "
        "apply is off by about 1e-7 relative, which leaves a residual of about that times "
        "|R| / |E|, large as the spectral radius of D F nears 1; use --precision double or a "
        "looser --tol",
        result.residual, options.tolerance, kChannel[worst], result.trueResidual));
  }
  result.applies = std::move(log.records);
  result.converged = true;
  return result;
}

std::string channelCouplingName(ChannelCoupling coupling) {
  return coupling == ChannelCoupling::Stacked ? "stacked" : "separate";
}

ChannelCoupling parseChannelCoupling(const std::string& name) {
  if (name == "stacked") return ChannelCoupling::Stacked;
  if (name == "separate") return ChannelCoupling::Separate;
  throw InputError(fmt::format("--bicgstab-channels: unknown '{}' (stacked or separate)", name));
}

}  // namespace radfmm
