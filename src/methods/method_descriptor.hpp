#pragma once
// What the harness knows of each method, in one table (issue 11, part 1):
// its CLI name, the options it reads, the apply-time exponent the seed and
// method.md (section 4) expect of it, and whether it is the reference the
// others are measured against. The CLI, the experiment runner, the summary
// and the fits ask this table instead of comparing names.

#include <span>
#include <string_view>

namespace radfmm {

struct MethodDescriptor {
  std::string_view name;   // as the CLI and experiment files spell it
  std::string_view title;  // as tables and plots print it
  bool boxes;              // reads --boxes, --proxies, --checks, --radius, --fit-cutoff
  bool sExpansion;         // reads --s-proxy, --s-check (S-expansions: P2M)
  bool rExpansion;         // reads --r-proxy, --r-check (R-expansions: R-fit, L2P)
  double expectedExponent; // of the time per apply in N: the seed's Figures 9-10
  bool reference;          // the exact O(N^2) sum: references and extrapolation
};

// Every method, in the order the CLI lists them.
std::span<const MethodDescriptor> methodDescriptors();

// The descriptor named `name`, or nullptr.
const MethodDescriptor* findMethod(std::string_view name);

// The descriptor named `name`; an InputError naming `option` and the valid
// names otherwise.
const MethodDescriptor& methodDescriptor(std::string_view name,
                                         std::string_view option = "--method");

}  // namespace radfmm
