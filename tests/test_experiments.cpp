// The experiment runner and its inputs: experiment files expand into the
// right configurations, runs are stored and reused by commit, one failing
// configuration does not lose the others, and the exponent fit recovers a
// known power law.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "analysis/power_law.hpp"
#include "core/error.hpp"
#include "experiments/runner.hpp"
#include "io/csv_table.hpp"

namespace radfmm {
namespace {

namespace fs = std::filesystem;

std::string experiment(const std::string& body) {
  return R"({"format": "radfmm-experiment", "version": 1, "name": "t", )" + body + "}";
}

TEST(ExperimentFile, ExpandsTheGridWithoutUnusedParameters) {
  const ExperimentSpec spec = parseExperiment(
      experiment(R"("scenes": ["a", "b"], "n": [1000, 2000, 4000],
                    "methods": ["direct", "pre-fmm-s", "slfmm"],
                    "parameters": {"proxies": [20, 40], "checks_per_proxy": [4],
                                   "r_check": ["subset", "icosa"]})"),
      "t.json");
  // direct: no box parameters (1 per scene and N); pre-fmm-s: P only (2);
  // slfmm: P x r_check (4): 7 per scene and N.
  EXPECT_EQ(spec.configs.size(), 2u * 3u * 7u);
  // QUICK keeps the two smallest sizes.
  EXPECT_EQ(spec.quickConfigs.size(), 2u * 2u * 7u);
  for (const auto& c : spec.configs) {
    if (c.method.method != "direct") {
      EXPECT_EQ(c.method.box.surfaces.checks, 4 * c.method.box.surfaces.proxies);
    }
  }
}

TEST(ExperimentFile, BadInputNamesTheField) {
  const auto message = [](const std::string& text) {
    try {
      parseExperiment(text, "t.json");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message(experiment(R"("scenes": ["a"], "n": [10], "methods": ["fastest"])"))
                .find("unknown method 'fastest'"),
            std::string::npos);
  EXPECT_NE(message(experiment(R"("scenes": ["a"], "n": [10], "methods": ["slfmm"],
                                  "parameters": {"s_proxy": ["cube"]})"))
                .find("parameters.s_proxy"),
            std::string::npos);
  EXPECT_NE(message(experiment(R"("scenes": ["a"], "n": [10], "methods": ["slfmm"], "itrations": 3)"))
                .find("did you mean 'iterations'"),
            std::string::npos);
  EXPECT_NE(message(experiment(R"("scenes": ["a"], "n": [0], "methods": ["direct"])")).find("n[0]"),
            std::string::npos);
}

TEST(Runner, StoresReusesAndSurvivesAFailure) {
  const fs::path dir = fs::temp_directory_path() / "radfmm_runner_test";
  fs::remove_all(dir);
  // "nowhere" has no scene file: its configurations fail, the others run.
  const ExperimentSpec spec = parseExperiment(
      experiment(R"("scenes": ["a", "nowhere"], "n": [500, 900], "methods": ["direct", "pre-fmm-s"],
                    "direct_max_n": 600, "sample_error": 20)"),
      "t.json");
  const RunnerOptions options{.results = dir, .scenes = fs::path(RADFMM_SOURCE_DIR) / "scenes"};
  const RunnerReport first = runExperiment(spec, options);
  // direct above direct_max_n is not run: 3 configurations per scene.
  EXPECT_EQ(first.ran, 6);
  EXPECT_EQ(first.failed, 3);
  const CsvTable t = readCsvTable(first.summary);
  ASSERT_EQ(t.rows.size(), 8u);
  const size_t status = t.column("status"), extrapolated = t.column("extrapolated"),
               scene = t.column("scene"), reference = t.column("error_reference"),
               n = t.column("n_requested"), method = t.column("method");
  for (const auto& r : t.rows) {
    if (r[scene] == "nowhere") {
      EXPECT_NE(r[status], "ok");
    } else if (r[method] == "direct" && r[n] == "900") {
      EXPECT_EQ(r[status], "extrapolated");
      EXPECT_EQ(r[extrapolated], "1");
    } else {
      EXPECT_EQ(r[status], "ok");
      EXPECT_EQ(r[reference], r[n] == "900" ? "sampled-apply" : "direct");
    }
  }
  // Same commit: the successful runs are reused, the failed ones retried.
  const RunnerReport second = runExperiment(spec, options);
  EXPECT_EQ(second.reused, 3);
  EXPECT_EQ(second.ran, 3);
  fs::remove_all(dir);
}

TEST(PowerLaw, RecoversAKnownExponent) {
  // Exact power law: exponent to rounding, zero-width interval.
  std::vector<double> x = {1e3, 2e3, 5e3, 1e4}, y;
  for (double v : x) y.push_back(3e-9 * std::pow(v, 1.5));
  const PowerLawFit exact = fitPowerLaw(x, y);
  EXPECT_NEAR(exact.exponent, 1.5, 1e-12);
  EXPECT_NEAR(exact.halfWidth95, 0.0, 1e-9);
  EXPECT_NEAR(exact.prefactor, 3e-9, 1e-18);
  // Noisy points: the 95% interval covers the true exponent and has width.
  y = {3e-9 * std::pow(1e3, 1.5) * 1.1, 3e-9 * std::pow(2e3, 1.5) * 0.9,
       3e-9 * std::pow(5e3, 1.5) * 1.05, 3e-9 * std::pow(1e4, 1.5) * 0.97};
  const PowerLawFit noisy = fitPowerLaw(x, y);
  EXPECT_GT(noisy.halfWidth95, 0.0);
  EXPECT_LT(std::abs(noisy.exponent - 1.5), noisy.halfWidth95);
  EXPECT_DOUBLE_EQ(studentT975(2), 4.303);
}

}  // namespace
}  // namespace radfmm
