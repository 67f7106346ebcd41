#pragma once
// The machine's physical memory, for refusing work that cannot fit before
// allocating it.

namespace radfmm {

// Bytes of RAM (sysconf; cgroup limits are not read); infinity when unknown.
double physicalMemoryBytes();

}  // namespace radfmm
