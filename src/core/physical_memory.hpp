#pragma once
// The machine's physical memory, for refusing work that cannot fit before
// allocating it.

namespace radfmm {

double physicalMemoryBytes();

}  // namespace radfmm
