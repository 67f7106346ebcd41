#pragma once
// Output options checked before any work, so that a long run does not fail
// at its end on a path it could never write.

#include <string>

namespace radfmm::cli {

// An InputError naming `option` when the folder of `path` does not exist or
// is not writable; nothing for an empty path (the option was not given).
void checkWritable(const std::string& path, const char* option);

}  // namespace radfmm::cli
