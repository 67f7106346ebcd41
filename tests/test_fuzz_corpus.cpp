// The fuzz corpus replayed as tests (fuzz/fuzz_inputs.hpp): every seed in
// fuzz/corpus/ loads, and every input the fuzzers (or a look at what they
// found) turned up, kept in fuzz/regressions/, loads or is refused with one
// line; none crashes, hangs or throws anything else. Runs in `make test` and,
// under ASan and UBSan, in `make test-sanitize`.

#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "fuzz_inputs.hpp"

namespace radfmm::fuzz {
namespace {

namespace fs = std::filesystem;

const fs::path kFuzzDir = fs::path(RADFMM_SOURCE_DIR) / "fuzz";

std::vector<fs::path> filesIn(const fs::path& dir) {
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.is_regular_file()) files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  return files;
}

std::string bytesOf(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

class FuzzCorpus : public ::testing::Test {
 protected:
  void SetUp() override {
    scratchDir_ = fs::temp_directory_path() /
                  ("radfmm-fuzz-corpus-" + std::string(::testing::UnitTest::GetInstance()
                                                           ->current_test_info()
                                                           ->name()) +
                   "-" + std::to_string(::getpid()));
    fs::create_directories(scratchDir_);
  }
  void TearDown() override { fs::remove_all(scratchDir_); }

  Outcome scene(const fs::path& file) const {
    return runSceneInput(bytesOf(file), kFuzzDir / "meshes");
  }
  Outcome mesh(const fs::path& file) const {
    return runMeshInput(bytesOf(file), scratchDir_ / "input");
  }
  fs::path scratchDir_;
};

TEST_F(FuzzCorpus, SceneSeedsLoad) {
  const std::vector<fs::path> seeds = filesIn(kFuzzDir / "corpus" / "scene");
  ASSERT_GE(seeds.size(), 5u);
  for (const fs::path& seed : seeds) EXPECT_EQ(scene(seed), Outcome::Loaded) << seed;
}

TEST_F(FuzzCorpus, MeshSeedsLoad) {
  const std::vector<fs::path> seeds = filesIn(kFuzzDir / "corpus" / "mesh");
  ASSERT_GE(seeds.size(), 8u);
  for (const fs::path& seed : seeds) EXPECT_EQ(mesh(seed), Outcome::Loaded) << seed;
}

// Found inputs: each either loads or is refused as bad input (an exception
// of any other kind fails the test, a crash or sanitizer report the run).
TEST_F(FuzzCorpus, SceneRegressionsLoadOrAreRefused) {
  for (const fs::path& input : filesIn(kFuzzDir / "regressions" / "scene")) {
    SCOPED_TRACE(input.string());
    EXPECT_NO_THROW(scene(input));
  }
}

TEST_F(FuzzCorpus, MeshRegressionsLoadOrAreRefused) {
  const std::vector<fs::path> inputs = filesIn(kFuzzDir / "regressions" / "mesh");
  ASSERT_FALSE(inputs.empty());
  for (const fs::path& input : inputs) {
    SCOPED_TRACE(input.string());
    // Every one found so far is malformed and refused
    EXPECT_EQ(mesh(input), Outcome::Refused);
  }
}

}  // namespace
}  // namespace radfmm::fuzz
