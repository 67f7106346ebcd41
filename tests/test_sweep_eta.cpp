// A configuration's direct references are got before its run's timer: the
// runner records their time beside the wall time (reference_seconds), and
// the estimate of a sweep's time left counts it, once per distinct set of
// references, from measured times scaled as direct's.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "experiments/runner.hpp"
#include "experiments/sweep_eta.hpp"
#include "temp_dir.hpp"

namespace radfmm {
namespace {

namespace fs = std::filesystem;

ExperimentSpec spec(const std::string& fields) {
  return parseExperiment(R"({"format": "radfmm-experiment", "version": 1, "name": "t",
      "scenes": ["a"], "methods": ["direct", "slfmm"], "iterations": 2, "timed_applies": 1, )" +
                             fields + "}",
                         "t.json");
}

const RunConfig& config(const ExperimentSpec& s, const std::string& method, long n) {
  for (const auto& c : s.configs) {
    if (c.method.method == method && c.n == n) return c;
  }
  throw std::runtime_error("no such configuration");
}

TEST(Runner, RecordsEachConfigurationsReferenceTime) {
  const fs::path dir = testing::freshTestDir("radfmm-reference-seconds");
  // N = 300 compares with direct references; N = 400, above direct_max_n,
  // with sampled applies (direct is not run there): it gets none.
  const RunnerReport report =
      runExperiment(spec(R"("n": [300, 400], "direct_max_n": 300, "converged_max_n": 300, "sample_error": 20)"),
                    {.results = dir, .scenes = fs::path(RADFMM_SOURCE_DIR) / "scenes"});
  ASSERT_EQ(report.ran, 3);
  ASSERT_EQ(report.failed, 0);
  double most300 = 0.0, most400 = 0.0;
  int files = 0;
  for (const auto& e : fs::directory_iterator(dir / "t" / "runs")) {
    const auto run = nlohmann::json::parse(std::ifstream(e.path()));
    ++files;
    ASSERT_TRUE(run.contains("reference_seconds")) << e.path();
    ASSERT_TRUE(run["reference_seconds"].is_number()) << e.path();
    const double seconds = run["reference_seconds"].get<double>();
    EXPECT_GE(seconds, 0.0) << e.path();
    double& most = run["config"]["n"].get<long>() == 300 ? most300 : most400;
    most = std::max(most, seconds);
  }
  EXPECT_EQ(files, 3);
  // Two direct solves of N = 300 (2 iterations, and to the converged
  // tolerance) take milliseconds at least; N = 400 only asks whether it
  // needs any (microseconds). Both far from the clock's resolution.
  EXPECT_GT(most300, 0.0);
  EXPECT_LT(most400, most300);
  fs::remove_all(dir);
}

TEST(SweepEta, CountsReferencesOncePerSetScaledAsDirect) {
  const ExperimentSpec s = spec(R"("n": [1000, 2000], "direct_max_n": 2000)");
  const RunConfig &direct1 = config(s, "direct", 1000), &slfmm1 = config(s, "slfmm", 1000),
                  &direct2 = config(s, "direct", 2000), &slfmm2 = config(s, "slfmm", 2000);
  // Both methods of one N share their references (same form factor)
  ASSERT_EQ(referencesKey(direct2, s), referencesKey(slfmm2, s));
  ASSERT_NE(referencesKey(direct1, s), referencesKey(direct2, s));

  SweepEta eta(s, 2);
  EXPECT_TRUE(eta.empty());
  // direct at N = 1000: 1 s of wall time, 0.5 s of it repeated by a later
  // round, after 4 s getting its references
  eta.ran(direct1, 1.0, 0.5, 4.0);
  EXPECT_FALSE(eta.empty());
  // Left: slfmm at 1000 (references in hand; no slfmm run yet: direct's
  // 1 s scaled by 1^(4/3)), direct at 2000 (1 s * 2^2), slfmm at 2000
  // (1 s * 2^(4/3)); N = 2000's references once (4 s * 2^2); the second
  // round: 0.5 s done, plus the runs left at 0.5 s per second of wall time.
  const double runs = 1.0 + 4.0 + std::pow(2.0, 4.0 / 3.0);
  const double expected = runs + 16.0 + (0.5 + runs * 0.5);
  // Sums of a few products of exact inputs: rounding only
  EXPECT_NEAR(eta.secondsLeft(slfmm1, {&direct2, &slfmm2}), expected, 1e-12);
  // Current configurations' references are in hand, whether measured or not
  EXPECT_NEAR(eta.secondsLeft(direct2, {&slfmm2}), 4.0 + std::pow(2.0, 4.0 / 3.0) +
                                                       (0.5 + (4.0 + std::pow(2.0, 4.0 / 3.0)) * 0.5),
              1e-12);
}

}  // namespace
}  // namespace radfmm
