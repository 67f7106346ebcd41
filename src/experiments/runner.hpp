#pragma once
// The experiment runner: every configuration of an experiment file run in
// process (scene generation, setup, fixed-iteration Jacobi solves, errors
// against the direct method), one results file per configuration under
// RESULTS/NAME/runs/, then RESULTS/NAME/summary.csv with one row per
// configuration, each carrying its configuration and provenance.
//
// With "timing_rounds" R > 1 the sweep is then timed R - 1 more times, each
// round a pass over every configuration in its own order with a fresh setup
// (experiments/timing_stats.hpp says why); each configuration's results file
// holds every round, and its times and intervals combine them.
//
// A configuration whose results file exists for the same commit (and the
// same dirty flag, and every timing round) is not rerun unless forced. One failing configuration is
// reported, recorded as failed, and does not stop the others.

#include <filesystem>

#include "experiments/experiment_file.hpp"
#include "experiments/run_drift.hpp"

namespace radfmm {

// Shards (issue 13): shard I of N runs the configurations whose index in
// the experiment's canonical order (its expansion, ExperimentSpec::configs)
// is I modulo N, into the same RESULTS/NAME/runs/ (one file per
// configuration, so shards merge by construction), and writes no summary;
// summaryOnly then writes summary.csv from the runs present, and fails,
// naming them, if a configuration has no run. A shard that finds a direct
// reference being computed by another process (reference_store.hpp) runs
// its other configurations first and comes back to that one.
struct Shard {
  int index = 0, count = 1;
};

// "I/N" with 0 <= I < N; InputError naming `option` otherwise.
Shard parseShard(const std::string& text, const std::string& option);

struct RunnerOptions {
  bool force = false;  // rerun configurations whose results exist
  bool quick = false;  // the experiment's quick sizes, into RESULTS/quick/NAME
  Shard shard = {};
  bool summaryOnly = false;
  std::filesystem::path results = "results";
  std::filesystem::path scenes = "scenes";
  // The drift between runs that floors the summary's intervals
  // (experiments/run_drift.hpp; source empty: none)
  RunDrift drift = {};
};

struct RunnerReport {
  int ran = 0, reused = 0, failed = 0;
  std::filesystem::path summary;  // empty: none written (a shard of several)
};

RunnerReport runExperiment(const ExperimentSpec& spec, const RunnerOptions& options);

}  // namespace radfmm
