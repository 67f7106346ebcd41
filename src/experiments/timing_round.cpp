// One timing round of a configuration and its run's combined timings (timing_round.hpp).

#include "experiments/timing_round.hpp"

#include <omp.h>

#include <algorithm>
#include <cstdlib>

#include "core/timer.hpp"
#include "parallel/mpi_session.hpp"

namespace radfmm {

namespace {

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

}  // namespace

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

}  // namespace radfmm
