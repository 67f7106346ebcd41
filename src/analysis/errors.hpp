#pragma once
// Error of a result against a reference (the seed's two figures, max abs and
// mean abs error, plus relative L2), per colour channel and over all three.
//
// The one definition every command uses (`compare`, `render
// --error-against`, the experiment runner): with e_ic = |R_ic - R*_ic| over
// the N patches and the channels c of r, g, b,
//   max_abs  = max over i, c of e_ic
//   mean_abs = (1 / 3N) sum over i, c of e_ic   (per channel: (1 / N) sum_i e_ic)
//   rel_l2   = |R - R*|_2 / |R*|_2 over all 3N entries (0 when both are zero)
// Patches are not weighted by area: the seed's figures count triangles.

#include <array>

#include <nlohmann/json.hpp>

#include "io/result_csv.hpp"

namespace radfmm {

struct ErrorStats {
  double maxAbs = 0.0;   // max_i |R_i - R*_i|
  double meanAbs = 0.0;  // mean_i |R_i - R*_i|
  double relL2 = 0.0;    // |R - R*|_2 / |R*|_2 (0 when both are zero)
};

struct ErrorReport {
  std::array<ErrorStats, 3> channel;  // r, g, b
  ErrorStats all;                     // over every patch and channel
  Index patches = 0;
};

// Errors of `result` against `reference` (both #N by 3).
ErrorReport compareRadiosity(const RgbField& result, const RgbField& reference);

// Checks that two result tables hold the same patches: same count, same
// ids, centres equal to a relative 1e-9 of the reference's extent. A
// mismatch is an InputError naming both and the first bad row.
void checkSamePatches(const ResultTable& result, const ResultTable& reference,
                      const std::string& resultName, const std::string& referenceName);

// The same for two result files, after checkSamePatches.
ErrorReport compareResults(const ResultTable& result, const ResultTable& reference,
                           const std::string& resultName, const std::string& referenceName);

nlohmann::json toJson(const ErrorReport& report);

}  // namespace radfmm
