#include "experiments/runner.hpp"

#include <fmt/format.h>
#include <omp.h>

#include <algorithm>
#include <cstdlib>
#include <deque>
#include <fstream>
#include <map>
#include <numeric>
#include <optional>

#include "analysis/sampled_error.hpp"
#include "core/atomic_file.hpp"
#include "core/build_info.hpp"
#include "core/error.hpp"
#include "core/timer.hpp"
#include "experiments/reference_store.hpp"
#include "experiments/summary.hpp"
#include "experiments/sweep_eta.hpp"
#include "experiments/timing_stats.hpp"
#include "io/provenance_json.hpp"
#include "methods/method_descriptor.hpp"
#include "parallel/mpi_session.hpp"
#include "scene/generate.hpp"
#include "scene/scene_file.hpp"
#include "solver/jacobi.hpp"

namespace radfmm {

namespace {

// Threads of a configuration that names none: what OpenMP had when the
// runner first ran (OMP_NUM_THREADS or the affinity mask, e.g. a Slurm
// task's cores), not every core of the machine, so that shards side by side
// do not oversubscribe it.
int defaultThreads() {
  static const int threads = omp_get_max_threads();
  return threads;
}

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
// A reference missing from memory comes from the results store's keyed
// artefacts (reference_store.hpp), computed there once for every process.
class Cache {
 public:
  Cache(std::filesystem::path scenes, std::filesystem::path references)
      : scenes_(std::move(scenes)), store_(std::move(references)) {}

  const ReferenceStore& store() const { return store_; }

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
    return *solvedByDirect(name, n, formFactor, iterated(iterations), true);
  }

  // The direct method in double solved to `tolerance`: the converged reference.
  const RgbField& converged(const std::string& name, long n, double tolerance,
                            const FormFactorOptions& formFactor) {
    return *solvedByDirect(name, n, formFactor, convergedTo(tolerance), true);
  }

  // The references configuration c will compare with, read or computed
  // now; false, without waiting, when another process computes one of them
  // (a shard then runs other configurations first: runExperiment). With
  // `wait`, it waits as reference() does. A failing computation is left to
  // the configuration's run, which records it.
  bool prepare(const RunConfig& c, const ExperimentSpec& spec, bool wait) {
    try {
      if (c.n <= spec.directMaxN &&
          !solvedByDirect(c.scene, c.n, c.method.formFactor, iterated(c.iterations), wait)) {
        return false;
      }
      if (c.n <= spec.convergedMaxN &&
          !solvedByDirect(c.scene, c.n, c.method.formFactor, convergedTo(spec.convergedTol), wait)) {
        return false;
      }
    } catch (const std::exception&) {
      return true;
    }
    return true;
  }

 private:
  struct Solve {
    std::string how;  // part of the key: "itK" or "tolT"
    JacobiOptions options;
  };
  static Solve iterated(int iterations) {
    return {fmt::format("it{}", iterations), {.iterations = iterations}};
  }
  static Solve convergedTo(double tolerance) {
    return {fmt::format("tol{}", tolerance), {.tolerance = tolerance, .maxIterations = kConvergedCap}};
  }

  // Direct in double on scene (name, n) with `formFactor`, solved as
  // `solve` says, kept under its name and the form factor's rule, threshold
  // and tolerance. Null only without `wait`, while another process computes it.
  const RgbField* solvedByDirect(const std::string& name, long n,
                                 const FormFactorOptions& formFactor, const Solve& solve,
                                 bool wait) {
    const auto key = fmt::format("{}/{}/{}/{}", solve.how, formFactorRuleName(formFactor.rule),
                                 formFactor.threshold, formFactor.nearTol);
    auto it = reference_.find(key);
    if (it == reference_.end()) {
      const GeneratedScene& s = scene(name, n);
      const std::string description = fmt::format(
          "direct double scene={} scene_file={} n={} patches={} iterations={} tolerance={} "
          "max_iterations={} form_factor={}",
          name, fileDigest(scenes_ / (name + ".json")), n, s.patches.size(),
          solve.options.iterations, solve.options.tolerance, solve.options.maxIterations, key);
      const auto rows = static_cast<long>(s.patches.size());
      const auto compute = [&] {
        MethodOptions direct;
        direct.precision = Precision::Double;
        direct.formFactor = formFactor;
        auto op = makeOperator(direct, s.patches);
        return solveJacobi(*op, s.patches, solve.options).radiosity;
      };
      std::optional<RgbField> solved =
          wait ? std::optional<RgbField>(store_.get(description, rows, compute))
               : store_.tryGet(description, rows, compute);
      if (!solved) return nullptr;
      it = reference_.emplace(key, std::move(*solved)).first;
    }
    return &it->second;
  }

 private:
  std::filesystem::path scenes_;
  std::string sceneKey_;
  GeneratedScene scene_;
  std::map<std::string, RgbField> reference_;  // by iterations (or tolerance) and form factor
  ReferenceStore store_;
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

// Runnable tasks of this job's other ranks on this machine while this one
// times (a sharded sweep under mpirun): Open MPI says how many ranks share
// the node; each runs its OpenMP threads.
double ownTasksElsewhere() {
  const char* local = std::getenv("OMPI_COMM_WORLD_LOCAL_SIZE");
  const int ranks = local != nullptr ? std::atoi(local) : mpiSize();
  return std::max(0, ranks - 1) * static_cast<double>(omp_get_max_threads());
}

// Whether other work held the cores while these samples were taken.
bool loadedByOthers(const std::vector<LoadSample>& load) {
  return loaded(load, omp_get_num_procs(), ownTasksElsewhere());
}

// One timing round of a configuration (experiments/timing_stats.hpp).
struct RoundTimes {
  double setup = 0.0;
  std::vector<double> applies;
  std::map<std::string, std::vector<double>> stages;
  std::vector<LoadSample> load;
  LoadSample before, after;
  bool remeasured = false;
};

// Tops the round up to `timedApplies` applies on x; measured while other
// work held the cores, it is measured again once (and then flagged).
void finishRound(GatherOperator& op, const RgbField& x, int timedApplies, RoundTimes& t) {
  const int more = std::max(0, timedApplies - static_cast<int>(t.applies.size()));
  timeApplies(op, x, more, t.applies, t.stages, t.load);
  if (loadedByOthers(t.load)) {
    t.remeasured = true;
    t.applies.clear();
    t.stages.clear();
    t.load = {sampleLoad()};
    timeApplies(op, x, timedApplies, t.applies, t.stages, t.load);
  }
  t.after = sampleLoad();
  t.load.push_back(t.after);
}

nlohmann::json toJson(const RoundTimes& t) {
  return {{"setup_seconds", t.setup},
          {"apply_seconds", t.applies},
          {"stages", t.stages},
          {"load1_before", t.before.load1},
          {"load1_after", t.after.load1},
          {"other_runnable", otherRunnable(t.load)},
          {"remeasured", t.remeasured},
          {"loaded", loadedByOthers(t.load)}};
}

// The result's timing fields from its rounds (result["rounds"]): times,
// intervals and stage medians over every round, the load of the worst.
void combineTimings(nlohmann::json& result) {
  const auto& rounds = result["rounds"];
  std::vector<std::vector<double>> applies;
  std::vector<double> setups;
  std::map<std::string, std::vector<double>> stages;
  double otherRunnable = 0.0;
  bool remeasured = false, wasLoaded = false;
  for (const auto& r : rounds) {
    applies.push_back(r["apply_seconds"].get<std::vector<double>>());
    setups.push_back(r["setup_seconds"].get<double>());
    for (const auto& [name, v] : r["stages"].items()) {
      for (double x : v) stages[name].push_back(x);
    }
    otherRunnable = std::max(otherRunnable, r["other_runnable"].get<double>());
    remeasured = remeasured || r["remeasured"].get<bool>();
    wasLoaded = wasLoaded || r["loaded"].get<bool>();
  }
  const CombinedTiming c = combineRounds(applies);
  std::vector<double> pooled;
  for (const auto& a : applies) pooled.insert(pooled.end(), a.begin(), a.end());
  nlohmann::json stageMedians = nlohmann::json::object();
  for (const auto& [name, v] : stages) stageMedians[name] = quartiles(v).median;
  result["timing_rounds"] = c.rounds;
  result["setup_seconds"] = quartiles(setups).median;
  result["apply_seconds"] = pooled;
  result["apply_median_seconds"] = c.median;
  result["apply_q1_seconds"] = c.pooled.q1;
  result["apply_q3_seconds"] = c.pooled.q3;
  result["apply_lo_seconds"] = c.lo;
  result["apply_hi_seconds"] = c.hi;
  result["apply_log_error"] = c.logError;
  result["stages"] = stageMedians;
  result["load"] = {{"load1_before", rounds.front()["load1_before"]},
                    {"load1_after", rounds.back()["load1_after"]},
                    {"other_runnable", otherRunnable},
                    {"cores", omp_get_num_procs()},
                    {"remeasured", remeasured},
                    {"loaded", wasLoaded}};
}

// Every round's start: the configuration's threads and scene, the load
// before it, and its operator with the setup timed.
struct RoundStart {
  const Patches& patches;
  RoundTimes times;
  std::unique_ptr<GatherOperator> op;
};

RoundStart startRound(const RunConfig& c, Cache& cache) {
  omp_set_num_threads(c.threads > 0 ? c.threads : defaultThreads());
  RoundStart start{cache.scene(c.scene, c.n).patches, {}, nullptr};
  start.times.before = sampleLoad();
  start.times.load = {start.times.before};
  Timer setupTimer;
  start.op = makeOperator(c.method, start.patches);
  start.times.setup = setupTimer.seconds();
  return start;
}

// The first round: setup, the solves (their applies timed after the first,
// the warm-up), more applies to make `timedApplies`, and the errors.
nlohmann::json runOne(const RunConfig& c, const ExperimentSpec& spec, int timedApplies,
                      Cache& cache) {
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
  nlohmann::json out = {{"n_reached", p.size()},
                        {"rounds", nlohmann::json::array({toJson(t)})},
                        {"error", error},
                        {"converged_error", converged},
                        {"parameters", op->parameters()},
                        {"setup_bytes", op->setupBytes()}};
  combineTimings(out);
  return out;
}

// A later timing round: a fresh setup, a warm-up apply and `timedApplies`
// timed applies on the emission (the time of an apply does not depend on
// its input's values).
RoundTimes timeRound(const RunConfig& c, int timedApplies, Cache& cache) {
  RoundStart start = startRound(c, cache);
  const Patches& p = start.patches;
  RgbField y = RgbField::Zero(p.size(), 3);
  start.op->apply(p.emission, y);  // the warm-up
  finishRound(*start.op, p.emission, timedApplies, start.times);
  return start.times;
}

// A stored run of this commit with every timing round the experiment asks for.
bool reusable(const std::filesystem::path& file, int rounds) {
  std::ifstream in(file);
  if (!in) return false;
  try {
    const auto j = nlohmann::json::parse(in);
    const auto& prov = j.at("provenance");
    return j.at("status") == "ok" && producedBy(prov, thisCode()) &&
           j.at("result").value("timing_rounds", 1) == rounds;
  } catch (const std::exception&) {
    return false;  // unreadable: run again
  }
}

// The batch allocation this process runs in (Slurm's job, array task and
// nodes), empty outside one.
nlohmann::json allocation() {
  nlohmann::json a = nlohmann::json::object();
  for (const char* name : {"SLURM_JOB_ID", "SLURM_ARRAY_JOB_ID", "SLURM_ARRAY_TASK_ID",
                           "SLURM_JOB_NODELIST", "SLURM_NTASKS", "SLURM_CPUS_PER_TASK"}) {
    if (const char* v = std::getenv(name)) a[name] = v;
  }
  return a;
}

// The wall time of a later timing round of a configuration whose first
// round gave `result`: its setup and timed applies, and the warm-up.
double roundSeconds(const nlohmann::json& result, int timedApplies) {
  return result["setup_seconds"].get<double>() +
         (timedApplies + 1) * result["apply_median_seconds"].get<double>();
}

}  // namespace

Shard parseShard(const std::string& text, const std::string& option) {
  const auto fail = [&](const std::string& why) -> Shard {
    throw InputError(fmt::format("{} '{}': {}", option, text, why));
  };
  const size_t slash = text.find('/');
  if (slash == std::string::npos) return fail("expected I/N, shard I of N counted from 0");
  const auto number = [&](const std::string& part) -> long {
    if (part.empty() || part.size() > 9 ||
        part.find_first_not_of("0123456789") != std::string::npos) {
      fail("I and N must be whole numbers, 0 <= I < N");
    }
    return std::stol(part);
  };
  const long index = number(text.substr(0, slash)), count = number(text.substr(slash + 1));
  if (count < 1) return fail("N must be at least 1");
  if (index >= count) return fail(fmt::format("I must be below N (shards 0 to {})", count - 1));
  return {static_cast<int>(index), static_cast<int>(count)};
}

RunnerReport runExperiment(const ExperimentSpec& spec, const RunnerOptions& options) {
  namespace fs = std::filesystem;
  const std::vector<RunConfig>& configs = options.quick ? spec.quickConfigs : spec.configs;
  const fs::path dir = options.quick ? options.results / "quick" / spec.name
                                     : options.results / spec.name;
  const int timedApplies =
      options.quick ? std::min(spec.timedApplies, kTimedAppliesQuick) : spec.timedApplies;
  const int rounds =
      options.quick ? std::min(spec.timingRounds, kTimingRoundsQuick) : spec.timingRounds;
  defaultThreads();  // read before any configuration sets its own
  // References are shared by the experiments of one results folder (quick ones apart)
  Cache cache(options.scenes, dir.parent_path() / "references");
  RunnerReport report;
  Timer total;

  // Only the summary, from the runs present: all of them, or a failure naming the missing
  if (options.summaryOnly) {
    std::vector<std::string> missing;
    size_t expected = 0;
    for (const auto& c : configs) {
      if (methodDescriptor(c.method.method).reference && c.n > spec.directMaxN) continue;
      ++expected;
      if (!fs::exists(dir / "runs" / (configKey(c) + ".json"))) {
        missing.push_back(fmt::format("{} ({}.json)", configLabel(c), configKey(c)));
      }
    }
    if (!missing.empty()) {
      std::string names;
      for (size_t k = 0; k < std::min<size_t>(missing.size(), 5); ++k) {
        names += (k > 0 ? ", " : "") + missing[k];
      }
      throw SolveError(fmt::format("{}: {} of {} configurations have no run in {}: {}{} (run "
                                   "their shards first)",
                                   spec.name, missing.size(), expected,
                                   (dir / "runs").string(), names,
                                   missing.size() > 5 ? ", ..." : ""));
    }
    report.summary = dir / "summary.csv";
    writeSummary(spec, configs, dir / "runs", report.summary, options.drift);
    fmt::print(stderr, "{}: summary {}\n", spec.name, report.summary.string());
    return report;
  }
  fs::create_directories(dir / "runs");

  // Direct runs above direct_max_n are not run: the summary extrapolates
  // them. Runs stored for this commit are reused. A shard takes its share
  // of the canonical order.
  std::vector<const RunConfig*> todo;
  std::vector<fs::path> files;
  for (size_t index = 0; index < configs.size(); ++index) {
    const RunConfig& c = configs[index];
    if (static_cast<int>(index % static_cast<size_t>(options.shard.count)) != options.shard.index) {
      continue;
    }
    if (methodDescriptor(c.method.method).reference && c.n > spec.directMaxN) continue;
    const fs::path file = dir / "runs" / (configKey(c) + ".json");
    if (!options.force && reusable(file, rounds)) {
      ++report.reused;
      continue;
    }
    todo.push_back(&c);
    files.push_back(file);
  }
  const auto write = [&](size_t k, const nlohmann::json& run) {
    writeFileAtomically(files[k], [&](std::ostream& os) { os << run.dump(2) << "\n"; });
  };

  // Round 1: every configuration solved, timed and compared. One whose
  // direct reference another process computes now (a shard beside this
  // one that needs it too: shards take turns within each scene and N) is
  // deferred to the end of the queue rather than waited for, so that the
  // shards compute different references side by side; only when every
  // configuration left has been deferred since the last one ran does this
  // one wait.
  // A configuration's reference time (its references computed, read from
  // the store or waited for, over every deferral, with the scene generated
  // when they are the first to need it) is before its run's timer: recorded
  // beside its wall time, and counted by the estimate of the time left.
  std::vector<nlohmann::json> runs(todo.size());
  std::vector<double> referenceSeconds(todo.size(), 0.0);
  SweepEta eta(spec, rounds);
  std::deque<size_t> queue;
  for (size_t k = 0; k < todo.size(); ++k) queue.push_back(k);
  size_t started = 0, deferredInARow = 0;
  while (!queue.empty()) {
    const size_t k = queue.front();
    queue.pop_front();
    const RunConfig& c = *todo[k];
    Timer referenceTimer;
    const bool ready = cache.prepare(c, spec, deferredInARow > queue.size());
    referenceSeconds[k] += referenceTimer.seconds();
    if (!ready) {
      queue.push_back(k);
      ++deferredInARow;
      continue;
    }
    deferredInARow = 0;
    std::string timeLeft;
    if (!eta.empty()) {
      std::vector<const RunConfig*> pending;
      for (size_t j : queue) pending.push_back(todo[j]);
      timeLeft = fmt::format(", about {} left", clock(eta.secondsLeft(c, pending)));
    }
    fmt::print(stderr, "[{}/{}] {}{} (elapsed {}{})\n", ++started, todo.size(), configLabel(c),
               rounds > 1 ? fmt::format(", round 1 of {}", rounds) : "",
               clock(total.seconds()), timeLeft);
    Timer timer;
    nlohmann::json& run = runs[k];
    run = {{"experiment", spec.name}, {"key", configKey(c)}, {"config", toJson(c)}};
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
    run["provenance"]["mpi_rank"] = mpiRank();
    run["provenance"]["mpi_ranks"] = mpiSize();
    if (thisCode().dirty) run["provenance"]["executable_digest"] = thisCode().executable;
    if (const nlohmann::json a = allocation(); !a.empty()) run["provenance"]["allocation"] = a;
    if (options.shard.count > 1) {
      run["shard"] = {{"index", options.shard.index},
                      {"count", options.shard.count},
                      {"text", fmt::format("{}/{}", options.shard.index, options.shard.count)}};
    }
    const double wall = timer.seconds();
    run["wall_seconds"] = wall;
    run["reference_seconds"] = referenceSeconds[k];  // not in wall_seconds
    write(k, run);
    if (run["status"] == "ok") {
      eta.ran(c, wall, roundSeconds(run["result"], timedApplies), referenceSeconds[k]);
    }
    ++report.ran;
  }

  // Rounds 2..: the same configurations timed again, each round in its own
  // order of (scene, N) groups (so that scenes are generated once per group),
  // the methods of a group reversed on even rounds.
  std::vector<std::vector<size_t>> groups;
  for (size_t k = 0; k < todo.size(); ++k) {
    if (runs[k]["status"] != "ok") continue;
    if (groups.empty() || todo[groups.back().front()]->scene != todo[k]->scene ||
        todo[groups.back().front()]->n != todo[k]->n) {
      groups.emplace_back();
    }
    groups.back().push_back(k);
  }
  double left = 0.0;
  for (const auto& g : groups) {
    for (size_t k : g) left += (rounds - 1) * roundSeconds(runs[k]["result"], timedApplies);
  }
  for (int round = 2; round <= rounds; ++round) {
    size_t step = 0, steps = 0;
    for (const auto& g : groups) steps += g.size();
    for (size_t gi : roundOrder(groups.size(), round)) {
      std::vector<size_t> members = groups[gi];
      if (round % 2 == 0) std::reverse(members.begin(), members.end());
      for (size_t k : members) {
        nlohmann::json& run = runs[k];
        const RunConfig& c = *todo[k];
        fmt::print(stderr, "[{}/{}] {}, round {} of {} (elapsed {}, about {} left)\n", ++step,
                   steps, configLabel(c), round, rounds, clock(total.seconds()), clock(std::max(0.0, left)));
        left -= roundSeconds(run["result"], timedApplies);
        try {
          run["result"]["rounds"].push_back(toJson(timeRound(c, timedApplies, cache)));
          combineTimings(run["result"]);
        } catch (const std::exception& e) {
          // The first round's results stand; the run is not reused, so it is timed again
          run["result"]["rounds_failed"] = e.what();
          fmt::print(stderr, "  FAILED in round {}: {}\n", round, e.what());
        }
        write(k, run);
      }
    }
  }
  // A dirty build says that its references are its own executable's (reference_store.hpp)
  const ReferenceStore& store = cache.store();
  const std::string sharing =
      store.computed() + store.loaded() > 0 && !store.sharing().empty() ? " (" + store.sharing() + ")"
                                                                         : "";
  const std::string counts =
      fmt::format("{} run, {} reused, {} failed in {}; direct references: {} computed, {} read "
                  "from {}{} in {}{}",
                  report.ran, report.reused, report.failed, clock(total.seconds()),
                  store.computed(), store.loaded(), (dir.parent_path() / "references").string(),
                  sharing, clock(std::accumulate(referenceSeconds.begin(), referenceSeconds.end(), 0.0)),
                  store.busy() > 0
                      ? fmt::format("; {} deferral(s) of a configuration while another "
                                    "process computed its reference", store.busy())
                      : "");
  if (options.shard.count > 1) {
    // The other shards may still run: their summary is written once all have
    fmt::print(stderr, "{} shard {}/{}: {}; no summary (--summary-only writes it once every "
                       "shard has run)\n",
               spec.name, options.shard.index, options.shard.count, counts);
    return report;
  }
  report.summary = dir / "summary.csv";
  writeSummary(spec, configs, dir / "runs", report.summary, options.drift);
  fmt::print(stderr, "{}: {}; summary {}\n", spec.name, counts, report.summary.string());
  return report;
}

}  // namespace radfmm
