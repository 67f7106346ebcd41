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
// A stall: the update size has not fallen below 0.99 of its best for this
// many steps. A contraction of spectral radius r gains 1% every
// ln(0.99) / ln(r) steps (10 at r = 0.999, 100 at 0.9999), so 200 steps
// without it mean the update sits on a floor: the rounding of the
// arithmetic, which no number of further iterations removes (issue 15,
// part 6: in float at N = 3,072 the update stalls near 6e-9).
constexpr int kStallWindow = 200;
constexpr double kStallGain = 0.99;

namespace {

std::string stallMessage(const GatherOperator& gather, double update, double best, int iteration,
                         double tolerance) {
  const nlohmann::json params = gather.parameters();
  const bool inFloat = params.value("precision", std::string()) == "float";
  const std::string head = fmt::format(
      "no convergence: the update size stalled at {:.3e} (best {:.3e}; no {:.0f}% decrease in "
      "the last {} iterations, at iteration {}), above --tol {:.3e}: ",
      update, best, 100 * (1 - kStallGain), kStallWindow, iteration, tolerance);
  if (inFloat) {
    return head + fmt::format(
                      "float rounding (epsilon 1.2e-7, summed over the pairs) is the floor here, "
                      "not the spectral radius; use --precision double, or a --tol above {:.1e}",
                      best * 2);
  }
  return head + fmt::format(
                    "the rounding of the arithmetic is the floor here, not the spectral radius; "
                    "give a --tol above {:.1e}",
                    best * 2);
}

}  // namespace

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
  double best = INFINITY;
  int sinceGain = 0;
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
    if (record.updateSize < kStallGain * best) {
      best = record.updateSize;
      sinceGain = 0;
    } else if (!fixed && ++sinceGain >= kStallWindow) {
      throw SolveError(stallMessage(gather, record.updateSize, best, k + 1, options.tolerance));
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
