#include "experiments/runner.hpp"

#include <fmt/format.h>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>

#include "analysis/sampled_error.hpp"
#include "core/atomic_file.hpp"
#include "core/build_info.hpp"
#include "core/error.hpp"
#include "core/timer.hpp"
#include "experiments/summary.hpp"
#include "experiments/timing_stats.hpp"
#include "io/provenance_json.hpp"
#include "methods/method_descriptor.hpp"
#include "scene/generate.hpp"
#include "scene/scene_file.hpp"
#include "solver/jacobi.hpp"

namespace radfmm {

namespace {

// Jacobi steps allowed to reach the converged tolerance: the scenes here
// need under 50 (experiments/converged.json); a cap keeps a diverging
// method from running for hours.
constexpr int kConvergedCap = 1000;

std::string clock(double seconds) {
  const long s = static_cast<long>(seconds + 0.5);
  return s >= 3600 ? fmt::format("{}:{:02}:{:02}", s / 3600, (s / 60) % 60, s % 60)
                   : fmt::format("{}:{:02}", s / 60, s % 60);
}

// Scenes and direct references, kept while the configurations that use them run.
class Cache {
 public:
  explicit Cache(std::filesystem::path scenes) : scenes_(std::move(scenes)) {}

  const GeneratedScene& scene(const std::string& name, long n) {
    const auto key = fmt::format("{}/{}", name, n);
    if (sceneKey_ != key) {
      scene_ = generateScene(loadScene(scenes_ / (name + ".json")), n);
      sceneKey_ = key;
      reference_.clear();
    }
    return scene_;
  }

  // The direct method in double with the same iterations and form factor: the reference.
  const RgbField& reference(const std::string& name, long n, int iterations,
                            const FormFactorOptions& formFactor) {
    return solvedByDirect(name, n, formFactor, fmt::format("it{}", iterations),
                          {.iterations = iterations});
  }

  // The direct method in double solved to `tolerance`: the converged reference.
  const RgbField& converged(const std::string& name, long n, double tolerance,
                            const FormFactorOptions& formFactor) {
    return solvedByDirect(name, n, formFactor, fmt::format("tol{}", tolerance),
                          {.tolerance = tolerance, .maxIterations = kConvergedCap});
  }

 private:
  // Direct in double on scene (name, n) with `formFactor`, solved by
  // `solve`, kept under `how` and the form factor's rule, threshold and tolerance.
  const RgbField& solvedByDirect(const std::string& name, long n,
                                 const FormFactorOptions& formFactor, const std::string& how,
                                 const JacobiOptions& solve) {
    const auto key = fmt::format("{}/{}/{}/{}", how, formFactorRuleName(formFactor.rule),
                                 formFactor.threshold, formFactor.nearTol);
    auto it = reference_.find(key);
    if (it == reference_.end()) {
      const GeneratedScene& s = scene(name, n);
      MethodOptions direct;
      direct.precision = Precision::Double;
      direct.formFactor = formFactor;
      auto op = makeOperator(direct, s.patches);
      it = reference_.emplace(key, solveJacobi(*op, s.patches, solve).radiosity).first;
    }
    return it->second;
  }

 private:
  std::filesystem::path scenes_;
  std::string sceneKey_;
  GeneratedScene scene_;
  std::map<std::string, RgbField> reference_;  // by iterations (or tolerance) and form factor
};

// Timed applies of `op` on x, appended to `applies` and `stages`, with a
// load sample after each (the worker threads are idle then).
void timeApplies(GatherOperator& op, const RgbField& x, int count, std::vector<double>& applies,
                 std::map<std::string, std::vector<double>>& stages,
                 std::vector<LoadSample>& load) {
  RgbField y = RgbField::Zero(x.rows(), 3);  // allocated and touched before the first timing
  for (int k = 0; k < count; ++k) {
    Timer timer;
    op.apply(x, y);
    applies.push_back(timer.seconds());
    for (const auto& s : op.lastApplyStages()) stages[s.name].push_back(s.seconds);
    load.push_back(sampleLoad());
  }
}

nlohmann::json runOne(const RunConfig& c, const ExperimentSpec& spec, int timedApplies,
                      Cache& cache) {
  const int threads = c.threads > 0 ? c.threads : omp_get_num_procs();
  omp_set_num_threads(threads);
  const GeneratedScene& scene = cache.scene(c.scene, c.n);
  const Patches& p = scene.patches;
  const LoadSample before = sampleLoad();
  std::vector<LoadSample> load = {before};

  // Setup, then the solves. The first apply of the first solve is the
  // warm-up (caches, page faults, thread start): never timed.
  Timer setupTimer;
  auto op = makeOperator(c.method, p);
  const double setup = setupTimer.seconds();
  std::vector<double> applies;
  std::map<std::string, std::vector<double>> stages;
  JacobiResult result;
  for (int rep = 0; rep < spec.repetitions; ++rep) {
    result = solveJacobi(*op, p, {.iterations = c.iterations});
    for (size_t k = rep == 0 ? 1 : 0; k < result.iterations.size(); ++k) {
      const auto& it = result.iterations[k];
      applies.push_back(it.applySeconds);
      for (const auto& s : it.stages) stages[s.name].push_back(s.seconds);
    }
    load.push_back(sampleLoad());
  }
  // Enough timed applies: more of the operator on the solution
  const int more = std::max(0, timedApplies - static_cast<int>(applies.size()));
  timeApplies(*op, result.radiosity, more, applies, stages, load);
  // Measured while other work held the cores: measured again once, then flagged
  bool remeasured = false;
  const int cores = omp_get_num_procs();
  if (loaded(load, cores)) {
    remeasured = true;
    applies.clear();
    stages.clear();
    load = {sampleLoad()};
    timeApplies(*op, result.radiosity, timedApplies, applies, stages, load);
  }
  const LoadSample after = sampleLoad();
  load.push_back(after);
  nlohmann::json stageMedians = nlohmann::json::object();
  for (const auto& [name, v] : stages) stageMedians[name] = quartiles(v).median;
  const Quartiles q = quartiles(applies);

  // Errors: end to end against direct where affordable, else one apply on samples
  nlohmann::json error;
  if (c.n <= spec.directMaxN) {
    error = toJson(compareRadiosity(result.radiosity, cache.reference(c.scene, c.n, c.iterations, c.method.formFactor)));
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
  return {{"n_reached", p.size()},
          {"setup_seconds", setup},
          {"apply_seconds", applies},
          {"apply_median_seconds", q.median},
          {"apply_q1_seconds", q.q1},
          {"apply_q3_seconds", q.q3},
          {"stages", stageMedians},
          {"load", {{"load1_before", before.load1},
                    {"load1_after", after.load1},
                    {"other_runnable", otherRunnable(load)},
                    {"cores", cores},
                    {"remeasured", remeasured},
                    {"loaded", loaded(load, cores)}}},
          {"error", error},
          {"converged_error", converged},
          {"parameters", op->parameters()},
          {"setup_bytes", op->setupBytes()}};
}

bool reusable(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) return false;
  try {
    const auto j = nlohmann::json::parse(in);
    const auto& prov = j.at("provenance");
    return j.at("status") == "ok" && prov.at("git_commit") == gitCommit() &&
           prov.at("git_dirty") == gitDirty();
  } catch (const std::exception&) {
    return false;  // unreadable: run again
  }
}

// The expected wall time of configuration c from the runs measured so far:
// the measured run of the same method nearest in log N, scaled by (N/N0)^b
// with the method's expected exponent (methods/method_descriptor.hpp); with
// no run of that method yet, the nearest run of any method.
// Returns 0 before any run.
double expectedSeconds(const RunConfig& c, const std::vector<std::pair<const RunConfig*, double>>& done) {
  const auto pick = [&](bool sameMethod) -> const std::pair<const RunConfig*, double>* {
    const std::pair<const RunConfig*, double>* best = nullptr;
    double bestDistance = INFINITY;
    for (const auto& d : done) {
      if (sameMethod && d.first->method.method != c.method.method) continue;
      const double distance = std::abs(std::log(static_cast<double>(c.n) / d.first->n));
      if (distance < bestDistance) {
        best = &d;
        bestDistance = distance;
      }
    }
    return best;
  };
  const auto* d = pick(true);
  if (d == nullptr) d = pick(false);
  if (d == nullptr) return 0.0;
  const double b = methodDescriptor(c.method.method).expectedExponent;
  return d->second * std::pow(static_cast<double>(c.n) / d->first->n, b);
}

}  // namespace

RunnerReport runExperiment(const ExperimentSpec& spec, const RunnerOptions& options) {
  namespace fs = std::filesystem;
  const std::vector<RunConfig>& configs = options.quick ? spec.quickConfigs : spec.configs;
  const fs::path dir = options.quick ? options.results / "quick" / spec.name
                                     : options.results / spec.name;
  const int timedApplies =
      options.quick ? std::min(spec.timedApplies, kTimedAppliesQuick) : spec.timedApplies;
  fs::create_directories(dir / "runs");
  Cache cache(options.scenes);
  RunnerReport report;
  Timer total;

  // Direct runs above direct_max_n are not run: the summary extrapolates
  // them. Runs stored for this commit are reused.
  std::vector<const RunConfig*> todo;
  std::vector<fs::path> files;
  for (const auto& c : configs) {
    if (methodDescriptor(c.method.method).reference && c.n > spec.directMaxN) continue;
    const fs::path file = dir / "runs" / (configKey(c) + ".json");
    if (!options.force && reusable(file)) {
      ++report.reused;
      continue;
    }
    todo.push_back(&c);
    files.push_back(file);
  }
  std::vector<std::pair<const RunConfig*, double>> done;  // measured wall times
  for (size_t k = 0; k < todo.size(); ++k) {
    const RunConfig& c = *todo[k];
    const fs::path& file = files[k];
    std::string eta;
    if (!done.empty()) {
      double left = 0.0;
      for (size_t j = k; j < todo.size(); ++j) left += expectedSeconds(*todo[j], done);
      eta = fmt::format(", about {} left", clock(left));
    }
    fmt::print(stderr, "[{}/{}] {} (elapsed {}{})\n", k + 1, todo.size(), configLabel(c),
               clock(total.seconds()), eta);
    Timer timer;
    nlohmann::json run = {{"experiment", spec.name}, {"key", configKey(c)}, {"config", toJson(c)}};
    try {
      run["result"] = runOne(c, spec, timedApplies, cache);
      run["status"] = "ok";
      if (run["result"]["load"]["loaded"].get<bool>()) {
        fmt::print(stderr, "  loaded: other work held the cores while this was timed, twice\n");
      }
    } catch (const std::exception& e) {
      run["status"] = "failed";
      run["message"] = e.what();
      ++report.failed;
      fmt::print(stderr, "  FAILED: {}\n", e.what());
    }
    run["provenance"] = provenanceJson();
    run["wall_seconds"] = timer.seconds();
    writeFileAtomically(file, [&](std::ostream& os) { os << run.dump(2) << "\n"; });
    if (run["status"] == "ok") done.emplace_back(&c, timer.seconds());
    ++report.ran;
  }
  report.summary = dir / "summary.csv";
  writeSummary(spec, configs, dir / "runs", report.summary);
  fmt::print(stderr, "{}: {} run, {} reused, {} failed in {}; summary {}\n", spec.name, report.ran,
             report.reused, report.failed, clock(total.seconds()), report.summary.string());
  return report;
}

}  // namespace radfmm
