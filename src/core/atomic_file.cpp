#include "core/atomic_file.hpp"

#include <unistd.h>

#include <fstream>

#include "core/error.hpp"

namespace radfmm {

void writeFileAtomically(const std::filesystem::path& target,
                         const std::function<void(std::ostream&)>& write) {
  namespace fs = std::filesystem;
  const fs::path dir = target.has_parent_path() ? target.parent_path() : fs::path(".");
  if (!fs::is_directory(dir)) {
    throw InputError(target.string() + ": folder '" + dir.string() + "' does not exist");
  }
  // Same folder, so that the rename is atomic; the pid keeps parallel runs apart.
  std::string tempName = ".";
  tempName += target.filename().string();
  tempName += ".tmp.";
  tempName += std::to_string(::getpid());
  const fs::path temp = dir / tempName;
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
