#pragma once
// A configuration's rounds in the experiment runner (runner.cpp): the first
// sets its method up, solves, times and compares with the direct
// references; each later one sets it up afresh and times it again.

#include <nlohmann/json.hpp>

#include "experiments/experiment_file.hpp"
#include "experiments/reference_cache.hpp"
#include "experiments/timing_round.hpp"

namespace radfmm {

// Threads of a configuration that names none: what OpenMP had when the
// runner first ran (OMP_NUM_THREADS or the affinity mask, e.g. a Slurm
// task's cores), not every core of the machine, so that shards side by side
// do not oversubscribe it. Read once, on the first call.
int defaultThreads();

// The first round: setup, the solves (their applies timed after the first,
// the warm-up), more applies to make `timedApplies`, and the errors; the
// run file's "result".
nlohmann::json runOne(const RunConfig& c, const ExperimentSpec& spec, int timedApplies,
                      ReferenceCache& cache);

// A later timing round: a fresh setup, a warm-up apply and `timedApplies`
// timed applies on the emission (the time of an apply does not depend on
// its input's values).
RoundTimes timeRound(const RunConfig& c, int timedApplies, ReferenceCache& cache);

}  // namespace radfmm
