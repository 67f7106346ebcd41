#include "experiments/run_drift.hpp"

#include <fmt/format.h>

#include <cmath>
#include <fstream>

#include "core/error.hpp"
#include "io/csv_table.hpp"

namespace radfmm {

RunDrift readRunDrift(const std::filesystem::path& comparison) {
  const CsvTable table = readCsvTable(comparison);
  const size_t column = table.column("log_ratio");
  double sumSquares = 0.0;
  for (size_t k = 0; k < table.rows.size(); ++k) {
    const std::string& text = table.rows[k][column];
    double r = 0.0;
    size_t used = 0;
    try {
      r = std::stod(text, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || used != text.size() || !std::isfinite(r)) {
      // rows are the file's lines after the header (the comparison writes no blank line)
      throw InputError(fmt::format("{}:{}: log_ratio '{}' is not a finite number",
                                   comparison.string(), k + 2, text));
    }
    sumSquares += r * r;
  }
  const int n = static_cast<int>(table.rows.size());
  if (n < kMinDriftConfigurations) {
    throw InputError(fmt::format("{}: {} compared configurations, at least {} are needed to "
                                 "estimate the drift between runs",
                                 comparison.string(), n, kMinDriftConfigurations));
  }
  RunDrift drift;
  drift.logSd = std::sqrt(sumSquares / n / 2.0);
  drift.configurations = n;
  drift.source = comparison.string();
  std::ifstream commit(comparison.parent_path() / "commit.txt");
  if (commit) std::getline(commit, drift.commit);
  return drift;
}

}  // namespace radfmm
