// `radfmm run`: every configuration of an experiment file, into the results
// store (src/experiments/runner.hpp).

#include <fmt/core.h>

#include <cmath>

#include "cli/commands.hpp"
#include "core/error.hpp"
#include "experiments/repeat_interval.hpp"
#include "experiments/runner.hpp"
#include "parallel/mpi_session.hpp"

namespace radfmm::cli {

namespace {

struct RunArgs {
  std::string experiment, shard, drift;
  bool force = false, quick = false, summaryOnly = false;
  std::string results = "results", scenes = "scenes";
};

}  // namespace

void addRunCommand(CLI::App& app) {
  auto args = std::make_shared<RunArgs>();
  CLI::App* cmd = app.add_subcommand(
      "run",
      "Run every configuration of an experiment file (experiments/NAME.json) into "
      "RESULTS/NAME/runs/, then write RESULTS/NAME/summary.csv (one row per configuration)");
  cmd->add_option("experiment", args->experiment, "Experiment file")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_flag("--force", args->force,
                "Rerun configurations whose results exist for this commit");
  cmd->add_flag("--quick", args->quick,
                "The experiment's quick sizes (quick_n), into RESULTS/quick/NAME");
  cmd->add_option("--results", args->results, "Results folder")->capture_default_str();
  cmd->add_option("--scenes", args->scenes, "Folder of the scene files")->capture_default_str();
  auto* shard = cmd->add_option(
      "--shard", args->shard,
      "I/N: run only shard I of N (0 <= I < N), the configurations whose index in the "
      "experiment's order is I modulo N, into the same runs/ folder, and write no summary "
      "(for job arrays: I = $SLURM_ARRAY_TASK_ID, N = $SLURM_ARRAY_TASK_COUNT)");
  cmd->add_flag("--summary-only", args->summaryOnly,
                "Run nothing: write summary.csv from the runs present, and fail naming the "
                "configurations that have none (after every shard has run)");
  cmd->add_option(
         "--drift", args->drift,
         "A comparison of two earlier runs (RESULTS/reproducibility/summary.csv of make "
         "reproducibility): the drift between runs it measured floors every interval of the "
         "summary (src/experiments/run_drift.hpp); without it an interval holds only the drift "
         "within this run")
      ->check(CLI::ExistingFile);
  cmd->callback([args, shard] {
    // The shard is checked before the experiment file is read: no work on bad input
    Shard s = shard->count() == 0 ? Shard{} : parseShard(args->shard, "--shard");
    if (shard->count() > 0 && args->summaryOnly) {
      throw InputError("--shard and --summary-only exclude each other: run the shards, then "
                       "--summary-only once");
    }
    // Under mpirun the ranks are the shards, and rank 0 writes the summary
    // once every rank has finished
    const bool ranks = mpiSize() > 1 && !args->summaryOnly;
    if (ranks && shard->count() > 0) {
      throw InputError("--shard under mpirun: the MPI ranks are the shards already");
    }
    if (ranks) s = {mpiRank(), mpiSize()};
    // --summary-only under mpirun: one writer
    if (mpiSize() > 1 && args->summaryOnly && mpiRank() != 0) return;
    const RunDrift drift = args->drift.empty() ? RunDrift{} : readRunDrift(args->drift);
    const ExperimentSpec spec = loadExperiment(args->experiment);
    RunnerOptions options{.force = args->force, .quick = args->quick, .shard = s,
                          .summaryOnly = args->summaryOnly, .results = args->results,
                          .scenes = args->scenes, .drift = drift};
    if (!drift.source.empty() && mpiRank() == 0) {
      fmt::print("{}: intervals at least +-{:.1f}% (drift between runs, log sd {:.3g}, from {} "
                 "configurations of {}{})\n",
                 spec.name, 100.0 * (std::exp(kRepeatZ * std::sqrt(2.0) * drift.logSd) - 1.0),
                 drift.logSd, drift.configurations, drift.source,
                 drift.commit.empty() ? "" : ", runs at " + drift.commit.substr(0, 7));
    }
    RunnerReport report;
    std::string failure;  // a rank's sweep that failed as a whole
    try {
      report = runExperiment(spec, options);
    } catch (const std::exception& e) {
      if (!ranks) throw;
      failure = e.what();
    }
    if (ranks) {
      // Every rank reaches the barrier, even one whose sweep failed; the
      // second keeps a failing rank from ending the job (MPI_Abort in main)
      // while rank 0 writes the summary
      mpiBarrier();
      if (mpiRank() == 0 && failure.empty()) {
        options.shard = {};
        options.summaryOnly = true;
        runExperiment(spec, options);
      }
      mpiBarrier();
    }
    if (!failure.empty()) {
      throw SolveError(fmt::format("{} (MPI rank {} of {})", failure, mpiRank(), mpiSize()));
    }
    if (report.failed > 0) {
      throw SolveError(fmt::format("{}: {} configuration(s) failed; see the FAILED lines above "
                                   "and their runs/*.json",
                                   spec.name, report.failed));
    }
  });
}

}  // namespace radfmm::cli
