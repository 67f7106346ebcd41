#include "cli/output_paths.hpp"

#include <fmt/core.h>
#include <unistd.h>

#include <filesystem>

#include "core/error.hpp"

namespace radfmm::cli {

void checkWritable(const std::string& path, const char* option) {
  if (path.empty()) return;
  namespace fs = std::filesystem;
  const fs::path dir = fs::path(path).has_parent_path() ? fs::path(path).parent_path() : ".";
  if (!fs::is_directory(dir)) {
    throw InputError(fmt::format("{} {}: folder '{}' does not exist", option, path, dir.string()));
  }
  if (::access(dir.c_str(), W_OK) != 0) {
    throw InputError(fmt::format("{} {}: folder '{}' is not writable", option, path, dir.string()));
  }
}

}  // namespace radfmm::cli
