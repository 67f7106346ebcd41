#include "core/physical_memory.hpp"

#include <unistd.h>

namespace radfmm {

double physicalMemoryBytes() {
  return static_cast<double>(::sysconf(_SC_PHYS_PAGES)) *
         static_cast<double>(::sysconf(_SC_PAGESIZE));
}

}  // namespace radfmm
