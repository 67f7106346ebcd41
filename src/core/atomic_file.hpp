#pragma once
// Output files appear whole or not at all: contents go to a temporary file
// beside the target, which is renamed over it only after a successful write.
// A failure (exception, full disk) removes the temporary and leaves no file.

#include <filesystem>
#include <functional>
#include <ostream>

namespace radfmm {

void writeFileAtomically(const std::filesystem::path& target,
                         const std::function<void(std::ostream&)>& write);

}  // namespace radfmm
