#pragma once
// Output paths checked before any work, so that a run that cannot write a
// result fails at once and writes nothing (outputs themselves are written
// whole or not at all: core/atomic_file.hpp).

#include <initializer_list>
#include <string>
#include <string_view>
#include <utility>

namespace radfmm::cli {

// Throws InputError "<option> <path>: ..." when the folder does not exist or
// is not writable, or the name does not end in `extension` (e.g. ".ply",
// any case; empty: any name). An empty path (option not given) passes.
void checkOutputPath(const std::string& path, const char* option,
                     std::string_view extension = {});

// Throws InputError when two of the given outputs name the same file: the
// later write would replace the earlier.
void checkDistinctOutputs(std::initializer_list<std::pair<const char*, std::string>> outputs);

}  // namespace radfmm::cli
