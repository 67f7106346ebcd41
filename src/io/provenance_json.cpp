#include "io/provenance_json.hpp"

#include <omp.h>
#include <sys/resource.h>
#include <unistd.h>

#include "core/build_info.hpp"

namespace radfmm {

nlohmann::json provenanceJson() {
  char host[256] = {};
  ::gethostname(host, sizeof host - 1);
  return {{"version", version()},
          {"git_commit", gitCommit()},
          {"git_dirty", gitDirty()},
          {"compiler", compilerId()},
          {"build_type", buildType()},
          {"flags", compilerFlags()},
          {"cpu", cpuModel()},
          {"host", host},
          {"threads", omp_get_max_threads()},
          {"date", utcNow()}};
}

long peakMemoryBytes() {
  rusage usage{};
  ::getrusage(RUSAGE_SELF, &usage);
  return usage.ru_maxrss * 1024L;  // Linux reports kilobytes
}

}  // namespace radfmm
