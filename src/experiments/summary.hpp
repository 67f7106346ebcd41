#pragma once
// RESULTS/NAME/summary.csv: one row per configuration of an experiment,
// built from its results files, with the configuration, the measured setup
// and median time per iteration, the errors and the provenance. The figures
// and tables of the report are made from these files only.
//
// A direct configuration above the experiment's direct_max_n is not run: its
// time per iteration is extrapolated as t0 (N / N0)^2 from the largest
// measured direct run of the same scene, precision and threads, and marked
// extrapolated = 1 (never mixed silently with measurements).

#include <filesystem>
#include <vector>

#include "experiments/experiment_file.hpp"

namespace radfmm {

// The header of every summary.csv.
const char* summaryHeader();

void writeSummary(const ExperimentSpec& spec, const std::vector<RunConfig>& configs,
                  const std::filesystem::path& runs, const std::filesystem::path& out);

}  // namespace radfmm
