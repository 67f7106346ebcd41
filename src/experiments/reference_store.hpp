#pragma once
// Direct references as keyed artefacts of the results store (issue 13,
// part 3): the direct solution of a (scene, N, form factor, iterations or
// tolerance) is computed once and read back by every later configuration,
// experiment, shard or MPI rank that needs it, instead of once per process.
//
// Files: RESULTS/references/KEY.ref, KEY the FNV-1a hash of the
// reference's description, which names everything the solution depends on:
// the scene file's contents, N, how it was solved, the form factor, and
// the build's commit and dirty flag (a reference of other code is another
// reference, as runs are reused only by their commit). A file holds a text
// header (format, the description itself, rows) and the rows x 3 doubles;
// one whose header does not match the description (a hash collision, a
// truncated copy) is computed again, never trusted.
//
// Concurrent processes (shards of one sweep started together, MPI ranks
// on shared storage) that miss the same reference do not all compute it:
// the first creates KEY.lock (O_EXCL) and computes; the others wait for
// KEY.ref to appear. A lock whose process is gone (same host, pid not
// alive) is taken over; one held longer than kLockPatienceSeconds by
// another host is ignored with a warning, and the reference computed here.
// Writes are atomic (core/atomic_file.hpp): a reader sees a whole file or none.

#include <filesystem>
#include <functional>
#include <optional>
#include <string>

#include "core/types.hpp"

namespace radfmm {

inline constexpr double kLockPatienceSeconds = 3600.0;

class ReferenceStore {
 public:
  explicit ReferenceStore(std::filesystem::path folder) : folder_(std::move(folder)) {}

  // The reference described by `description` (rows x 3), read from the
  // store, or computed by `compute` and stored.
  RgbField get(const std::string& description, long rows, const std::function<RgbField()>& compute);

  // The file of a description (whether or not it exists).
  std::filesystem::path file(const std::string& description) const;

  int computed() const { return computed_; }
  int loaded() const { return loaded_; }

 private:
  std::optional<RgbField> read(const std::filesystem::path& file, const std::string& description,
                               long rows) const;
  void write(const std::filesystem::path& file, const std::string& description,
             const RgbField& values) const;

  std::filesystem::path folder_;
  int computed_ = 0, loaded_ = 0;
};

// FNV-1a (64 bit) of a file's bytes as 16 hex digits: a scene file's part of
// a description. Throws InputError when the file cannot be read.
std::string fileDigest(const std::filesystem::path& file);

}  // namespace radfmm
