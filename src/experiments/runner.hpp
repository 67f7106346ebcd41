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

namespace radfmm {

struct RunnerOptions {
  bool force = false;  // rerun configurations whose results exist
  bool quick = false;  // the experiment's quick sizes, into RESULTS/quick/NAME
  std::filesystem::path results = "results";
  std::filesystem::path scenes = "scenes";
};

struct RunnerReport {
  int ran = 0, reused = 0, failed = 0;
  std::filesystem::path summary;
};

RunnerReport runExperiment(const ExperimentSpec& spec, const RunnerOptions& options);

}  // namespace radfmm
