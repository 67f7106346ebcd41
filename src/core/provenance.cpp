#include <chrono>
#include <ctime>
#include <fstream>
#include <string>

#include <fmt/format.h>

#include "core/build_info.hpp"

namespace radfmm {

std::string versionLine() {
  return fmt::format("radfmm {} (commit {}{}, {}, {} {})", version(), gitCommit(),
                     gitDirty() ? "-dirty" : "", compilerId(), buildType(), compilerFlags());
}

std::string cpuModel() {
  std::ifstream in("/proc/cpuinfo");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("model name", 0) == 0) {
      const auto colon = line.find(':');
      if (colon != std::string::npos) return line.substr(line.find_first_not_of(' ', colon + 1));
    }
  }
  return "unknown";
}

std::string utcNow() {
  const std::time_t t = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

}  // namespace radfmm
