#include "solver/bicgstab.hpp"

#include <fmt/format.h>

#include <Eigen/IterativeLinearSolvers>
#include <cmath>

#include "core/error.hpp"
#include "core/timer.hpp"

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
// Jacobi's start R^(0) = E).
OneSolve solveOne(const RadiosityOperator& a, const Eigen::VectorXd& b,
                  const BicgstabOptions& options, ApplyLog& log) {
  // b = 0: x = 0 exactly. (Eigen returns zero too, but after one apply and
  // with its iteration count left at the cap.)
  if (b.isZero(0.0)) return {Eigen::VectorXd::Zero(b.size()), 0, 0.0};

  log.solveStart = log.records.size();
  log.budget = 2 * static_cast<std::size_t>(options.maxIterations) + 1;
  Eigen::BiCGSTAB<RadiosityOperator, Eigen::IdentityPreconditioner> solver;
  solver.setTolerance(options.tolerance);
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
    // The 3N system: RgbField is column-major, so its data are the channels in turn
    const RadiosityOperator a(gather, patches.rho, -1, log);
    const Eigen::VectorXd b = Eigen::Map<const Eigen::VectorXd>(patches.emission.data(), 3 * n);
    const OneSolve s = solveOne(a, b, options, log);
    result.radiosity = Eigen::Map<const RgbField>(s.x.data(), n, 3);
    result.iterations = s.iterations;
    result.residual = s.residual;
  } else {
    for (int c = 0; c < 3; ++c) {
      const RadiosityOperator a(gather, patches.rho, c, log);
      const OneSolve s = solveOne(a, patches.emission.col(c), options, log);
      result.radiosity.col(c) = s.x;
      result.iterations += s.iterations;
      result.residual = std::max(result.residual, s.residual);
    }
  }
  // A solution, but not radiosity: the spectral radius of D F exceeds 1
  const double largest = result.radiosity.cwiseAbs().maxCoeff();
  if (result.radiosity.minCoeff() < -kNegativeFraction * largest) {
    throw SolveError(fmt::format(
        "BiCGSTAB solved (I - D F) R = E, but R has negative entries (down to {:.3e}, largest "
        "|R| {:.3e}): the spectral radius of D F exceeds 1, where the system has no physical "
        "solution. The point form factor overestimates close pairs across concave edges "
        "(method.md, section 1); inside a closed faceted sphere its row sums are about "
        "1 + 2.65 / N.",
        result.radiosity.minCoeff(), largest));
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
