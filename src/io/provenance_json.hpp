#pragma once
// Provenance of a run, for every results file: what built the binary, from
// which commit, on which machine, when, with how many threads.

#include <nlohmann/json.hpp>

namespace radfmm {

nlohmann::json provenanceJson();

// Peak resident memory of this process so far, in bytes (getrusage).
long peakMemoryBytes();

}  // namespace radfmm
