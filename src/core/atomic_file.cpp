#include "core/atomic_file.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <atomic>
#include <fstream>

#include "core/error.hpp"

namespace radfmm {
namespace {

// A name of the temporary that no other writer of the same target uses:
// the host (processes of several hosts may share a results folder, and
// their pids may coincide), the pid, and a counter for the threads and
// successive writes of one process.
std::string temporaryName(const std::filesystem::path& target) {
  static std::atomic<unsigned long> written{0};
  char host[256] = {};
  ::gethostname(host, sizeof host - 1);
  return fmt::format(".{}.tmp.{}.{}.{}", target.filename().string(), host, ::getpid(), written++);
}

}  // namespace

void writeFileAtomically(const std::filesystem::path& target,
                         const std::function<void(std::ostream&)>& write) {
  namespace fs = std::filesystem;
  const fs::path dir = target.has_parent_path() ? target.parent_path() : fs::path(".");
  if (!fs::is_directory(dir)) {
    throw InputError(target.string() + ": folder '" + dir.string() + "' does not exist");
  }
  // Same folder, so that the rename is atomic
  const fs::path temp = dir / temporaryName(target);
  try {
    std::ofstream out(temp, std::ios::binary | std::ios::trunc);
    if (!out) throw InputError(target.string() + ": cannot open for writing");
    write(out);
    out.flush();
    if (!out) throw InputError(target.string() + ": write failed (disk full?)");
    out.close();
    fs::rename(temp, target);
  } catch (...) {
    std::error_code ignored;
    fs::remove(temp, ignored);
    throw;
  }
}

}  // namespace radfmm
