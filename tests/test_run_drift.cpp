// The drift between runs learnt from a past comparison of two runs
// (experiments/run_drift.hpp), and the interval floor it sets.

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "core/error.hpp"
#include "experiments/repeat_interval.hpp"
#include "experiments/run_drift.hpp"

namespace radfmm {
namespace {

namespace fs = std::filesystem;

class RunDriftFile : public ::testing::Test {
 protected:
  // A folder of this process: ctest -j runs test binaries side by side
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("radfmm_run_drift_" + std::to_string(getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  // A comparison with the given log ratios (compare_runs.awk's columns, trimmed)
  fs::path write(const std::vector<std::string>& ratios) {
    std::ofstream out(dir_ / "summary.csv");
    out << "scene,n_requested,method,log_ratio\n";
    for (size_t k = 0; k < ratios.size(); ++k) out << "a," << 1000 + k << ",direct," << ratios[k] << "\n";
    return dir_ / "summary.csv";
  }

  fs::path dir_;
};

TEST_F(RunDriftFile, IsTheRootMeanSquareLogRatioOverRootTwo) {
  // 20 ratios of +-0.1 and 4 of +0.3: mean r^2 = (20 * 0.01 + 4 * 0.09) / 24,
  // and each run is sd = sqrt(mean r^2 / 2) from where repeats put it. The
  // mean shift (+0.05 here) stays in: it is part of how far runs differ.
  std::vector<std::string> ratios;
  for (int k = 0; k < 20; ++k) ratios.push_back(k % 2 ? "0.1000" : "-0.1000");
  for (int k = 0; k < 4; ++k) ratios.push_back("0.3");
  const fs::path file = write(ratios);
  std::ofstream(dir_ / "commit.txt") << "704efff1423c\n";
  const RunDrift drift = readRunDrift(file);
  EXPECT_NEAR(drift.logSd, std::sqrt((20 * 0.01 + 4 * 0.09) / 24.0 / 2.0), 1e-12);
  EXPECT_EQ(drift.configurations, 24);
  EXPECT_EQ(drift.commit, "704efff1423c");
  EXPECT_EQ(drift.source, file.string());
}

TEST_F(RunDriftFile, RefusesWhatItCannotEstimateFrom) {
  const auto message = [](const fs::path& file) {
    try {
      readRunDrift(file);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message(dir_ / "absent.csv").find("absent.csv: cannot open"), std::string::npos);
  std::vector<std::string> ratios(25, "0.01");
  ratios[3] = "x";
  EXPECT_NE(message(write(ratios)).find("summary.csv:5: log_ratio 'x' is not a finite number"),
            std::string::npos);
  ratios[3] = "0.01x";  // a number with trailing text is no number
  EXPECT_NE(message(write(ratios)).find(":5: log_ratio '0.01x'"), std::string::npos);
  ratios[3] = "nan";
  EXPECT_NE(message(write(ratios)).find(":5: log_ratio 'nan'"), std::string::npos);
  EXPECT_NE(message(write(std::vector<std::string>(19, "0.1"))).find("19 compared configurations"),
            std::string::npos);
  std::ofstream(dir_ / "other.csv") << "scene,ratio\na,0.1\n";
  EXPECT_NE(message(dir_ / "other.csv").find("no column 'log_ratio'"), std::string::npos);
}

TEST(RepeatInterval, TheDriftBetweenRunsFloorsTheHalfWidth) {
  // Pooled sd 0.02 over 3 rounds on 20 degrees of freedom: se 1.2 * 0.02 /
  // sqrt(3) = 0.0139, half-width 2.086 * sqrt(2) * se = 0.041. A drift of
  // 0.05 per run floors it at 1.96 * sqrt(2) * 0.05 = 0.139; the log error
  // (what the fits weigh by) stays the run's own.
  const RepeatInterval floored = repeatInterval(2.0, 0.01, 3, 0.02, 20, 0.05);
  EXPECT_NEAR(floored.hi, 2.0 * std::exp(1.96 * std::sqrt(2.0) * 0.05), 1e-12);
  EXPECT_NEAR(floored.lo, 2.0 * std::exp(-1.96 * std::sqrt(2.0) * 0.05), 1e-12);
  EXPECT_NEAR(floored.logError, 1.2 * 0.02 / std::sqrt(3.0), 1e-12);
  // A run noisier than the drift keeps its own interval
  const RepeatInterval own = repeatInterval(2.0, 0.2, 3, 0.02, 20, 0.05);
  EXPECT_NEAR(own.hi, 2.0 * std::exp(2.086 * std::sqrt(2.0) * 0.2), 1e-12);
}

}  // namespace
}  // namespace radfmm
