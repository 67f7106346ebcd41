// A sweep's shard does not wait for a direct reference that another
// process computes while it has other configurations to run (issue 13,
// target: 2 ranks in at most 0.6 of one process's time): it defers the
// configuration, runs the others, and comes back to it.

#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/file.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <thread>

#include "experiments/runner.hpp"
#include "temp_dir.hpp"

namespace radfmm {
namespace {

namespace fs = std::filesystem;

ExperimentSpec sweep(const std::string& sizes) {
  return parseExperiment(R"({"format": "radfmm-experiment", "version": 1, "name": "t",
      "scenes": ["a"], "n": )" + sizes + R"(, "methods": ["slfmm"], "iterations": 2,
      "timed_applies": 1, "converged_max_n": 0})",
                         "t.json");
}

bool anyRun(const fs::path& runs) {
  std::error_code none;
  for (const auto& e : fs::directory_iterator(runs, none)) {
    if (e.path().extension() == ".json") return true;
  }
  return false;
}

TEST(RunnerDeferral, AReferenceLockedElsewhereIsDeferredNotWaitedFor) {
  const fs::path dir = testing::freshTestDir("radfmm-deferral");
  const fs::path scenes = fs::path(RADFMM_SOURCE_DIR) / "scenes";
  // The name of N = 300's reference: the one file a sweep of N = 300 alone stores
  runExperiment(sweep("[300]"), {.results = dir / "first", .scenes = scenes});
  fs::path ref;
  for (const auto& e : fs::directory_iterator(dir / "first" / "references")) {
    if (e.path().extension() == ".ref") {
      ASSERT_TRUE(ref.empty()) << "one reference expected";
      ref = e.path().filename();
    }
  }
  ASSERT_FALSE(ref.empty());

  // "Another process" (an open file of its own, flocked) computes N = 300's
  // reference until the sweep has run its N = 400 configuration, or at most
  // 20 s: a runner that waits for the lock runs nothing in the meantime.
  const fs::path references = dir / "second" / "references";
  fs::create_directories(references);
  fs::path lock = references / ref;
  lock.replace_extension(".lock");
  const int held = open(lock.c_str(), O_RDWR | O_CREAT, 0644);
  ASSERT_GE(held, 0);
  ASSERT_EQ(flock(held, LOCK_EX), 0);
  std::atomic<bool> ranMeanwhile = false;
  std::thread holder([&] {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
    while (std::chrono::steady_clock::now() < deadline) {
      if (anyRun(dir / "second" / "t" / "runs")) {
        ranMeanwhile = true;
        break;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    // Gone without writing the reference: the sweep computes it itself
    fs::remove(lock);
    close(held);
  });
  ::testing::internal::CaptureStderr();
  const RunnerReport report = runExperiment(sweep("[300, 400]"), {.results = dir / "second", .scenes = scenes});
  const std::string err = ::testing::internal::GetCapturedStderr();
  holder.join();
  EXPECT_TRUE(ranMeanwhile) << "N = 400 ran while N = 300's reference was locked\n" << err;
  EXPECT_EQ(report.ran, 2);
  EXPECT_EQ(report.failed, 0);
  EXPECT_NE(err.find("direct references: 2 computed, 0 read"), std::string::npos) << err;
  EXPECT_NE(err.find("deferral(s) of a configuration while another process computed its reference"),
            std::string::npos)
      << err;
  fs::remove_all(dir);
}

}  // namespace
}  // namespace radfmm
