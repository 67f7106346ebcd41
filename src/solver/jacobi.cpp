#include "solver/jacobi.hpp"

#include <fmt/format.h>

#include <cmath>

#include "core/error.hpp"
#include "core/timer.hpp"
#include "solver/divergence_hint.hpp"

namespace radfmm {

// Growth of the absolute update |R^(k+1) - R^(k)| over this many consecutive
// steps means the iteration is not contracting: with spectral radius below 1
// the update shrinks by about that radius per step once the transient has
// passed, and above 1 it grows by it. (The relative update size tends to a
// constant 1 - 1/radius when diverging, so it cannot show growth.)
constexpr int kDivergenceWindow = 8;

JacobiResult solveJacobi(GatherOperator& gather, const Patches& patches,
                         const JacobiOptions& options, const IterationCallback& onIteration) {
  const bool fixed = options.iterations > 0;
  if (!fixed && !(options.tolerance > 0.0)) {
    throw InputError("give --iterations (> 0) or --tol (> 0)");
  }
  const int steps = fixed ? options.iterations : options.maxIterations;

  JacobiResult result;
  result.radiosity = patches.emission;
  RgbField gathered;
  int growing = 0;
  double previousChange = INFINITY;
  for (int k = 0; k < steps; ++k) {
    // One Jacobi step, Eq. (6)
    Timer timer;
    gather.apply(result.radiosity, gathered);
    IterationRecord record;
    record.applySeconds = timer.seconds();
    record.stages = gather.lastApplyStages();
    RgbField next = patches.emission + patches.rho.cwiseProduct(gathered);

    // Update size and health checks
    const double nextNorm = next.norm();
    const double change = (next - result.radiosity).norm();
    record.updateSize = nextNorm > 0.0 ? change / nextNorm : 0.0;
    if (!next.allFinite()) {
      throw SolveError(fmt::format(
          "iteration {}: radiosity became non-finite (NaN or Inf); the operator or input is "
          "broken",
          k + 1));
    }
    const double growth = change / previousChange;
    growing = growth > 1.0 ? growing + 1 : 0;
    previousChange = change;
    result.radiosity = std::move(next);
    result.iterations.push_back(record);
    if (onIteration) onIteration(k + 1, record);

    if (growing >= kDivergenceWindow) {
      throw SolveError(fmt::format(
          "Jacobi diverges: the update |R(k+1) - R(k)| grew for {} consecutive iterations (to "
          "{:.3e} at iteration {}; the last step's factor {:.4f} estimates the spectral "
          "radius): {}.",
          growing, change, k + 1, growth, kSpectralRadiusAboveOneHint));
    }
    if (!fixed && record.updateSize <= options.tolerance) {
      result.converged = true;
      return result;
    }
  }
  if (!fixed) {
    throw SolveError(fmt::format(
        "no convergence: update size {:.3e} after the cap of {} iterations is above --tol {:.3e} "
        "(raise --max-iterations, or the spectral radius of D F is near 1)",
        result.iterations.back().updateSize, steps, options.tolerance));
  }
  return result;
}

}  // namespace radfmm
