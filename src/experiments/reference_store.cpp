#include "experiments/reference_store.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <signal.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdint>
#include <algorithm>
#include <cstring>
#include <fstream>
#include <iterator>
#include <sstream>
#include <thread>
#include <vector>

#include "core/atomic_file.hpp"
#include "core/build_info.hpp"
#include "core/error.hpp"

namespace radfmm {
namespace {

constexpr const char* kFormat = "radfmm-reference 1";
using RowMajorRgb = Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>;

std::uint64_t fnv1a(const std::string& bytes) {
  std::uint64_t h = 14695981039346656037ull;
  for (unsigned char ch : bytes) {
    h ^= ch;
    h *= 1099511628211ull;
  }
  return h;
}

std::string hostName() {
  char host[256] = {};
  ::gethostname(host, sizeof host - 1);
  return host;
}

// The lock's holder, "host pid", and whether it is a process of this host
// that no longer exists (its lock left behind by a crash or a kill).
bool holderGone(const std::filesystem::path& lock) {
  std::ifstream in(lock);
  std::string host;
  long pid = 0;
  if (!(in >> host >> pid)) return false;  // being written: not gone
  return host == hostName() && pid > 0 && ::kill(static_cast<pid_t>(pid), 0) != 0 && errno == ESRCH;
}

// Creates the lock file; false when it exists.
bool takeLock(const std::filesystem::path& lock) {
  const int fd = ::open(lock.c_str(), O_CREAT | O_EXCL | O_WRONLY, 0644);
  if (fd < 0) {
    if (errno == EEXIST) return false;
    throw InputError(fmt::format("{}: cannot create the reference lock: {}", lock.string(),
                                 std::strerror(errno)));
  }
  const std::string holder = fmt::format("{} {}\n", hostName(), ::getpid());
  const bool whole = ::write(fd, holder.data(), holder.size()) == static_cast<ssize_t>(holder.size());
  ::close(fd);
  if (!whole) {
    std::filesystem::remove(lock);
    throw InputError(fmt::format("{}: cannot write the reference lock", lock.string()));
  }
  return true;
}

}  // namespace

std::string fileDigest(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw InputError(fmt::format("{}: cannot read it", file.string()));
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  return fmt::format("{:016x}", fnv1a(bytes));
}

std::filesystem::path ReferenceStore::file(const std::string& description) const {
  const std::string keyed = fmt::format("{} commit={} dirty={}", description, gitCommit(), gitDirty());
  return folder_ / fmt::format("{:016x}.ref", fnv1a(keyed));
}

std::optional<RgbField> ReferenceStore::read(const std::filesystem::path& file,
                                             const std::string& description, long rows) const {
  std::ifstream in(file, std::ios::binary);
  if (!in) return std::nullopt;
  std::string format, stored, rowsLine;
  if (!std::getline(in, format) || format != kFormat || !std::getline(in, stored) ||
      stored != description || !std::getline(in, rowsLine) || rowsLine != fmt::format("rows {}", rows)) {
    return std::nullopt;
  }
  // Row-major on disk: each patch's three colours together
  RowMajorRgb values(rows, 3);
  const auto bytes = static_cast<std::streamsize>(sizeof(double) * static_cast<size_t>(values.size()));
  if (!in.read(reinterpret_cast<char*>(values.data()), bytes) || in.peek() != EOF) return std::nullopt;
  return RgbField(values);
}

void ReferenceStore::write(const std::filesystem::path& file, const std::string& description,
                           const RgbField& values) const {
  const RowMajorRgb rows = values;
  writeFileAtomically(file, [&](std::ostream& os) {
    os << kFormat << "\n" << description << "\n" << fmt::format("rows {}", values.rows()) << "\n";
    os.write(reinterpret_cast<const char*>(rows.data()),
             static_cast<std::streamsize>(sizeof(double) * static_cast<size_t>(rows.size())));
  });
}

RgbField ReferenceStore::get(const std::string& description, long rows,
                             const std::function<RgbField()>& compute) {
  std::filesystem::create_directories(folder_);
  const std::filesystem::path ref = file(description);
  std::filesystem::path lock = ref;
  lock.replace_extension(".lock");
  const auto start = std::chrono::steady_clock::now();
  bool said = false;
  constexpr std::chrono::milliseconds kLongestPause{200};
  std::chrono::milliseconds pause{5};
  for (;;) {
    if (auto stored = read(ref, description, rows)) {
      ++loaded_;
      return *stored;
    }
    const double waited =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    const bool mine = takeLock(lock);
    if (mine || waited > kLockPatienceSeconds) {
      if (!mine) {
        fmt::print(stderr, "  warning: {} held for over {:.0f} s: computing the reference here\n",
                   lock.string(), kLockPatienceSeconds);
      }
      struct Unlock {  // our lock goes whatever compute does; another's stays
        std::filesystem::path lock;
        ~Unlock() {
          std::error_code ignored;
          if (!lock.empty()) std::filesystem::remove(lock, ignored);
        }
      } unlock{mine ? lock : std::filesystem::path()};
      // The holder before us may have finished between our read and our lock
      if (auto stored = read(ref, description, rows)) {
        ++loaded_;
        return *stored;
      }
      RgbField values = compute();
      write(ref, description, values);
      ++computed_;
      return values;
    }
    if (holderGone(lock)) {
      std::error_code ignored;
      std::filesystem::remove(lock, ignored);  // left by a process that died: take it over
      continue;
    }
    if (!said) {
      fmt::print(stderr, "  waiting for the reference {} that another process computes ({})\n",
                 ref.filename().string(), lock.string());
      said = true;
    }
    // Short at first: most references take well under a second, and a
    // shard that sleeps long after its holder finished is idle for nothing
    std::this_thread::sleep_for(pause);
    pause = std::min(2 * pause, kLongestPause);
  }
}

}  // namespace radfmm
