// `radfmm fit-exponents` through the CLI: on a summary whose times follow
// known power laws it recovers them with verdicts, keeps the K settings
// apart, writes the local exponents (a jump of K shows as a jump), and
// refuses a summary without its columns with exit code 2.

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>

#include "cli_fixture.hpp"
#include "experiments/summary.hpp"
#include "io/csv_table.hpp"

namespace radfmm::testing {
namespace {

// A summary row with the configuration columns that fit-exponents reads.
std::string row(const std::string& method, const std::string& boxes, int k, double n, double t,
                double spread) {
  const size_t columns = splitCsvLine(summaryHeader()).size();
  std::vector<std::string> v(columns);
  const std::vector<std::string> header = splitCsvLine(summaryHeader());
  const auto set = [&](const std::string& name, const std::string& value) {
    v[static_cast<size_t>(std::find(header.begin(), header.end(), name) - header.begin())] = value;
  };
  set("experiment", "scaling");
  set("scene", "a");
  set("n", fmt::format("{:.0f}", n));
  set("method", method);
  set("boxes", boxes);
  set("k", method == "direct" ? "" : std::to_string(k));
  set("status", "ok");
  set("extrapolated", "0");
  set("apply_median_s", fmt::format("{:.9g}", t));
  set("apply_q1_s", fmt::format("{:.9g}", t / spread));
  set("apply_q3_s", fmt::format("{:.9g}", t * spread));
  set("timed_applies", "5");
  std::string line;
  for (size_t c = 0; c < columns; ++c) line += (c ? "," : "") + v[c];
  return line + "\n";
}

TEST_F(Cli, FitExponentsDecidesAndWritesLocalExponents) {
  // direct: exactly 2e-9 N^2 at 8 sizes; slfmm with K = 7: 1e-7 N^1.5 with
  // +-3% alternating noise; slfmm with the model's K: N^1.33 with a jump of
  // 2x between the 4th and 5th size (a K change), which the local exponents
  // must show and the fit must not call consistent.
  std::string csv = std::string(summaryHeader()) + "\n";
  const double sizes[] = {1e3, 2e3, 3e3, 5e3, 7e3, 1e4, 1.4e4, 2e4};
  for (int i = 0; i < 8; ++i) {
    const double n = sizes[i];
    csv += row("direct", "", 0, n, 2e-9 * n * n, 1.01);
    csv += row("slfmm", "7", 7, n, 1e-7 * std::pow(n, 1.5) * (i % 2 ? 1.03 : 0.97), 1.05);
    csv += row("slfmm", "0", i < 4 ? 3 : 5, n, 1e-6 * std::pow(n, 4.0 / 3.0) * (i < 4 ? 1 : 2), 1.02);
  }
  const fs::path summary = write("summary.csv", csv);
  const RunResult r = run("fit-exponents " + summary.string() + " --csv " +
                          (dir_ / "exp.csv").string() + " --local " +
                          (dir_ / "local.csv").string() + " --tex " + (dir_ / "exp.tex").string());
  ASSERT_EQ(r.exitCode, 0) << r.err;
  const CsvTable e = readCsvTable(dir_ / "exp.csv");
  ASSERT_EQ(e.rows.size(), 3u);
  std::map<std::string, std::vector<std::string>> byKey;
  for (const auto& x : e.rows) byKey[x[e.column("method")] + "/" + x[e.column("boxes")]] = x;
  const auto col = [&](const std::string& key, const char* name) {
    return byKey.at(key)[e.column(name)];
  };
  // Exact N^2 over the upper 6 sizes (3e3..2e4): exponent to rounding, consistent
  EXPECT_NEAR(std::stod(col("direct/", "exponent")), 2.0, 1e-3);
  EXPECT_EQ(col("direct/", "verdict"), "consistent");
  EXPECT_EQ(col("direct/", "points"), "6");
  EXPECT_EQ(col("direct/", "n_min"), "3000");
  // 3% noise at 6 sizes from 3e3 to 2e4 (a factor 6.7): within 0.1 of 1.5,
  // and the interval covers 1.5
  const double b7 = std::stod(col("slfmm/7", "exponent")), h7 = std::stod(col("slfmm/7", "ci95"));
  EXPECT_NEAR(b7, 1.5, 0.1);
  EXPECT_LT(std::abs(b7 - 1.5), h7);
  EXPECT_EQ(col("slfmm/7", "k_min"), "7");
  // The jump: fitted by hand on the same 6 points (equal spreads, so the
  // weights are equal), b = 1.763 +- 0.398 (t = 2.776, 4 dof): the interval
  // starts at 1.366, above 4/3, so the verdict is steeper
  EXPECT_NEAR(std::stod(col("slfmm/auto", "exponent")), 1.763, 1e-3);
  EXPECT_NEAR(std::stod(col("slfmm/auto", "ci95")), 0.398, 1e-3);
  EXPECT_EQ(col("slfmm/auto", "verdict"), "steeper");
  EXPECT_EQ(col("slfmm/auto", "k_min"), "3");
  EXPECT_EQ(col("slfmm/auto", "k_max"), "5");
  // Local exponents: 7 per series; the jump's interval shows log 2 more
  const CsvTable l = readCsvTable(dir_ / "local.csv");
  EXPECT_EQ(l.rows.size(), 21u);
  bool sawJump = false;
  for (const auto& x : l.rows) {
    if (x[l.column("boxes")] != "auto") continue;
    const double b = std::stod(x[l.column("local_exponent")]);
    if (x[l.column("k_lo")] == "3" && x[l.column("k_hi")] == "5") {
      sawJump = true;
      EXPECT_NEAR(b, 4.0 / 3.0 + std::log(2.0) / std::log(7e3 / 5e3), 1e-3);
    } else {
      EXPECT_NEAR(b, 4.0 / 3.0, 1e-3);
    }
  }
  EXPECT_TRUE(sawJump);
  EXPECT_NE(slurp(dir_ / "exp.tex").find("consistent"), std::string::npos);
}

TEST_F(Cli, FitExponentsRefusesASummaryWithoutItsColumns) {
  const fs::path bad = write("bad.csv", "scene,method,n\na,direct,1000\n");
  const RunResult r = run("fit-exponents " + bad.string());
  EXPECT_EQ(r.exitCode, 2);
  EXPECT_NE(r.err.find("bad.csv"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("apply_median_s"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace radfmm::testing
