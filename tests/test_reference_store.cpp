// Direct references as keyed artefacts (issue 13, part 3): computed once and
// read back bit for bit by another store (another process, shard or rank);
// a damaged file is computed again, never trusted; a lock left by a dead
// process is taken over; a live holder is waited for, not duplicated; a
// dirty build shares references only with its own executable. Races
// between processes: test_reference_store_race.cpp.

#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/file.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <fstream>
#include <functional>
#include <optional>
#include <thread>

#include "core/atomic_file.hpp"
#include "core/build_info.hpp"
#include "experiments/reference_store.hpp"
#include "temp_dir.hpp"

namespace radfmm {
namespace {

namespace fs = std::filesystem;

RgbField values(long rows) {
  RgbField v(rows, 3);
  for (long i = 0; i < rows; ++i) {
    // Values whose decimal forms do not round-trip in a few digits: the file is binary
    const auto x = static_cast<double>(i);
    v.row(i) << 1.0 / (3.0 + x), std::sqrt(2.0) * x, -1e-300 * x;
  }
  return v;
}

// A reference computation that counts its calls in `calls`.
std::function<RgbField()> counted(int& calls, long rows) {
  return [&calls, rows] {
    ++calls;
    return values(rows);
  };
}

TEST(ReferenceStore, ComputesOnceAndAnotherStoreReadsItBitForBit) {
  const fs::path dir = testing::freshTestDir("radfmm-refstore");
  int calls = 0;
  const auto compute = counted(calls, 7);
  ReferenceStore first(dir);
  const RgbField a = first.get("scene=x n=7", 7, compute);
  EXPECT_EQ(calls, 1);
  EXPECT_EQ(first.computed(), 1);
  EXPECT_TRUE(fs::exists(first.file("scene=x n=7")));
  EXPECT_FALSE(fs::exists(fs::path(first.file("scene=x n=7")).replace_extension(".lock")));
  ReferenceStore second(dir);  // another process's store on the same folder
  const RgbField b = second.get("scene=x n=7", 7, compute);
  EXPECT_EQ(calls, 1) << "read, not computed again";
  EXPECT_EQ(second.loaded(), 1);
  EXPECT_TRUE((a.array() == b.array()).all()) << "bit for bit";
  // Another description is another reference
  second.get("scene=x n=7 iterations=4", 7, compute);
  EXPECT_EQ(calls, 2);
  fs::remove_all(dir);
}

TEST(ReferenceStore, ADamagedOrMismatchedFileIsComputedAgain) {
  const fs::path dir = testing::freshTestDir("radfmm-refstore");
  int calls = 0;
  const auto compute = counted(calls, 5);
  ReferenceStore store(dir);
  store.get("d", 5, compute);
  const fs::path file = store.file("d");
  // Truncated (a copy cut short): not trusted
  fs::resize_file(file, fs::file_size(file) - 8);
  ReferenceStore again(dir);
  again.get("d", 5, compute);
  EXPECT_EQ(calls, 2);
  EXPECT_EQ(again.loaded(), 0);
  // The right name but another description inside (a hash collision) or other rows
  writeFileAtomically(file, [](std::ostream& os) { os << "radfmm-reference 1\nother\nrows 5\n"; });
  ReferenceStore third(dir);
  third.get("d", 5, compute);
  EXPECT_EQ(calls, 3);
  ReferenceStore fourth(dir);
  EXPECT_EQ(fourth.get("d", 5, compute).rows(), 5);
  EXPECT_EQ(calls, 3) << "the rewritten file is whole again";
  fs::remove_all(dir);
}

TEST(ReferenceStore, ALockOfADeadProcessIsTakenOver) {
  const fs::path dir = testing::freshTestDir("radfmm-refstore");
  ReferenceStore store(dir);
  // A pid that surely is not running: a child that has exited and been reaped
  const pid_t child = fork();
  if (child == 0) _exit(0);
  ASSERT_GT(child, 0);
  waitpid(child, nullptr, 0);
  char host[256] = {};
  gethostname(host, sizeof host - 1);
  fs::path lock = store.file("d");
  lock.replace_extension(".lock");
  std::ofstream(lock) << host << " " << child << "\n";
  int calls = 0;
  store.get("d", 3, counted(calls, 3));
  EXPECT_EQ(calls, 1) << "computed here instead of waiting forever";
  EXPECT_FALSE(fs::exists(lock));
  fs::remove_all(dir);
}

TEST(ReferenceStore, ALiveHolderIsWaitedForNotDuplicated) {
  // "Another process" (a thread with its own open file) holds the lock;
  // after 0.3 s it puts the file in place and drops the lock: the store
  // waits and reads it.
  const fs::path dir = testing::freshTestDir("radfmm-refstore");
  const fs::path elsewhere = dir / "elsewhere";
  ReferenceStore producer(elsewhere);
  producer.get("d", 4, [] { return values(4); });
  ReferenceStore store(dir);
  fs::path lock = store.file("d");
  lock.replace_extension(".lock");
  // Held as another process holds it: flock on an open file of its own
  const int held = open(lock.c_str(), O_RDWR | O_CREAT, 0644);
  ASSERT_GE(held, 0);
  ASSERT_EQ(flock(held, LOCK_EX), 0);
  std::thread holder([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    // Put in place whole, as writeFileAtomically does
    fs::copy_file(producer.file("d"), dir / "partial");
    fs::rename(dir / "partial", store.file("d"));
    fs::remove(lock);
    close(held);
  });
  int calls = 0;
  const RgbField got = store.get("d", 4, counted(calls, 4));
  holder.join();
  EXPECT_EQ(calls, 0) << "waited for the holder";
  EXPECT_EQ(store.loaded(), 1);
  EXPECT_TRUE((got.array() == values(4).array()).all());
  fs::remove_all(dir);
}

TEST(ReferenceStore, TryGetDoesNotWaitForAHolderButComputesWhenFree) {
  // tryGet (what a sweep's shard asks first, runner.cpp): while another
  // process holds the lock, nothing, at once, and no computation; with the
  // lock free, computed and stored as get does; then read.
  const fs::path dir = testing::freshTestDir("radfmm-refstore");
  ReferenceStore store(dir);
  fs::path lock = store.file("d");
  lock.replace_extension(".lock");
  fs::create_directories(dir);
  // Held as another process holds it: flock on an open file of its own
  const int held = open(lock.c_str(), O_RDWR | O_CREAT, 0644);
  ASSERT_GE(held, 0);
  ASSERT_EQ(flock(held, LOCK_EX), 0);
  int calls = 0;
  const auto start = std::chrono::steady_clock::now();
  EXPECT_FALSE(store.tryGet("d", 4, counted(calls, 4)).has_value());
  // No wait: get's first pause alone is 5 ms; 1 s allows for a loaded machine
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 1.0);
  EXPECT_EQ(calls, 0);
  EXPECT_EQ(store.busy(), 1);
  fs::remove(lock);
  close(held);
  const std::optional<RgbField> computed = store.tryGet("d", 4, counted(calls, 4));
  ASSERT_TRUE(computed.has_value());
  EXPECT_EQ(calls, 1);
  EXPECT_TRUE((computed->array() == values(4).array()).all());
  ReferenceStore other(dir);
  EXPECT_TRUE(other.tryGet("d", 4, counted(calls, 4)).has_value());
  EXPECT_EQ(calls, 1) << "read, not computed again";
  EXPECT_EQ(other.loaded(), 1);
  fs::remove_all(dir);
}

TEST(ReferenceStore, DirtyBuildsOfOneCommitShareOnlyWithTheirOwnExecutable) {
  // Two uncommitted trees of one commit compute different references from
  // the same description; one executable's processes share theirs
  const fs::path dir = testing::freshTestDir("radfmm-refstore");
  int calls = 0;
  const auto compute = counted(calls, 3);
  ReferenceStore tree1(dir, {"c0ffee", true, "0000000000000001"});
  ReferenceStore tree2(dir, {"c0ffee", true, "0000000000000002"});
  ReferenceStore tree1Again(dir, {"c0ffee", true, "0000000000000001"});
  EXPECT_NE(tree1.file("d"), tree2.file("d"));
  tree1.get("d", 3, compute);
  tree2.get("d", 3, compute);
  EXPECT_EQ(calls, 2) << "the other dirty tree's reference is not reused";
  tree1Again.get("d", 3, compute);
  EXPECT_EQ(calls, 2) << "the same executable's is";
  EXPECT_NE(tree1.sharing().find("dirty build: shared only with processes of this executable"),
            std::string::npos)
      << tree1.sharing();
  // Clean builds of one commit share, whatever their executables' bytes
  // (two hosts' builds of one commit; as before dirty builds had their own keys)
  ReferenceStore clean1(dir, {"c0ffee", false, "0000000000000001"});
  ReferenceStore clean2(dir, {"c0ffee", false, "0000000000000002"});
  EXPECT_EQ(clean1.file("d"), clean2.file("d"));
  EXPECT_NE(clean1.file("d"), tree1.file("d"));
  EXPECT_EQ(clean1.sharing(), "");
  fs::remove_all(dir);
}

TEST(ReferenceStore, RunsAreOfTheirCodeAsReferencesAre) {
  // The runner reuses a stored run only when producedBy holds for this
  // process's code: commit and dirty flag, and a dirty build's executable
  const CodeIdentity tree1{"c0ffee", true, "0000000000000001"};
  const CodeIdentity clean{"c0ffee", false, ""};
  const nlohmann::json ofTree1 = {
      {"git_commit", "c0ffee"}, {"git_dirty", true}, {"executable_digest", "0000000000000001"}};
  EXPECT_TRUE(producedBy(ofTree1, tree1));
  EXPECT_FALSE(producedBy(ofTree1, {"c0ffee", true, "0000000000000002"}))
      << "another uncommitted tree of the same commit";
  EXPECT_FALSE(producedBy(ofTree1, clean));
  EXPECT_FALSE(producedBy({{"git_commit", "c0ffee"}, {"git_dirty", true}}, tree1))
      << "a dirty run of before the digest: of no code now";
  EXPECT_TRUE(producedBy({{"git_commit", "c0ffee"}, {"git_dirty", false}}, clean));
  EXPECT_FALSE(producedBy({{"git_commit", "beef"}, {"git_dirty", false}}, clean));
  EXPECT_FALSE(producedBy({{"git_commit", "c0ffee"}}, clean)) << "no dirty flag";
}

TEST(ReferenceStore, ThisCodeIsTheBuildAndInADirtyBuildItsExecutable) {
  const CodeIdentity& code = thisCode();
  EXPECT_EQ(code.commit, gitCommit());
  EXPECT_EQ(code.dirty, gitDirty());
  if (code.dirty) {
    EXPECT_EQ(code.executable, fileDigest("/proc/self/exe"));
  } else {
    EXPECT_EQ(code.executable, "");
  }
}

}  // namespace
}  // namespace radfmm
