#pragma once
// A temporary folder per test and per process: the test's name keeps tests
// of one binary apart, the process id keeps apart two suites run at once
// (ctest -j, or two checkouts on one machine), which a fixed /tmp name did
// not (two render tests failed about 1 run in 6 under ctest -j).

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <string>

namespace radfmm::testing {

// temp/PREFIX-TESTNAME-PID, emptied; the caller removes it.
inline std::filesystem::path freshTestDir(const std::string& prefix) {
  std::string name = ::testing::UnitTest::GetInstance()->current_test_info()->name();
  std::replace(name.begin(), name.end(), '/', '_');  // parameterised tests
  const std::filesystem::path dir = std::filesystem::temp_directory_path() /
                                    (prefix + "-" + name + "-" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

}  // namespace radfmm::testing
