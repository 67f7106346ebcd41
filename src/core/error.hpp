#pragma once
// Errors a user can act on. InputError names where the bad input is (a file,
// a JSON path such as `shapes[2].radius`, or an option) and what is wrong;
// the CLI prints it as one line and exits non-zero.

#include <stdexcept>
#include <string>

namespace radfmm {

// The message on one printable line: control characters that came from the
// input (a JSON key "a\nb", a file name) are shown escaped, "\n" or "\x01".
inline std::string oneLine(const std::string& text) {
  constexpr char kHex[] = "0123456789abcdef";
  std::string out;
  out.reserve(text.size());
  for (const char c : text) {
    const auto u = static_cast<unsigned char>(c);
    if (c == '\n') {
      out += "\\n";
    } else if (c == '\r') {
      out += "\\r";
    } else if (c == '\t') {
      out += "\\t";
    } else if (u < 0x20 || u == 0x7f) {
      out += "\\x";
      out += kHex[u >> 4];
      out += kHex[u & 0xf];
    } else {
      out += c;
    }
  }
  return out;
}

class InputError : public std::runtime_error {
 public:
  explicit InputError(const std::string& message) : std::runtime_error(oneLine(message)) {}
};

// A numerical failure of a run (divergence, no convergence within the cap).
class SolveError : public std::runtime_error {
 public:
  explicit SolveError(const std::string& message) : std::runtime_error(message) {}
};

}  // namespace radfmm
