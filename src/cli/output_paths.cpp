#include "cli/output_paths.hpp"

#include <fmt/core.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <filesystem>

#include "core/error.hpp"

namespace radfmm::cli {

namespace {

std::string lowercase(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  return s;
}

}  // namespace

void checkOutputPath(const std::string& path, const char* option, std::string_view extension) {
  if (path.empty()) return;
  namespace fs = std::filesystem;
  const fs::path dir = fs::path(path).has_parent_path() ? fs::path(path).parent_path() : ".";
  if (!fs::is_directory(dir)) {
    throw InputError(fmt::format("{} {}: folder '{}' does not exist", option, path, dir.string()));
  }
  if (::access(dir.c_str(), W_OK) != 0) {
    throw InputError(fmt::format("{} {}: folder '{}' is not writable", option, path, dir.string()));
  }
  if (fs::is_directory(path)) {
    throw InputError(fmt::format("{} {}: is a folder, not a file name", option, path));
  }
  if (!extension.empty() && lowercase(fs::path(path).extension().string()) != extension) {
    throw InputError(fmt::format("{} {}: the file is written as {}; use a {} name", option, path,
                                 extension.substr(1), extension));
  }
}

void checkDistinctOutputs(std::initializer_list<std::pair<const char*, std::string>> outputs) {
  namespace fs = std::filesystem;
  for (auto a = outputs.begin(); a != outputs.end(); ++a) {
    for (auto b = a + 1; b != outputs.end(); ++b) {
      if (a->second.empty() || b->second.empty()) continue;
      if (fs::absolute(a->second).lexically_normal() == fs::absolute(b->second).lexically_normal()) {
        throw InputError(fmt::format("{} and {} name the same file '{}'", a->first, b->first,
                                     b->second));
      }
    }
  }
}

}  // namespace radfmm::cli
