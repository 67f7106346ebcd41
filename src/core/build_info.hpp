#pragma once
// What built this binary, for provenance in every result and `--version`.

#include <string>

namespace radfmm {

const char* version();
const char* gitCommit();  // full hash of HEAD at build time, or "unknown"
bool gitDirty();          // tracked files differed from HEAD at build time
const char* compilerId();
const char* compilerFlags();
const char* buildType();

// One line: "radfmm 0.1.0 (commit abc123[-dirty], GNU 12.2.0, -O3 ...)".
std::string versionLine();
// Model name of the CPU from /proc/cpuinfo, or "unknown".
std::string cpuModel();
// UTC time now, ISO 8601.
std::string utcNow();

}  // namespace radfmm
