#include "experiments/runner.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cstdlib>
#include <deque>
#include <fstream>
#include <numeric>

#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "core/timer.hpp"
#include "experiments/config_rounds.hpp"
#include "experiments/reference_cache.hpp"
#include "experiments/reference_store.hpp"
#include "experiments/summary.hpp"
#include "experiments/sweep_eta.hpp"
#include "experiments/timing_stats.hpp"
#include "io/provenance_json.hpp"
#include "methods/method_descriptor.hpp"
#include "parallel/mpi_session.hpp"

namespace radfmm {

namespace {

std::string clock(double seconds) {
  const long s = static_cast<long>(seconds + 0.5);
  return s >= 3600 ? fmt::format("{}:{:02}:{:02}", s / 3600, (s / 60) % 60, s % 60)
                   : fmt::format("{}:{:02}", s / 60, s % 60);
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
  ReferenceCache cache(options.scenes, dir.parent_path() / "references");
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
                  sharing,
                  clock(std::accumulate(referenceSeconds.begin(), referenceSeconds.end(), 0.0)),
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
