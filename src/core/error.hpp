#pragma once
// Errors a user can act on. InputError names where the bad input is (a file,
// a JSON path such as `shapes[2].radius`, or an option) and what is wrong;
// the CLI prints it as one line and exits non-zero.

#include <stdexcept>
#include <string>

namespace radfmm {

class InputError : public std::runtime_error {
 public:
  explicit InputError(const std::string& message) : std::runtime_error(message) {}
};

// A numerical failure of a run (divergence, no convergence within the cap).
class SolveError : public std::runtime_error {
 public:
  explicit SolveError(const std::string& message) : std::runtime_error(message) {}
};

}  // namespace radfmm
