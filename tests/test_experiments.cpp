// The experiment runner and its inputs: experiment files expand into the
// right configurations, runs are stored and reused by commit, one failing
// configuration does not lose the others, every time carries its repeats
// and quartiles and, timed in rounds, their spread, the summary extrapolates direct as (N / N0)^2, and the
// exponent fit recovers a known power law, weighs points by their spread,
// picks its range and decides.

#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numeric>
#include <set>

#include "analysis/power_law.hpp"
#include "core/error.hpp"
#include "experiments/repeat_interval.hpp"
#include "experiments/runner.hpp"
#include "experiments/summary.hpp"
#include "experiments/timing_stats.hpp"
#include "io/csv_table.hpp"

namespace radfmm {
namespace {

namespace fs = std::filesystem;

// A folder of this process: ctest -j runs test binaries side by side.
fs::path tempDir(const std::string& name) {
  return fs::temp_directory_path() / (name + "_" + std::to_string(getpid()));
}

// A results folder of this process with an empty runs/ in it.
fs::path freshRunsDir(const std::string& name) {
  const fs::path dir = tempDir(name);
  fs::remove_all(dir);
  fs::create_directories(dir / "runs");
  return dir;
}

std::string experiment(const std::string& body) {
  return R"({"format": "radfmm-experiment", "version": 1, "name": "t", )" + body + "}";
}

// Stores a direct run of c as the runner would (runs/KEY.json): median t,
// and `timing` (quartiles, log error, rounds) over the defaults of one
// value t.
void storeRun(const fs::path& runs, const RunConfig& c, double t, const nlohmann::json& timing) {
  nlohmann::json result = {{"n_reached", c.n}, {"setup_seconds", 0.0}, {"apply_median_seconds", t},
                           {"apply_q1_seconds", t}, {"apply_q3_seconds", t}, {"apply_seconds", {t}},
                           {"stages", nlohmann::json::object()},
                           {"error", {{"reference", "direct"}, {"all", {{"max_abs", 0.0}}}}},
                           {"parameters", nlohmann::json::object()}, {"setup_bytes", 0}};
  result.update(timing);
  const nlohmann::json run = {
      {"status", "ok"},
      {"config", toJson(c)},
      {"provenance", {{"git_commit", "abc"}, {"git_dirty", false}, {"date", "d"}}},
      {"result", result}};
  std::ofstream(runs / (configKey(c) + ".json")) << run.dump();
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

// mlfmm's keys multiply mlfmm's runs only, as the box keys multiply only
// the box methods', and each run carries its values (in its identity too).
TEST(ExperimentFile, MlfmmParametersMultiplyOnlyMlfmm) {
  const ExperimentSpec spec = parseExperiment(
      experiment(R"("scenes": ["a"], "n": [1000], "methods": ["slfmm", "mlfmm"],
                    "parameters": {"proxies": [20, 40], "leaf_size": [32, 64],
                                   "mixed_tol": [0, 1e-4]})"),
      "t.json");
  std::set<std::pair<int, double>> mlfmm;
  std::set<std::string> keys;
  size_t slfmm = 0;
  for (const auto& c : spec.configs) {
    keys.insert(configKey(c));
    if (c.method.method == "slfmm") ++slfmm;
    if (c.method.method == "mlfmm") mlfmm.insert({c.method.mlfmm.leafSize, c.method.mlfmm.mixedTolerance});
  }
  EXPECT_EQ(slfmm, 2u);  // P only
  EXPECT_EQ(mlfmm, (std::set<std::pair<int, double>>{{32, 0.0}, {32, 1e-4}, {64, 0.0}, {64, 1e-4}}));
  EXPECT_EQ(spec.configs.size(), 6u);
  EXPECT_EQ(keys.size(), 6u);  // every configuration its own stored run
}

// m2l is an axis of mlfmm: per-offset (the default, at the default
// tolerance) and on-the-fly are two configurations with their mode in key,
// label and options; a bad mode is refused, naming the field.
TEST(ExperimentFile, M2lIsAnAxisOfMlfmm) {
  const ExperimentSpec spec = parseExperiment(
      experiment(R"("scenes": ["b"], "n": [1000], "methods": ["mlfmm"], "parameters": {"m2l": ["per-offset", "on-the-fly"]})"),
      "t.json");
  ASSERT_EQ(spec.configs.size(), 2u);
  const RunConfig& perOffset = spec.configs[0];
  const RunConfig& onTheFly = spec.configs[1];
  EXPECT_STREQ(m2lModeName(perOffset.method.mlfmm), "per-offset");
  EXPECT_EQ(perOffset.method.mlfmm.m2lRankTolerance, kDefaultM2lRankTolerance);
  EXPECT_STREQ(m2lModeName(onTheFly.method.mlfmm), "on-the-fly");
  // Every field of the mode reset to MlfmmOptions{}'s, not only the name's
  const MlfmmOptions own;
  EXPECT_EQ(onTheFly.method.mlfmm.sharedCube, own.sharedCube);
  EXPECT_EQ(onTheFly.method.mlfmm.m2lBySymmetry, own.m2lBySymmetry);
  EXPECT_EQ(onTheFly.method.mlfmm.m2lCostShare, own.m2lCostShare);
  EXPECT_EQ(onTheFly.method.mlfmm.m2lRankTolerance, own.m2lRankTolerance);
  EXPECT_NE(configKey(perOffset), configKey(onTheFly));
  EXPECT_NE(configLabel(perOffset).find("m2l=per-offset"), std::string::npos) << configLabel(perOffset);
  EXPECT_NE(configLabel(onTheFly).find("m2l=on-the-fly"), std::string::npos) << configLabel(onTheFly);
  // Without the key every mlfmm run is the tool's default
  const ExperimentSpec plain =
      parseExperiment(experiment(R"("scenes": ["b"], "n": [1000], "methods": ["mlfmm"])"), "t.json");
  ASSERT_EQ(plain.configs.size(), 1u);
  EXPECT_EQ(configKey(plain.configs[0]), configKey(perOffset));
  try {
    parseExperiment(experiment(R"("scenes": ["b"], "n": [1000], "methods": ["mlfmm"], "parameters": {"m2l": ["dense"]})"),
                    "t.json");
    ADD_FAILURE() << "a bad m2l mode was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("parameters.m2l"), std::string::npos) << e.what();
  }
}

// band is an axis of mlfmm under the polygon rule's band: carry and sum
// are two configurations, each naming its model in key and label; the
// point rule's mlfmm has no band, so its key is that of before; a band
// where there is none is refused, naming the field.
TEST(ExperimentFile, BandIsAnAxisOfMlfmmUnderTheBand) {
  const ExperimentSpec both = parseExperiment(
      experiment(R"("scenes": ["b"], "n": [1000], "methods": ["mlfmm", "slfmm"],
                    "parameters": {"band": ["carry", "sum"]})"),
      "t.json");
  std::set<std::string> mlfmmKeys;
  std::set<std::string> labels;
  int slfmm = 0;
  for (const auto& c : both.configs) {
    if (c.method.method != "mlfmm") {
      ++slfmm;
      continue;
    }
    mlfmmKeys.insert(configKey(c));
    labels.insert(configLabel(c));
  }
  EXPECT_EQ(slfmm, 1) << "the box methods ignore it";
  EXPECT_EQ(mlfmmKeys.size(), 2u);
  ASSERT_EQ(labels.size(), 2u);
  EXPECT_NE(labels.begin()->find("band="), std::string::npos) << *labels.begin();
  const ExperimentSpec point = parseExperiment(
      experiment(R"("scenes": ["b"], "n": [1000], "methods": ["mlfmm"], "parameters": {"form_factor": ["point"]})"),
      "t.json");
  ASSERT_EQ(point.configs.size(), 1u);
  EXPECT_EQ(toJson(point.configs.front()).count("band"), 0u) << "no band under the point rule";
  try {
    parseExperiment(experiment(R"("scenes": ["b"], "n": [10], "methods": ["mlfmm"],
                                  "parameters": {"band": ["sum"], "far_rule": ["moment"]})"),
                    "t.json");
    ADD_FAILURE() << "accepted --band with the moment far rule";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("parameters.band"), std::string::npos) << e.what();
  }
}

// far_rule is an axis of its own; the point rule's configurations keep the
// identity they had before the key existed (their stored runs stay theirs),
// and "moment" is refused where it cannot run, naming the field.
TEST(ExperimentFile, FarRuleIsAnAxisAndKeepsThePointRulesKeys) {
  const ExperimentSpec both = parseExperiment(
      experiment(R"("scenes": ["a"], "n": [1000], "methods": ["direct", "mlfmm"],
                    "parameters": {"far_rule": ["point", "moment"]})"),
      "t.json");
  const ExperimentSpec without =
      parseExperiment(experiment(R"("scenes": ["a"], "n": [1000], "methods": ["direct", "mlfmm"])"), "t.json");
  ASSERT_EQ(both.configs.size(), 4u);
  ASSERT_EQ(without.configs.size(), 2u);
  std::set<std::string> pointKeys, momentKeys, oldKeys;
  for (const auto& c : both.configs) {
    (momentBase(c.method.formFactor) ? momentKeys : pointKeys).insert(configKey(c));
    if (momentBase(c.method.formFactor)) {
      EXPECT_NE(configLabel(c).find("far=moment"), std::string::npos) << configLabel(c);
    }
  }
  for (const auto& c : without.configs) oldKeys.insert(configKey(c));
  EXPECT_EQ(pointKeys, oldKeys);
  EXPECT_EQ(momentKeys.size(), 2u);
  for (const char* bad : {R"("methods": ["slfmm"], "parameters": {"far_rule": ["moment"]})",
                          R"("methods": ["mlfmm"], "parameters": {"far_rule": ["moment"], "form_factor": ["point"]})",
                          R"("methods": ["mlfmm"], "parameters": {"far_rule": ["moment"], "polygon_threshold": [4]})"}) {
    try {
      parseExperiment(experiment(std::string(R"("scenes": ["a"], "n": [10], )") + bad), "t.json");
      ADD_FAILURE() << "accepted: " << bad;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("parameters.far_rule"), std::string::npos) << e.what();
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
  // mlfmm's values are checked as solve's options, before any run
  EXPECT_NE(message(experiment(R"("scenes": ["a"], "n": [10], "methods": ["mlfmm"],
                                  "parameters": {"order": [5, 11]})"))
                .find("parameters.order: --order 11: must be an integer in [1, 10]"),
            std::string::npos);
  EXPECT_NE(message(experiment(R"("scenes": ["a"], "n": [10], "methods": ["mlfmm"],
                                  "parameters": {"mixed_tol": [1]})"))
                .find("--mixed-tol 1: must be in [0, 1)"),
            std::string::npos);
  EXPECT_NE(message(experiment(R"("scenes": ["a"], "n": [10], "methods": ["mlfmm"],
                                  "parameters": {"leaf_size": [0]})"))
                .find("parameters.leaf_size[0]: must be >= 1"),
            std::string::npos);
  EXPECT_NE(message(experiment(R"("scenes": ["a"], "n": [10], "methods": ["direct"], "timing_rounds": 0)"))
                .find("timing_rounds: must be in [1, 20]"),
            std::string::npos);
}

TEST(Runner, StoresReusesAndSurvivesAFailure) {
  const fs::path dir = tempDir("radfmm_runner_test");
  fs::remove_all(dir);
  // "nowhere" has no scene file: its configurations fail, the others run.
  const ExperimentSpec spec = parseExperiment(
      experiment(R"("scenes": ["a", "nowhere"], "n": [500, 900], "methods": ["direct", "pre-fmm-s"],
                    "direct_max_n": 600, "sample_error": 20, "converged_max_n": 600,
                    "timed_applies": 4)"),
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
               n = t.column("n_requested"), method = t.column("method"),
               timed = t.column("timed_applies"), q1 = t.column("apply_q1_s"),
               median = t.column("apply_median_s"), q3 = t.column("apply_q3_s"),
               convMax = t.column("conv_max_abs"), convIts = t.column("conv_iterations"),
               maxAbs = t.column("max_abs"), load = t.column("load1_before"),
               directSum = t.column("direct_sum");
  for (const auto& r : t.rows) {
    if (r[scene] == "nowhere") {
      EXPECT_NE(r[status], "ok");
    } else if (r[method] == "direct" && r[n] == "900") {
      EXPECT_EQ(r[status], "extrapolated");
      EXPECT_EQ(r[extrapolated], "1");
    } else {
      EXPECT_EQ(r[status], "ok");
      EXPECT_EQ(r[reference], r[n] == "900" ? "sampled-apply" : "direct");
      // 3 iterations, the first the warm-up: 2 timed, 2 more to make 4
      // (or 4 again when the machine was loaded)
      EXPECT_EQ(r[timed], "4");
      EXPECT_LE(std::stod(r[q1]), std::stod(r[median]));
      EXPECT_LE(std::stod(r[median]), std::stod(r[q3]));
      EXPECT_FALSE(r[load].empty());
      // Converged errors up to converged_max_n only; direct in float
      // against double converged is at float rounding (1e-6 of R ~ 1)
      EXPECT_EQ(r[convMax].empty(), r[n] == "900");
      if (r[n] == "500") {
        EXPECT_GT(std::stoi(r[convIts]), 3);
        if (r[method] == "direct") {
          EXPECT_LT(std::stod(r[convMax]), 1e-5);
        } else {
          // A fast method's converged error is of the size of its 3-iteration one
          EXPECT_LT(std::stod(r[convMax]), 10 * std::stod(r[maxAbs]) + 1e-6);
        }
      }
      EXPECT_EQ(r[directSum].empty(), r[method] == "direct");
    }
  }
  // Same commit: the successful runs are reused, the failed ones retried.
  const RunnerReport second = runExperiment(spec, options);
  EXPECT_EQ(second.reused, 3);
  EXPECT_EQ(second.ran, 3);
  fs::remove_all(dir);
}

TEST(ExperimentFile, MethodMaxNDropsTheLargerSizesOfThatMethod) {
  const ExperimentSpec spec = parseExperiment(
      experiment(R"("scenes": ["a"], "n": [1000, 2000, 4000], "methods": ["direct", "slfmm"],
                    "method_max_n": {"slfmm": 2000})"),
      "t.json");
  EXPECT_EQ(spec.configs.size(), 3u + 2u);
  for (const auto& c : spec.configs) EXPECT_TRUE(c.method.method == "direct" || c.n <= 2000);
  EXPECT_THROW(parseExperiment(experiment(R"("scenes": ["a"], "n": [10], "methods": ["direct"],
                                             "method_max_n": {"slfmm": 5})"),
                               "t.json"),
               InputError);
}

TEST(ExperimentFile, MethodMaxNPerSceneLimitsOnlyTheScenesNamed) {
  // mlfmm to 2000 on a, unlimited on b (left out); direct on both at every N
  const ExperimentSpec spec = parseExperiment(
      experiment(R"("scenes": ["a", "b"], "n": [1000, 2000, 4000], "methods": ["direct", "mlfmm"],
                    "method_max_n": {"mlfmm": {"a": 2000}})"),
      "t.json");
  EXPECT_EQ(spec.configs.size(), 6u + 2u + 3u);
  for (const auto& c : spec.configs) {
    EXPECT_TRUE(c.method.method == "direct" || c.scene == "b" || c.n <= 2000) << c.scene << " " << c.n;
  }
  // A scene the file does not run is refused, naming it
  try {
    parseExperiment(experiment(R"("scenes": ["a"], "n": [10], "methods": ["mlfmm"],
                                  "method_max_n": {"mlfmm": {"c": 5}})"),
                    "t.json");
    ADD_FAILURE() << "a limit for scene c, which the file does not run, was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("'c' is not one of this file's scenes"), std::string::npos) << e.what();
  }
}

TEST(Summary, ExtrapolatesDirectAsTheSquareOfN) {
  // A stored direct run at N0 = 1000 with median 10 ms and quartiles 9 and
  // 12 ms: at N = 3000 the summary gives 9x each, marked extrapolated; the
  // largest measured run (not the first) is the one extrapolated from.
  const fs::path dir = freshRunsDir("radfmm_summary_test");
  const ExperimentSpec spec = parseExperiment(
      experiment(R"("scenes": ["a"], "n": [500, 1000, 3000], "methods": ["direct"],
                    "direct_max_n": 1000)"),
      "t.json");
  ASSERT_EQ(spec.configs.size(), 3u);
  const auto store = [&](const RunConfig& c, double median) {
    storeRun(dir / "runs", c, median,
             {{"apply_q1_seconds", 0.9 * median}, {"apply_q3_seconds", 1.2 * median}});
  };
  store(spec.configs[0], 0.001);
  store(spec.configs[1], 0.010);
  writeSummary(spec, spec.configs, dir / "runs", dir / "summary.csv");
  const CsvTable t = readCsvTable(dir / "summary.csv");
  ASSERT_EQ(t.rows.size(), 3u);
  const auto& r = t.rows[2];
  EXPECT_EQ(r[t.column("status")], "extrapolated");
  EXPECT_EQ(r[t.column("extrapolated")], "1");
  // Rounded to 6 digits by the summary
  EXPECT_NEAR(std::stod(r[t.column("apply_median_s")]), 0.090, 1e-9);
  EXPECT_NEAR(std::stod(r[t.column("apply_q1_s")]), 0.081, 1e-9);
  EXPECT_NEAR(std::stod(r[t.column("apply_q3_s")]), 0.108, 1e-9);
  EXPECT_EQ(r[t.column("commit")], "abc");
  fs::remove_all(dir);
}

TEST(Summary, AnExtrapolatedIntervalHoldsTheErrorOfTheAssumedSquare) {
  // Direct measured at 1000..8000 as exactly c N^2.2, each log time known to
  // 1%: extrapolated to 16,000 as the square of N from 8,000, its interval
  // must hold the 2.2 the data show, so the log half-width grows from the
  // repeat's 1.96 sqrt(2) 0.01 by ln(16000 / 8000) (|2.2 - 2| + h) in
  // quadrature, h the fitted exponent's 95% half-width.
  const fs::path dir = freshRunsDir("radfmm_summary_extrapolation_test");
  const ExperimentSpec spec = parseExperiment(
      experiment(R"("scenes": ["a"], "n": [1000, 2000, 4000, 8000, 16000], "methods": ["direct"],
                    "direct_max_n": 8000)"),
      "t.json");
  ASSERT_EQ(spec.configs.size(), 5u);
  std::vector<double> x, y;
  for (size_t k = 0; k < 4; ++k) {
    const RunConfig& c = spec.configs[k];
    const double t = 1e-9 * std::pow(static_cast<double>(c.n), 2.2);
    x.push_back(static_cast<double>(c.n));
    y.push_back(t);
    storeRun(dir / "runs", c, t, {{"apply_log_error", 0.01}, {"timing_rounds", 1}});
  }
  writeSummary(spec, spec.configs, dir / "runs", dir / "summary.csv");
  const CsvTable t = readCsvTable(dir / "summary.csv");
  const auto& r = t.rows[4];
  ASSERT_EQ(r[t.column("status")], "extrapolated");
  const double median = y[3] * 4.0;
  EXPECT_NEAR(std::stod(r[t.column("apply_median_s")]), median, 1e-5 * median);
  const PowerLawFit fit = fitPowerLaw(x, y, std::vector<double>(4, 0.01));
  ASSERT_NEAR(fit.exponent, 2.2, 1e-9);
  const double half = std::hypot(1.96 * std::sqrt(2.0) * 0.01, std::log(2.0) * (0.2 + fit.halfWidth95));
  // Rounded to 6 digits by the summary
  EXPECT_NEAR(std::stod(r[t.column("apply_hi_s")]), median * std::exp(half), 1e-5 * median);
  EXPECT_NEAR(std::stod(r[t.column("apply_lo_s")]), median * std::exp(-half), 1e-5 * median);
  // and a measured row keeps the repeat's interval alone
  const auto& m = t.rows[3];
  EXPECT_NEAR(std::stod(m[t.column("apply_hi_s")]), y[3] * std::exp(1.96 * std::sqrt(2.0) * 0.01),
              1e-5 * y[3]);
  fs::remove_all(dir);
}

TEST(Summary, ReportsTheRepeatIntervalOfTheSpreadPooledOverSizes) {
  // Five direct runs of three rounds each, round medians m (0.9, 1, 1.1):
  // 10 degrees of freedom pooled. The last one's own rounds agree exactly,
  // yet its interval and log error are the pool's: its agreement on 2
  // degrees of freedom is luck, not precision.
  const fs::path dir = freshRunsDir("radfmm_summary_pool_test");
  const ExperimentSpec spec = parseExperiment(
      experiment(R"("scenes": ["a"], "n": [1000, 2000, 3000, 4000, 5000], "methods": ["direct"])"),
      "t.json");
  ASSERT_EQ(spec.configs.size(), 5u);
  PooledRoundSpread expected;
  for (size_t k = 0; k < 5; ++k) {
    const double m = 0.001 * static_cast<double>(k + 1);
    const std::vector<double> medians =
        k < 4 ? std::vector<double>{0.9 * m, m, 1.1 * m} : std::vector<double>{m, m, m};
    nlohmann::json rounds = nlohmann::json::array();
    for (double r : medians) rounds.push_back({{"apply_seconds", {r, r, r}}});
    expected.add(medians);
    const CombinedTiming c = combineRounds({{medians[0]}, {medians[1]}, {medians[2]}});
    storeRun(dir / "runs", spec.configs[k], m,
             {{"apply_log_error", c.logError}, {"timing_rounds", 3}, {"rounds", rounds}});
  }
  ASSERT_EQ(expected.dof(), 10);
  writeSummary(spec, spec.configs, dir / "runs", dir / "summary.csv");
  const CsvTable t = readCsvTable(dir / "summary.csv");
  ASSERT_EQ(t.rows.size(), 5u);
  const RepeatInterval want = repeatInterval(0.005, kMinLogError, 3, expected.sd(), expected.tDof());
  const auto& r = t.rows[4];
  // Rounded to 6 digits by the summary
  EXPECT_NEAR(std::stod(r[t.column("apply_log_se")]), want.logError, 1e-6 * want.logError);
  EXPECT_NEAR(std::stod(r[t.column("apply_lo_s")]), want.lo, 1e-6 * want.lo);
  EXPECT_NEAR(std::stod(r[t.column("apply_hi_s")]), want.hi, 1e-6 * want.hi);
  EXPECT_GT(want.hi / want.lo, 1.1);  // the pool's 12% spread (the median of 0.1, 0.1, 0.1, 0.1, 0), not the run's 0%
  EXPECT_EQ(r[t.column("apply_drift_sd")], "");  // no drift given
  // A drift between runs wider than the pool floors every interval; the
  // log error the fits weigh by stays the run's own
  const double drift = 0.2;
  ASSERT_GT(1.96 * drift, studentT975(expected.tDof()) * want.logError);  // wider than the pool's interval
  RunDrift known;
  known.logSd = drift;
  writeSummary(spec, spec.configs, dir / "runs", dir / "summary.csv", known);
  const CsvTable d = readCsvTable(dir / "summary.csv");
  for (const auto& row : d.rows) {
    const double m = std::stod(row[d.column("apply_median_s")]);
    EXPECT_NEAR(std::stod(row[d.column("apply_hi_s")]), m * std::exp(1.96 * std::sqrt(2.0) * drift),
                1e-5 * m);
    EXPECT_NEAR(std::stod(row[d.column("apply_lo_s")]), m * std::exp(-1.96 * std::sqrt(2.0) * drift),
                1e-5 * m);
    EXPECT_EQ(row[d.column("apply_drift_sd")], "0.2");
  }
  EXPECT_EQ(d.rows[4][d.column("apply_log_se")], r[t.column("apply_log_se")]);
  fs::remove_all(dir);
}

TEST(TimingStats, QuartilesAndLoad) {
  // Type-7 quantiles of 1..5: 2, 3, 4; of 1..4: 1.75, 2.5, 3.25.
  const Quartiles a = quartiles({5, 1, 4, 2, 3});
  EXPECT_DOUBLE_EQ(a.q1, 2.0);
  EXPECT_DOUBLE_EQ(a.median, 3.0);
  EXPECT_DOUBLE_EQ(a.q3, 4.0);
  const Quartiles b = quartiles({4, 3, 2, 1});
  EXPECT_DOUBLE_EQ(b.q1, 1.75);
  EXPECT_DOUBLE_EQ(b.median, 2.5);
  EXPECT_DOUBLE_EQ(b.q3, 3.25);
  // Runnable counts include the sampling thread: 3 and 2 are 2 and 1 others,
  // 1.5 on average: more than half of 2 cores, not of 4.
  const std::vector<LoadSample> samples = {{1.0, 3}, {1.0, 2}};
  EXPECT_DOUBLE_EQ(otherRunnable(samples), 1.5);
  EXPECT_TRUE(loaded(samples, 2));
  // One of those tasks this job's own (another MPI rank): 0.5 others, not more than half
  EXPECT_FALSE(loaded(samples, 2, 1.0));
  EXPECT_FALSE(loaded(samples, 4));
  // Unreadable samples do not count
  EXPECT_DOUBLE_EQ(otherRunnable({{NAN, 0}}), 0.0);
}

TEST(TimingStats, RoundsWidenTheIntervalToTheirSpread) {
  // Three rounds whose applies agree within each round but not between
  // them (the drift between passes over a sweep): medians 1, 1.5, 2.
  const CombinedTiming c = combineRounds({{1.0, 1.0, 1.0}, {2.0, 2.0, 2.0}, {1.5, 1.5, 1.5}});
  EXPECT_EQ(c.rounds, 3);
  EXPECT_EQ(c.applies, 9);
  EXPECT_DOUBLE_EQ(c.median, 1.5);
  EXPECT_DOUBLE_EQ(c.lo, 1.0);
  EXPECT_DOUBLE_EQ(c.hi, 2.0);
  // Between rounds: sd of log(1, 1.5, 2) over sqrt(3), times 1.2 (a
  // median's error over a mean's); the pooled quartiles 1 and 2 over 9
  // applies give 1.253 * log(2) / 1.349 / 3 = 0.215, less than that.
  const double m = (std::log(1.0) + std::log(1.5) + std::log(2.0)) / 3;
  const double sd = std::sqrt((std::pow(std::log(1.0) - m, 2) + std::pow(std::log(1.5) - m, 2) +
                               std::pow(std::log(2.0) - m, 2)) / 2);
  EXPECT_NEAR(c.logError, 1.2 * sd / std::sqrt(3.0), 1e-12);
  // The rounds' range inside the applies' quartiles: the quartiles stand.
  const CombinedTiming w = combineRounds({{1.0, 2.0, 3.0, 4.0, 5.0}, {2.0, 3.0, 4.0}});
  EXPECT_DOUBLE_EQ(w.median, 3.0);
  EXPECT_DOUBLE_EQ(w.lo, 2.0);  // pooled 1,2,2,3,3,4,4,5: q1 = 2, q3 = 4
  EXPECT_DOUBLE_EQ(w.hi, 4.0);
  // One round: its quartiles and median; identical applies still get the 1% floor.
  const CombinedTiming one = combineRounds({{5.0, 1.0, 4.0, 2.0, 3.0}});
  EXPECT_DOUBLE_EQ(one.median, 3.0);
  EXPECT_DOUBLE_EQ(one.lo, 2.0);
  EXPECT_DOUBLE_EQ(one.hi, 4.0);
  EXPECT_DOUBLE_EQ(combineRounds({{1.0, 1.0, 1.0}}).logError, kMinLogError);
  EXPECT_THROW(combineRounds({}), std::invalid_argument);
  EXPECT_THROW(combineRounds({{1.0}, {}}), std::invalid_argument);
}

TEST(TimingStats, EachRoundVisitsEveryItemInItsOwnOrder) {
  const std::vector<size_t> first = roundOrder(8, 1), second = roundOrder(8, 2),
                            third = roundOrder(8, 3);
  // Expected orders built without a braced list inside the macro: GCC 12's
  // ASan build (make test-sanitize) crashed copying one there
  std::vector<size_t> ascending(8);
  std::iota(ascending.begin(), ascending.end(), size_t{0});
  const std::vector<size_t> descending(ascending.rbegin(), ascending.rend());
  EXPECT_EQ(first, ascending);
  EXPECT_EQ(second, descending);
  // A permutation, neither ascending nor descending, and the same every time
  std::vector<size_t> sorted = third;
  std::sort(sorted.begin(), sorted.end());
  EXPECT_EQ(sorted, first);
  EXPECT_NE(third, first);
  EXPECT_NE(third, second);
  EXPECT_EQ(third, roundOrder(8, 3));
  EXPECT_NE(roundOrder(8, 5), third);
  EXPECT_NE(roundOrder(8, 4), second);  // not the reversed order again
}

TEST(Runner, TimingRoundsAreStoredCombinedAndRequiredForReuse) {
  const fs::path dir = tempDir("radfmm_runner_rounds_test");
  fs::remove_all(dir);
  const auto spec = [](int rounds) {
    return parseExperiment(experiment(R"("scenes": ["a"], "n": [300, 500], "methods": ["direct", "slfmm"],
                                         "direct_max_n": 1000, "timed_applies": 3, "timing_rounds": )" +
                                      std::to_string(rounds)),
                           "t.json");
  };
  const RunnerOptions options{.results = dir, .scenes = fs::path(RADFMM_SOURCE_DIR) / "scenes"};
  const RunnerReport first = runExperiment(spec(2), options);
  EXPECT_EQ(first.ran, 4);
  EXPECT_EQ(first.failed, 0);
  const CsvTable t = readCsvTable(first.summary);
  ASSERT_EQ(t.rows.size(), 4u);
  for (const auto& r : t.rows) {
    EXPECT_EQ(r[t.column("status")], "ok");
    EXPECT_EQ(r[t.column("timing_rounds")], "2");
    // 3 timed applies in each round (or again 3 when a round was loaded)
    EXPECT_EQ(r[t.column("timed_applies")], "6");
    const double lo = std::stod(r[t.column("apply_lo_s")]),
                 median = std::stod(r[t.column("apply_median_s")]),
                 hi = std::stod(r[t.column("apply_hi_s")]),
                 q1 = std::stod(r[t.column("apply_q1_s")]),
                 q3 = std::stod(r[t.column("apply_q3_s")]);
    // True by construction of combineRounds: these catch the summary's
    // columns mixed up, not the statistics (TimingStats tests check those)
    EXPECT_LE(lo, q1);
    EXPECT_LE(lo, median);
    EXPECT_LE(median, hi);
    EXPECT_GE(hi, q3);
    EXPECT_GE(std::stod(r[t.column("apply_log_se")]), kMinLogError);
  }
  // Stored with both rounds: reused; asked for a third round: run again.
  EXPECT_EQ(runExperiment(spec(2), options).reused, 4);
  const RunnerReport third = runExperiment(spec(3), options);
  EXPECT_EQ(third.reused, 0);
  EXPECT_EQ(third.ran, 4);
  EXPECT_EQ(readCsvTable(third.summary).rows[0][t.column("timing_rounds")], "3");
  fs::remove_all(dir);
}

TEST(PowerLaw, FitRangeIsTheUpperHalfWithAtLeastSixSizes) {
  EXPECT_EQ(fitRangeStart(14), 7u);  // upper half
  EXPECT_EQ(fitRangeStart(13), 6u);  // 7 of 13
  EXPECT_EQ(fitRangeStart(10), 4u);  // 6, more than half
  EXPECT_EQ(fitRangeStart(6), 0u);
  EXPECT_EQ(fitRangeStart(3), 0u);  // all, and then undecided
}

TEST(PowerLaw, VerdictDecidesOnlyWithANarrowIntervalOrAnExclusion) {
  const auto fit = [](double b, double h, int points) {
    PowerLawFit f;
    f.exponent = b;
    f.halfWidth95 = h;
    f.points = points;
    return f;
  };
  EXPECT_EQ(verdict(fit(1.52, 0.05, 6), 1.5), "consistent");
  EXPECT_EQ(verdict(fit(1.52, 0.15, 6), 1.5), "undecided");  // 0.3 wide
  EXPECT_EQ(verdict(fit(1.52, 0.05, 4), 1.5), "undecided");  // too few sizes
  EXPECT_EQ(verdict(fit(2.40, 0.50, 4), 1.5), "steeper");     // wide, but excludes 1.5
  EXPECT_EQ(verdict(fit(1.20, 0.05, 6), 4.0 / 3.0), "shallower");
}

TEST(PowerLaw, WeightsFollowTheMeasuredSpread) {
  // Six points on t = N^1.5, the last one 30% high. With equal weights it
  // pulls the exponent up; with a spread ten times the others' it hardly does.
  const std::vector<double> x = {1e3, 2e3, 4e3, 8e3, 16e3, 32e3};
  std::vector<double> y;
  for (double v : x) y.push_back(std::pow(v, 1.5));
  y.back() *= 1.3;
  const PowerLawFit even = fitPowerLaw(x, y);
  const PowerLawFit weighted = fitPowerLaw(x, y, {0.01, 0.01, 0.01, 0.01, 0.01, 0.1});
  EXPECT_GT(even.exponent - 1.5, 0.04);  // 0.3 / (log 2 * ...) spread over the fit
  EXPECT_LT(std::abs(weighted.exponent - 1.5), 0.5 * (even.exponent - 1.5));
  // The standard error of a log-median from quartiles: IQR 1.349 sigma,
  // 1.253 sigma / sqrt(n); floored at 1%; unknown (NaN) from one value
  EXPECT_NEAR(logMedianError(1.0, std::exp(1.349), 4), 1.253 / 2.0, 1e-12);
  EXPECT_DOUBLE_EQ(logMedianError(1.0, 1.0, 5), kMinLogError);
  EXPECT_TRUE(std::isnan(logMedianError(1.0, 2.0, 1)));
  // A point of unknown spread weighs as the least certain known one, not as
  // the most certain: the off point with NaN pulls as it does with 0.1.
  const PowerLawFit unknown = fitPowerLaw(x, y, {0.01, 0.01, 0.01, 0.01, 0.1, NAN});
  const PowerLawFit asLargest = fitPowerLaw(x, y, {0.01, 0.01, 0.01, 0.01, 0.1, 0.1});
  EXPECT_DOUBLE_EQ(unknown.exponent, asLargest.exponent);
  EXPECT_LT(std::abs(unknown.exponent - 1.5), 0.5 * (even.exponent - 1.5));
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
  // Beyond the table, Cornish-Fisher: t(31) = 2.0395, t(60) = 2.0003,
  // t(120) = 1.9799 (scipy.stats.t.ppf(0.975, v)), within 1e-4; the step
  // from the table's last entry is the true one (2.0423 -> 2.0395)
  EXPECT_NEAR(studentT975(31), 2.0395, 1e-4);
  EXPECT_NEAR(studentT975(60), 2.0003, 1e-4);
  EXPECT_NEAR(studentT975(120), 1.9799, 1e-4);
  EXPECT_LT(studentT975(31), studentT975(30));
  EXPECT_GT(studentT975(31), 2.03);
}

TEST(RepeatInterval, PoolsTheRoundSpreadOverConfigurations) {
  // Four configurations of three rounds each, log medians m + (-d, 0, +d):
  // each has variance d^2 on 2 degrees of freedom. The pool is the median
  // of d^2 / c, c = chiSquareMedianOverDof(2) (the median of chi^2_2 / 2:
  // ln 2 exactly, 0.702 by the approximation), here the mean of the middle
  // two; fewer than kMinPooledDof (8) degrees of freedom give no pooled sd.
  PooledRoundSpread spread;
  const std::vector<double> d = {0.02, 0.04, 0.06, 0.08};
  for (size_t k = 0; k < d.size(); ++k) {
    const double m = std::log(0.001 * static_cast<double>(k + 1));  // any scale: logs only
    spread.add({std::exp(m - d[k]), std::exp(m), std::exp(m + d[k])});
    if (k < 3) {
      EXPECT_EQ(spread.sd(), 0.0) << "only " << spread.dof() << " degrees of freedom";
    }
  }
  EXPECT_EQ(spread.dof(), 8);
  EXPECT_EQ(spread.tDof(), 4);  // half: a median of variances is half as efficient as their mean
  const double c = chiSquareMedianOverDof(2);
  EXPECT_NEAR(c, std::log(2.0), 0.014 * std::log(2.0));  // the approximation's stated accuracy
  const double middle = std::sqrt((0.04 * 0.04 + 0.06 * 0.06) / 2.0 / c);
  EXPECT_NEAR(spread.sd(), middle, 1e-12);
  spread.add({0.5});  // one round: nothing to pool
  EXPECT_EQ(spread.dof(), 8);
  // A failed timer's zero or NaN median is left out, not a NaN pool
  spread.add({0.0, 0.01, 0.02});
  spread.add({0.01, std::nan(""), 0.02});
  EXPECT_EQ(spread.dof(), 8);
  EXPECT_NEAR(spread.sd(), middle, 1e-12);
  // A disturbed configuration (one round twice the others: log spread
  // 0.4) moves the median to the next variance, d = 0.06, where the mean
  // of the variances (the pool before) would give sd 0.19 instead of 0.07
  // (the case of 9d75839's A slfmm: 0.146 against 0.015)
  spread.add({0.001, 0.001, 0.002});
  EXPECT_EQ(spread.dof(), 10);
  EXPECT_NEAR(spread.sd(), 0.06 / std::sqrt(c), 1e-12);
  EXPECT_EQ(spread.tDof(), 5);
}

TEST(RepeatInterval, PoolsTwoRoundConfigurationsOnOneDegreeOfFreedom) {
  // Two rounds each, log medians m +- d/2: variance d^2 / 2 on 1 degree
  // of freedom, normalised by chiSquareMedianOverDof(1) (0.455 exactly,
  // 0.470 by the approximation: a c of 2 degrees, 0.702, would be 49% off).
  // Eight of them: the median of 0.01 .. 0.08 is the mean of the middle
  // two; t takes 0.37 of the 8 degrees of freedom (the median's
  // efficiency at 1), not half.
  PooledRoundSpread spread;
  std::vector<double> normalised;
  const double c1 = chiSquareMedianOverDof(1);
  EXPECT_NEAR(c1, 0.4549, 0.035 * 0.4549);  // the stated accuracy at 1 degree
  for (int k = 1; k <= 8; ++k) {
    const double d = 0.01 * k;
    spread.add({std::exp(-d / 2.0), std::exp(d / 2.0)});
    normalised.push_back(d * d / 2.0 / c1);
  }
  EXPECT_EQ(spread.dof(), 8);
  EXPECT_NEAR(spread.sd(), std::sqrt((normalised[3] + normalised[4]) / 2.0), 1e-12);
  EXPECT_EQ(spread.tDof(), 2);  // 8 x 0.37 = 2.96, rounded down
  // One three-round configuration adds its half of 2
  spread.add({1.0, 1.1, 1.2});
  EXPECT_EQ(spread.dof(), 10);
  EXPECT_EQ(spread.tDof(), 3);  // 2.96 + 1
}

TEST(RepeatInterval, IsAPredictionIntervalForARepeatRunsMedian) {
  // Three rounds, pooled sd 0.07 on 20 degrees of freedom: the median's
  // standard error is 1.2 * 0.07 / sqrt(3) (a median's over a mean's); a
  // repeat's median differs by sqrt(2) of that, so the 95% interval is
  // exp(+-t sqrt(2) se), t = 2.086 (Student's, 20 degrees of freedom).
  const double se = 1.2 * 0.07 / std::sqrt(3.0);
  const RepeatInterval pooled = repeatInterval(2.0, 0.01, 3, 0.07, 20);
  EXPECT_NEAR(pooled.logError, se, 1e-12);
  EXPECT_NEAR(pooled.lo, 2.0 * std::exp(-2.086 * std::sqrt(2.0) * se), 1e-12);
  EXPECT_NEAR(pooled.hi, 2.0 * std::exp(2.086 * std::sqrt(2.0) * se), 1e-12);
  // A configuration noisier than the pool keeps its own error
  EXPECT_DOUBLE_EQ(repeatInterval(2.0, 0.2, 3, 0.07, 20).logError, 0.2);
  // No pool (sd 0): its own error alone, the normal's quantile; two
  // rounds: no median factor
  const RepeatInterval own = repeatInterval(2.0, 0.01, 3, 0.0, 0);
  EXPECT_DOUBLE_EQ(own.logError, 0.01);
  EXPECT_NEAR(own.hi, 2.0 * std::exp(1.96 * std::sqrt(2.0) * 0.01), 1e-12);
  EXPECT_NEAR(repeatInterval(2.0, 0.0, 2, 0.07, 20).logError, 0.07 / std::sqrt(2.0), 1e-12);
  // The round medians of a stored result
  const nlohmann::json result = {
      {"rounds", {{{"apply_seconds", {3.0, 1.0, 2.0}}}, {{"apply_seconds", {5.0, 4.0}}}}}};
  EXPECT_EQ(roundMedians(result), (std::vector<double>{2.0, 4.5}));
  EXPECT_TRUE(roundMedians(nlohmann::json::object()).empty());
}

TEST(PowerLaw, ResidualsThatRejectOnePowerLawMakeItCurved) {
  // chi^2 quantiles (any statistics table): 3.841 (1), 9.488 (4), 18.307 (10);
  // Wilson-Hilferty is within 3% at 1 degree of freedom and 1% from 3.
  EXPECT_NEAR(chiSquare95(1), 3.841, 0.03 * 3.841);
  EXPECT_NEAR(chiSquare95(4), 9.488, 0.01 * 9.488);
  EXPECT_NEAR(chiSquare95(10), 18.307, 0.01 * 18.307);
  // Six sizes with a bend: slope 1 then 2, each point known to 1%. The
  // fitted interval includes 1.5 but no one exponent fits: curved, not
  // consistent or undecided.
  const std::vector<double> x = {1e3, 2e3, 4e3, 8e3, 16e3, 32e3};
  std::vector<double> y = {1.0, 2.0, 4.0, 16.0, 64.0, 256.0};
  const std::vector<double> se(6, 0.01);
  const PowerLawFit bent = fitPowerLaw(x, y, se);
  EXPECT_TRUE(powerLawRejected(bent)) << "chi2 " << bent.chi2;
  EXPECT_LT(bent.exponent - bent.halfWidth95, 1.5);  // not excluded ...
  EXPECT_EQ(verdict(bent, 1.5), "curved");          // ... yet decided
  // The same series scattered within its errors (+-1%) is not rejected
  for (size_t k = 0; k < x.size(); ++k) y[k] = std::pow(x[k], 1.5) * (k % 2 ? 1.01 : 0.99);
  const PowerLawFit straight = fitPowerLaw(x, y, se);
  EXPECT_FALSE(powerLawRejected(straight)) << "chi2 " << straight.chi2;
  EXPECT_EQ(verdict(straight, 1.5), "consistent");
  // Residuals smaller than the errors (an exact power law, chi^2 = 0) keep
  // the errors' width: t(4) sqrt(1 / sxx), sxx the weighted spread of log N
  for (size_t k = 0; k < x.size(); ++k) y[k] = std::pow(x[k], 1.5);
  const PowerLawFit exact = fitPowerLaw(x, y, se);
  double mean = 0.0, sxx = 0.0;
  for (double v : x) mean += std::log(v) / 6.0;
  for (double v : x) sxx += (std::log(v) - mean) * (std::log(v) - mean) / (0.01 * 0.01);
  EXPECT_NEAR(exact.halfWidth95, 2.776 / std::sqrt(sxx), 1e-9);
}

}  // namespace
}  // namespace radfmm
