#include "methods/method_descriptor.hpp"

#include <fmt/format.h>

#include <array>
#include <string>

#include "core/error.hpp"

namespace radfmm {

namespace {

// Expected exponents: direct O(N^2); pre-FMM O(N^1.5) at its best K;
// SLFMM close to O(N^(4/3)), as the seed measured (method.md, section 4);
// mlfmm O(N) on planar walls by construction, issue 11's target exponent
// 1.1 (scene A's terminators may make it super-linear: measured, not assumed).
constexpr std::array<MethodDescriptor, 5> kMethods = {{
    {"direct", "direct", false, false, false, 2.0, true},
    {"pre-fmm-s", "pre-FMM S", true, true, false, 1.5, false},
    {"pre-fmm-r", "pre-FMM R", true, false, true, 1.5, false},
    {"slfmm", "SLFMM", true, true, true, 4.0 / 3.0, false},
    {"mlfmm", "MLFMM", false, false, false, 1.1, false},
}};

}  // namespace

std::span<const MethodDescriptor> methodDescriptors() { return kMethods; }

const MethodDescriptor* findMethod(std::string_view name) {
  for (const auto& m : kMethods) {
    if (m.name == name) return &m;
  }
  return nullptr;
}

const MethodDescriptor& methodDescriptor(std::string_view name, std::string_view option) {
  if (const MethodDescriptor* m = findMethod(name)) return *m;
  std::string names;
  for (const auto& m : kMethods) names += (names.empty() ? "" : ", ") + std::string(m.name);
  throw InputError(fmt::format("{}: '{}' is not one of {}", option, name, names));
}

}  // namespace radfmm
