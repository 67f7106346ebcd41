// The reference store's lock between processes (issue 13, part 3): many
// processes that find a lock left behind by a dead one compute the
// reference once between them, not once each; a lock file left empty (its
// holder died before writing who it was) stalls nobody; a holder killed in
// the middle of its computation lets the next process compute at once.
// Real processes (fork), since the lock is between processes.

#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <thread>
#include <vector>

#include "experiments/reference_store.hpp"
#include "temp_dir.hpp"

namespace radfmm {
namespace {

namespace fs = std::filesystem;

// No test here may take long: every store operation is on a few rows, well
// under a millisecond. A process still running after this is stalled (the
// defects these tests catch waited for the store's 3600 s patience); the
// margin covers a machine loaded by several parallel builds and suites.
constexpr auto kStalled = std::chrono::seconds(30);

RgbField values(long rows) {
  RgbField v(rows, 3);
  for (long i = 0; i < rows; ++i) v.row(i) << 0.5 + static_cast<double>(i), 1.0 / 3.0, -2.0;
  return v;
}

fs::path lockOf(const ReferenceStore& store, const std::string& description) {
  fs::path lock = store.file(description);
  return lock.replace_extension(".lock");
}

// Waits for `child`; kills it when it runs past kStalled. Its exit code, or
// -1 when it was killed, stalled or crashed.
int finish(pid_t child) {
  const auto deadline = std::chrono::steady_clock::now() + kStalled;
  int status = 0;
  while (::waitpid(child, &status, WNOHANG) == 0) {
    if (std::chrono::steady_clock::now() > deadline) {
      ::kill(child, SIGKILL);
      ::waitpid(child, &status, 0);
      return -1;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

// A pid that surely is not running: a child that has exited and been reaped.
pid_t deadPid() {
  const pid_t child = ::fork();
  if (child == 0) ::_exit(0);
  ::waitpid(child, nullptr, 0);
  return child;
}

std::string host() {
  char name[256] = {};
  ::gethostname(name, sizeof name - 1);
  return name;
}

// `count` processes started together (they block on a pipe until the
// parent closes it) each get `description` from the store on `dir`;
// each computation appends a byte to `tally`. Every process must exit 0
// with the right values; returns the computations.
long computeTogether(const fs::path& dir, const std::string& description, int count,
                     const fs::path& tally) {
  thisCode();  // read once here, not by every child (a dirty build hashes its executable)
  int start[2];
  EXPECT_EQ(::pipe(start), 0);
  std::vector<pid_t> children;
  for (int c = 0; c < count; ++c) {
    const pid_t child = ::fork();
    if (child == 0) {
      ::close(start[1]);
      char byte;
      while (::read(start[0], &byte, 1) > 0) {
      }
      ReferenceStore store(dir);
      const RgbField got = store.get(description, 4, [&] {
        const int fd = ::open(tally.c_str(), O_WRONLY | O_APPEND | O_CREAT, 0644);
        const bool counted = fd >= 0 && ::write(fd, "x", 1) == 1;
        if (fd >= 0) ::close(fd);
        // Long enough that the others arrive while this one holds the lock
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
        if (!counted) ::_exit(3);
        return values(4);
      });
      ::_exit((got.array() == values(4).array()).all() ? 0 : 4);
    }
    children.push_back(child);
  }
  ::close(start[0]);
  ::close(start[1]);  // all start now
  for (const pid_t child : children) EXPECT_EQ(finish(child), 0) << "a store process failed";
  std::error_code none;
  const auto computed = fs::file_size(tally, none);
  return none ? 0 : static_cast<long>(computed);
}

TEST(ReferenceStoreRace, ManyProcessesFindingADeadHoldersLockComputeOnce) {
  // Each round: a lock of a dead process, then 8 processes at once. Two
  // that both judged it stale and took it over would both compute (the
  // defect of the store that judged staleness from the file: unlink and
  // create are two steps). On that store here about 4 rounds in 10 computed
  // it 2 to 4 times (7 runs of 6 rounds, each failed): 12 rounds all pass
  // it with probability about 0.6^12 = 0.2%.
  const fs::path dir = testing::freshTestDir("radfmm-refrace");
  for (int round = 0; round < 12; ++round) {
    const std::string description = "race round=" + std::to_string(round);
    std::ofstream(lockOf(ReferenceStore(dir), description)) << host() << " " << deadPid() << "\n";
    const fs::path tally = dir / ("tally" + std::to_string(round));
    EXPECT_EQ(computeTogether(dir, description, 8, tally), 1) << "round " << round;
  }
  fs::remove_all(dir);
}

TEST(ReferenceStoreRace, ManyProcessesWithoutALockComputeOnce) {
  const fs::path dir = testing::freshTestDir("radfmm-refrace");
  for (int round = 0; round < 3; ++round) {
    const fs::path tally = dir / ("tally" + std::to_string(round));
    EXPECT_EQ(computeTogether(dir, "fresh round=" + std::to_string(round), 8, tally), 1);
  }
  fs::remove_all(dir);
}

TEST(ReferenceStoreRace, AnEmptyLockFileStallsNobody) {
  // Its holder died between creating the file and writing "host pid"
  const fs::path dir = testing::freshTestDir("radfmm-refrace");
  std::ofstream(lockOf(ReferenceStore(dir), "d")).flush();
  ASSERT_TRUE(fs::exists(lockOf(ReferenceStore(dir), "d")));
  ASSERT_EQ(fs::file_size(lockOf(ReferenceStore(dir), "d")), 0u);
  const pid_t child = ::fork();
  if (child == 0) {
    ReferenceStore store(dir);
    store.get("d", 4, [] { return values(4); });
    ::_exit(store.computed() == 1 ? 0 : 1);
  }
  EXPECT_EQ(finish(child), 0) << "computed within " << kStalled.count() << " s, not stalled";
  EXPECT_TRUE(fs::exists(ReferenceStore(dir).file("d")));
  fs::remove_all(dir);
}

TEST(ReferenceStoreRace, AHolderKilledWhileComputingLetsTheNextComputeAtOnce) {
  const fs::path dir = testing::freshTestDir("radfmm-refrace");
  int started[2];
  ASSERT_EQ(::pipe(started), 0);
  const pid_t holder = ::fork();
  if (holder == 0) {
    ReferenceStore store(dir);
    store.get("d", 4, [&]() -> RgbField {
      const bool told = ::write(started[1], "s", 1) == 1;
      for (;;) ::pause();  // computing "forever", until killed
      return told ? values(4) : values(0);
    });
    ::_exit(0);
  }
  ::close(started[1]);
  char byte = 0;
  ASSERT_EQ(::read(started[0], &byte, 1), 1) << "the holder took the lock and computes";
  ::close(started[0]);
  ::kill(holder, SIGKILL);
  ::waitpid(holder, nullptr, 0);
  ASSERT_TRUE(fs::exists(lockOf(ReferenceStore(dir), "d"))) << "left behind by the kill";
  const pid_t next = ::fork();
  if (next == 0) {
    ReferenceStore store(dir);
    store.get("d", 4, [] { return values(4); });
    ::_exit(store.computed() == 1 ? 0 : 1);
  }
  EXPECT_EQ(finish(next), 0);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace radfmm
