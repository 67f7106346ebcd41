// A configuration's first and later rounds in the runner (config_rounds.hpp).

#include "experiments/config_rounds.hpp"

#include <omp.h>

#include <memory>

#include "analysis/errors.hpp"
#include "analysis/sampled_error.hpp"
#include "core/error.hpp"
#include "core/timer.hpp"
#include "methods/make_operator.hpp"

namespace radfmm {

namespace {

// Every round's start: the configuration's threads and scene, the load
// before it, and its operator with the setup timed.
struct RoundStart {
  const Patches& patches;
  RoundTimes times;
  std::unique_ptr<GatherOperator> op;
};

RoundStart startRound(const RunConfig& c, ReferenceCache& cache) {
  omp_set_num_threads(c.threads > 0 ? c.threads : defaultThreads());
  RoundStart start{cache.scene(c.scene, c.n).patches, {}, nullptr};
  start.times.before = sampleLoad();
  start.times.load = {start.times.before};
  Timer setupTimer;
  start.op = makeOperator(c.method, start.patches);
  start.times.setup = setupTimer.seconds();
  return start;
}

}  // namespace

int defaultThreads() {
  static const int threads = omp_get_max_threads();
  return threads;
}

nlohmann::json runOne(const RunConfig& c, const ExperimentSpec& spec, int timedApplies,
                      ReferenceCache& cache) {
  // Setup, then the solves. The first apply of the first solve is the
  // warm-up (caches, page faults, thread start): never timed.
  RoundStart start = startRound(c, cache);
  const Patches& p = start.patches;
  RoundTimes& t = start.times;
  const auto& op = start.op;
  JacobiResult result;
  for (int rep = 0; rep < spec.repetitions; ++rep) {
    result = solveJacobi(*op, p, {.iterations = c.iterations});
    for (size_t k = rep == 0 ? 1 : 0; k < result.iterations.size(); ++k) {
      const auto& it = result.iterations[k];
      t.applies.push_back(it.applySeconds);
      for (const auto& s : it.stages) t.stages[s.name].push_back(s.seconds);
    }
    t.load.push_back(sampleLoad());
  }
  finishRound(*op, result.radiosity, timedApplies, t);

  // Errors: end to end against direct where affordable, else one apply on samples
  nlohmann::json error;
  if (c.n <= spec.directMaxN) {
    error = toJson(compareRadiosity(
        result.radiosity, cache.reference(c.scene, c.n, c.iterations, c.method.formFactor)));
    error["reference"] = "direct";
  } else {
    error = toJson(sampledApplyError(*op, p, result.radiosity, spec.sampleError,
                                     c.method.formFactor));
    error["reference"] = "sampled-apply";
  }
  // Converged: both solved to the tolerance, so that the error is the
  // method's and not the truncated iteration's
  nlohmann::json converged = nullptr;
  if (c.n <= spec.convergedMaxN) {
    try {
      const JacobiResult solved =
          solveJacobi(*op, p, {.tolerance = spec.convergedTol, .maxIterations = kConvergedCap});
      converged = toJson(compareRadiosity(
          solved.radiosity, cache.converged(c.scene, c.n, spec.convergedTol, c.method.formFactor)));
      converged["iterations"] = solved.iterations.size();
    } catch (const SolveError& e) {
      converged = {{"failed", e.what()}};  // the fixed-iteration results stand
    }
    converged["tolerance"] = spec.convergedTol;
  }
  nlohmann::json out = {{"n_reached", p.size()},
                        {"rounds", nlohmann::json::array({toJson(t)})},
                        {"error", error},
                        {"converged_error", converged},
                        {"parameters", op->parameters()},
                        {"setup_bytes", op->setupBytes()}};
  combineTimings(out);
  return out;
}

RoundTimes timeRound(const RunConfig& c, int timedApplies, ReferenceCache& cache) {
  RoundStart start = startRound(c, cache);
  const Patches& p = start.patches;
  RgbField y = RgbField::Zero(p.size(), 3);
  start.op->apply(p.emission, y);  // the warm-up
  finishRound(*start.op, p.emission, timedApplies, start.times);
  return start.times;
}

}  // namespace radfmm
