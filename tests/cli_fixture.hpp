#pragma once
// Running the radfmm binary from a test: each test gets its own temporary
// folder, removed afterwards, for its inputs, outputs and captured streams.

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include "temp_dir.hpp"

namespace radfmm::testing {

namespace fs = std::filesystem;

struct RunResult {
  int exitCode;
  std::string out, err;
};

class Cli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = freshTestDir("radfmm_cli");
  }
  void TearDown() override { fs::remove_all(dir_); }

  // Runs `radfmm ARGS` with stdout and stderr captured in the test's folder.
  // `prefix` goes before the binary (e.g. "env -u VAR").
  RunResult run(const std::string& args, const std::string& prefix = "") const {
    const std::string cmd = prefix + " " + std::string(RADFMM_BINARY) + " " + args + " > " +
                            (dir_ / "stdout").string() + " 2> " + (dir_ / "stderr").string();
    const int status = std::system(cmd.c_str());
    return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, slurp(dir_ / "stdout"),
            slurp(dir_ / "stderr")};
  }
  static std::string slurp(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  }
  // Writes `bytes` (text or binary) to NAME in the test's folder.
  fs::path write(const std::string& name, const std::string& bytes) const {
    std::ofstream(dir_ / name, std::ios::binary) << bytes;
    return dir_ / name;
  }
  fs::path dir_;
};

inline const std::string kPlate =
    R"({"type": "quad", "reflectance": [0.5, 0.5, 0.5], "emission": [1, 1, 1],
        "corners": [[0,0,0], [1,0,0], [1,1,0], [0,1,0]]})";
inline const std::string kOpposite =
    R"({"type": "quad", "reflectance": [0.5, 0.5, 0.5],
        "corners": [[0,0,1], [0,1,1], [1,1,1], [1,0,1]]})";

inline std::string scene(const std::string& shapes) {
  return R"({"format": "radfmm-scene", "version": 1, "shapes": [)" + shapes + "]}";
}

}  // namespace radfmm::testing
