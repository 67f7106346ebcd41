// `radfmm compare`: errors of a result against a reference result of the
// same scene and N (the seed's max abs and mean abs error, and relative L2).

#include <fmt/core.h>

#include <fstream>

#include "analysis/errors.hpp"
#include "cli/commands.hpp"
#include "core/atomic_file.hpp"

namespace radfmm::cli {

namespace {

struct CompareArgs {
  std::string result, reference, json;
};

void runCompare(const CompareArgs& args) {
  const ResultTable result = readResultCsv(args.result);
  const ResultTable reference = readResultCsv(args.reference);
  const ErrorReport report = compareResults(result, reference, args.result, args.reference);
  fmt::print("{} against {} ({} patches)\n", args.result, args.reference, report.patches);
  fmt::print("{:<8} {:>12} {:>12} {:>12}\n", "channel", "max_abs", "mean_abs", "rel_l2");
  const char* names[] = {"r", "g", "b"};
  for (int c = 0; c < 3; ++c) {
    const auto& s = report.channel[static_cast<size_t>(c)];
    fmt::print("{:<8} {:>12.4e} {:>12.4e} {:>12.4e}\n", names[c], s.maxAbs, s.meanAbs, s.relL2);
  }
  fmt::print("{:<8} {:>12.4e} {:>12.4e} {:>12.4e}\n", "all", report.all.maxAbs,
             report.all.meanAbs, report.all.relL2);
  if (!args.json.empty()) {
    writeFileAtomically(args.json,
                        [&](std::ostream& os) { os << toJson(report).dump(2) << "\n"; });
  }
}

}  // namespace

void addCompareCommand(CLI::App& app) {
  auto args = std::make_shared<CompareArgs>();
  CLI::App* cmd = app.add_subcommand(
      "compare",
      "Errors of RESULT against REFERENCE (two result CSVs of the same scene and N): max abs, "
      "mean abs (over patches, and over patches and channels for 'all'; not area-weighted) and "
      "relative L2, per channel and overall; `render --error-against` prints the same");
  cmd->add_option("result", args->result, "Result CSV to judge")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("reference", args->reference, "Reference result CSV (e.g. the direct method)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--json", args->json, "Also write the errors as JSON");
  cmd->callback([args] { runCompare(*args); });
}

}  // namespace radfmm::cli
