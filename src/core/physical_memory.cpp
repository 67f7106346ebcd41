#include "core/physical_memory.hpp"

#include <unistd.h>

#include <limits>

namespace radfmm {

double physicalMemoryBytes() {
  const long pages = ::sysconf(_SC_PHYS_PAGES);
  const long size = ::sysconf(_SC_PAGESIZE);
  // Unknown (sysconf failed): no limit rather than refusing everything
  if (pages <= 0 || size <= 0) return std::numeric_limits<double>::infinity();
  return static_cast<double>(pages) * static_cast<double>(size);
}

}  // namespace radfmm
