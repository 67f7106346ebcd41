#include "experiments/reference_store.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <iterator>
#include <thread>

#include "core/atomic_file.hpp"
#include "core/build_info.hpp"
#include "core/error.hpp"

namespace radfmm {
namespace {

constexpr const char* kFormat = "radfmm-reference 1";
constexpr const char* kUnshared = "unshared";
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

// flock(2) on KEY.lock: the right to compute KEY.ref.
//
// On one host the kernel drops a flock when the last descriptor of its
// open file closes, which the holder's exit, crash or kill does: a dead
// holder's lock is free at once, whatever its file says (it may be empty,
// when the holder died before writing "host pid"), and two waiters cannot
// both take it over, as they could when a lock was a file whose staleness
// each judged and then unlinked and created in two steps.
//
// Across hosts sharing the results folder the lock is only as good as the
// file system's flock. The store assumes Linux NFS: its client emulates
// flock by a whole-file POSIX (fcntl) lock that the server arbitrates, so it
// excludes the processes of every host; in NFSv4 natively (a dead client's
// lock goes when its lease ends, 90 s by default), in NFSv3 through the NLM
// lock manager (lockd and statd running). NFS grants that write lock only on
// a file open for writing: hence O_RDWR. Where flock fails (Lustre mounted
// without -o flock: ENOSYS; NFSv3 without a lock manager: ENOLCK) the store
// warns and computes without a lock; where it is local to each host
// (NFS mounted with nolock or local_lock=flock, Lustre with -o localflock)
// two hosts may each compute one reference. So may two hosts when NFS's
// caches of names (a few seconds to a minute) keep a finished KEY.ref or a
// removed lock from one of them for a while. Each costs duplicate work,
// never a wrong file: each writer puts the same file in place atomically,
// and every reader checks its header.
class ReferenceLock {
 public:
  enum class State { Held, Busy, Unsupported };

  explicit ReferenceLock(std::filesystem::path path) : path_(std::move(path)) {}
  ReferenceLock(const ReferenceLock&) = delete;
  ReferenceLock& operator=(const ReferenceLock&) = delete;
  ~ReferenceLock() { release(); }

  // One attempt, without waiting. Unsupported: flock itself failed (error()).
  State tryTake() {
    for (;;) {
      const int fd = ::open(path_.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
      if (fd < 0) {
        throw InputError(fmt::format("{}: cannot open the reference lock: {}", path_.string(),
                                     std::strerror(errno)));
      }
      if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
        const int err = errno;
        ::close(fd);
        if (err == EINTR) continue;
        if (err == EWOULDBLOCK) return State::Busy;
        // No flock on this file system: nobody can hold this file's lock,
        // so the file we may have created only litters the store
        std::error_code ignored;
        std::filesystem::remove(path_, ignored);
        error_ = err;
        return State::Unsupported;
      }
      // A holder that finished removes the file, then drops its lock: a
      // process that opened the file before the removal now holds a lock on
      // a file no longer at the path, which excludes nobody (the next
      // process creates another one). Ours only if it is still the one there.
      struct stat held{}, named{};
      if (::fstat(fd, &held) == 0 && ::stat(path_.c_str(), &named) == 0 &&
          held.st_dev == named.st_dev && held.st_ino == named.st_ino) {
        fd_ = fd;
        // Who holds it, for a waiter's message only: unwritten, the lock holds all the same
        const std::string line = fmt::format("{} {}\n", hostName(), ::getpid());
        [[maybe_unused]] const bool written = ::ftruncate(fd, 0) == 0 &&
                                              ::pwrite(fd, line.data(), line.size(), 0) > 0;
        return State::Held;
      }
      ::close(fd);
    }
  }

  // Removes the file, then drops the lock (the order tryTake relies on).
  void release() {
    if (fd_ < 0) return;
    std::error_code ignored;
    std::filesystem::remove(path_, ignored);
    ::close(fd_);
    fd_ = -1;
  }

  // "host pid" of the holder as it wrote it, or "" (not yet written).
  std::string holder() const {
    std::ifstream in(path_);
    std::string line;
    std::getline(in, line);
    return line;
  }

  int error() const { return error_; }

 private:
  std::filesystem::path path_;
  int fd_ = -1;
  int error_ = 0;
};

}  // namespace

const CodeIdentity& thisCode() {
  static const CodeIdentity code = [] {
    CodeIdentity c{gitCommit(), gitDirty(), ""};
    if (c.dirty) {
      try {
        c.executable = fileDigest("/proc/self/exe");
      } catch (const InputError&) {
        c.executable = fmt::format(
            "{} {} {} {}", kUnshared, hostName(), ::getpid(),
            std::chrono::system_clock::now().time_since_epoch().count());
      }
    }
    return c;
  }();
  return code;
}

bool producedBy(const nlohmann::json& provenance, const CodeIdentity& code) {
  if (provenance.value("git_commit", "") != code.commit) return false;
  if (!provenance.contains("git_dirty") || provenance["git_dirty"] != code.dirty) return false;
  return !code.dirty || provenance.value("executable_digest", "") == code.executable;
}

std::string fileDigest(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw InputError(fmt::format("{}: cannot read it", file.string()));
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  return fmt::format("{:016x}", fnv1a(bytes));
}

std::filesystem::path ReferenceStore::file(const std::string& description) const {
  const CodeIdentity& c = code();
  // A clean build's key is the same as before dirty builds had their own
  std::string keyed = fmt::format("{} commit={} dirty={}", description, c.commit, c.dirty);
  if (c.dirty) keyed += " executable=" + c.executable;
  return folder_ / fmt::format("{:016x}.ref", fnv1a(keyed));
}

std::string ReferenceStore::sharing() const {
  const CodeIdentity& c = code();
  if (!c.dirty) return "";
  if (c.executable.rfind(kUnshared, 0) == 0) {
    return "dirty build: references of this process only (no /proc/self/exe to key them by)";
  }
  return fmt::format("dirty build: shared only with processes of this executable, digest {}",
                     c.executable);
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
  return *obtain(description, rows, compute, true);
}

std::optional<RgbField> ReferenceStore::tryGet(const std::string& description, long rows,
                                               const std::function<RgbField()>& compute) {
  return obtain(description, rows, compute, false);
}

std::optional<RgbField> ReferenceStore::obtain(const std::string& description, long rows,
                                               const std::function<RgbField()>& compute,
                                               bool wait) {
  std::filesystem::create_directories(folder_);
  const std::filesystem::path ref = file(description);
  const auto stored = [&]() -> std::optional<RgbField> {
    auto values = read(ref, description, rows);
    if (values) ++loaded_;
    return values;
  };
  if (auto values = stored()) return values;
  std::filesystem::path lockFile = ref;
  lockFile.replace_extension(".lock");
  ReferenceLock lock(lockFile);  // released (file removed) whatever compute does
  const auto start = std::chrono::steady_clock::now();
  bool said = false;
  constexpr std::chrono::milliseconds kLongestPause{200};
  std::chrono::milliseconds pause{5};
  for (;;) {
    const ReferenceLock::State state = lock.tryTake();
    if (state == ReferenceLock::State::Held) break;
    if (state == ReferenceLock::State::Busy && !wait) {
      // The holder may have finished between our read and our attempt
      if (auto values = stored()) return values;
      ++busy_;
      return std::nullopt;
    }
    if (state == ReferenceLock::State::Unsupported) {
      fmt::print(stderr, "  warning: {}: the file system refuses flock ({}): computing the "
                 "reference without excluding other processes\n",
                 lockFile.string(), std::strerror(lock.error()));
      break;
    }
    const double waited =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (waited > kLockPatienceSeconds) {
      fmt::print(stderr, "  warning: {} held for over {:.0f} s: computing the reference here\n",
                 lockFile.string(), kLockPatienceSeconds);
      break;
    }
    if (!said) {
      const std::string holder = lock.holder();
      fmt::print(stderr, "  waiting for the reference {} that another process{} computes ({})\n",
                 ref.filename().string(), holder.empty() ? "" : " (" + holder + ")",
                 lockFile.string());
      said = true;
    }
    // Short at first: most references take well under a second, and a
    // shard that sleeps long after its holder finished is idle for nothing
    std::this_thread::sleep_for(pause);
    pause = std::min(2 * pause, kLongestPause);
    if (auto values = stored()) return values;
  }
  // The holder before us may have finished between our read and our lock
  if (auto values = stored()) return values;
  RgbField values = compute();
  write(ref, description, values);
  ++computed_;
  return values;
}

}  // namespace radfmm
