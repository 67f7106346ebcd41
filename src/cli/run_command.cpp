// `radfmm run`: every configuration of an experiment file, into the results
// store (src/experiments/runner.hpp).

#include <fmt/core.h>

#include "cli/commands.hpp"
#include "core/error.hpp"
#include "experiments/runner.hpp"

namespace radfmm::cli {

namespace {

struct RunArgs {
  std::string experiment;
  bool force = false, quick = false;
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
  cmd->callback([args] {
    const ExperimentSpec spec = loadExperiment(args->experiment);
    const RunnerReport report =
        runExperiment(spec, {.force = args->force, .quick = args->quick,
                             .results = args->results, .scenes = args->scenes});
    if (report.failed > 0) {
      throw SolveError(fmt::format("{}: {} configuration(s) failed; see the FAILED lines above "
                                   "and their runs/*.json",
                                   spec.name, report.failed));
    }
  });
}

}  // namespace radfmm::cli
