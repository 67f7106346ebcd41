#pragma once
// Direct references as keyed artefacts of the results store (issue 13,
// part 3): the direct solution of a (scene, N, form factor, iterations or
// tolerance) is computed once and read back by every later configuration,
// experiment, shard or MPI rank that needs it, instead of once per process.
//
// Files: RESULTS/references/KEY.ref, KEY the FNV-1a hash of the
// reference's description, which names everything the solution depends on:
// the scene file's contents, N, how it was solved, the form factor, and
// the code that solved it (CodeIdentity: a reference of other code is
// another reference, as runs are reused only by their commit). A file holds
// a text header (format, the description itself, rows) and the rows x 3
// doubles; one whose header does not match the description (a hash
// collision, a truncated copy) is computed again, never trusted.
//
// Concurrent processes (shards of one sweep started together, MPI ranks
// on shared storage) that miss the same reference do not all compute it:
// the one that holds flock(2) on KEY.lock computes, the others poll (5 ms
// doubling to 200 ms) for KEY.ref or the lock (or, through tryGet, go on
// with other work and ask again later). The kernel drops the lock
// when its holder exits however it exits, so a dead holder's lock is never
// guessed at from the file's contents (which say "host pid" only for the
// message of a waiter). What holds on shared storage across hosts: see
// ReferenceLock in reference_store.cpp. A lock held longer than
// kLockPatienceSeconds (a holder that hangs) is ignored with a warning, and
// the reference computed here.
// Writes are atomic (core/atomic_file.hpp): a reader sees a whole file or none.

#include <filesystem>
#include <functional>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "core/types.hpp"

namespace radfmm {

inline constexpr double kLockPatienceSeconds = 3600.0;

// The code a reference was computed by, part of its key. A build of a
// committed tree is its commit: every build of that commit, on any host,
// shares its references. A dirty build (uncommitted changes at build time)
// is the digest of its executable as well: two different uncommitted trees
// of one commit share nothing, while the ranks and shards running one
// executable share everything.
struct CodeIdentity {
  std::string commit;
  bool dirty = false;
  std::string executable;  // FNV-1a of the executable's bytes; used only when dirty
};

// This process's code: the build's commit and dirty flag (core/build_info.hpp)
// and, in a dirty build, the digest of /proc/self/exe, read once. Without a
// readable /proc/self/exe a dirty build's identity is unique to this process
// (host, pid, start time): its references are then never reused.
const CodeIdentity& thisCode();

// Whether a run's provenance (git_commit, git_dirty, executable_digest) is
// of `code`: the same commit and dirty flag and, for a dirty build, the same
// executable (two uncommitted trees at one commit are different code; a
// run of a dirty build without a digest is of no code now).
bool producedBy(const nlohmann::json& provenance, const CodeIdentity& code);

class ReferenceStore {
 public:
  explicit ReferenceStore(std::filesystem::path folder) : folder_(std::move(folder)) {}
  ReferenceStore(std::filesystem::path folder, CodeIdentity code)
      : folder_(std::move(folder)), code_(std::move(code)) {}

  // The reference described by `description` (rows x 3), read from the
  // store, or computed by `compute` and stored.
  RgbField get(const std::string& description, long rows, const std::function<RgbField()>& compute);

  // The same without waiting: nullopt when another process holds the
  // reference's lock (computes it now), so that a sweep's shard can run
  // other configurations meanwhile and ask again later (runner.cpp).
  std::optional<RgbField> tryGet(const std::string& description, long rows,
                                 const std::function<RgbField()>& compute);

  // How many tryGet calls found the reference being computed elsewhere.
  int busy() const { return busy_; }

  // The file of a description (whether or not it exists).
  std::filesystem::path file(const std::string& description) const;

  // How this store's references are shared, for a run's output line: empty
  // for a clean build, else which executable a dirty build shares them with.
  std::string sharing() const;

  int computed() const { return computed_; }
  int loaded() const { return loaded_; }

 private:
  const CodeIdentity& code() const { return code_ ? *code_ : thisCode(); }
  std::optional<RgbField> read(const std::filesystem::path& file, const std::string& description,
                               long rows) const;
  void write(const std::filesystem::path& file, const std::string& description,
             const RgbField& values) const;
  // get (wait) and tryGet (no wait)
  std::optional<RgbField> obtain(const std::string& description, long rows,
                                 const std::function<RgbField()>& compute, bool wait);

  std::filesystem::path folder_;
  std::optional<CodeIdentity> code_;  // none: thisCode(), read when first needed
  int computed_ = 0, loaded_ = 0, busy_ = 0;
};

// FNV-1a (64 bit) of a file's bytes as 16 hex digits: a scene file's part of
// a description. Throws InputError when the file cannot be read.
std::string fileDigest(const std::filesystem::path& file);

}  // namespace radfmm
