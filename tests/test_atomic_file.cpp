// writeFileAtomically's temporary file: unique to the writer, so that two
// writers of one target (threads of a process; processes of several hosts
// sharing one results folder, whose pids may coincide) never write into
// the same temporary, and the target is always one writer's whole content.

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <fstream>
#include <iterator>
#include <string>
#include <thread>
#include <vector>

#include "core/atomic_file.hpp"
#include "temp_dir.hpp"

namespace radfmm {
namespace {

namespace fs = std::filesystem;

std::string slurp(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

TEST(AtomicFile, TheTemporaryNamesHostAndProcess) {
  const fs::path dir = testing::freshTestDir("radfmm-atomic");
  char host[256] = {};
  ::gethostname(host, sizeof host - 1);
  std::vector<std::string> seen;
  writeFileAtomically(dir / "t.txt", [&](std::ostream& os) {
    os << "contents\n";
    for (const auto& entry : fs::directory_iterator(dir)) seen.push_back(entry.path().filename().string());
  });
  ASSERT_EQ(seen.size(), 1u) << "only the temporary exists while writing";
  EXPECT_NE(seen[0].find(host), std::string::npos) << seen[0];
  EXPECT_NE(seen[0].find(std::to_string(::getpid())), std::string::npos) << seen[0];
  EXPECT_EQ(slurp(dir / "t.txt"), "contents\n");
  EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator()), 1)
      << "no temporary left";
  fs::remove_all(dir);
}

TEST(AtomicFile, ConcurrentWritersOfOneTargetEachWriteTheirOwnTemporary) {
  // 4 threads write 1 MB each (distinct bytes) to one target, 5 times.
  // With a shared temporary the second rename finds none (an exception) or
  // the target mixes two writers' bytes; with one temporary each, every
  // write succeeds and the target is one writer's whole content.
  const fs::path dir = testing::freshTestDir("radfmm-atomic");
  const fs::path target = dir / "shared.bin";
  constexpr size_t kBytes = 1 << 20;
  std::vector<std::string> contents;
  for (char c : {'a', 'b', 'c', 'd'}) contents.emplace_back(kBytes, c);
  for (int round = 0; round < 5; ++round) {
    std::vector<std::string> errors(contents.size());
    std::vector<std::thread> writers;
    for (size_t w = 0; w < contents.size(); ++w) {
      writers.emplace_back([&, w] {
        try {
          writeFileAtomically(target, [&](std::ostream& os) {
            for (size_t at = 0; at < kBytes; at += 4096) os.write(contents[w].data() + at, 4096);
          });
        } catch (const std::exception& e) {
          errors[w] = e.what();
        }
      });
    }
    for (auto& t : writers) t.join();
    for (const std::string& e : errors) EXPECT_EQ(e, "") << "round " << round;
    const std::string got = slurp(target);
    EXPECT_TRUE(std::find(contents.begin(), contents.end(), got) != contents.end())
        << "round " << round << ": " << got.size() << " bytes, not one writer's whole content";
  }
  EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator()), 1)
      << "no temporary left";
  fs::remove_all(dir);
}

}  // namespace
}  // namespace radfmm
