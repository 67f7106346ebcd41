#pragma once
// Why the spectral radius of D F can exceed 1, for the messages of both
// solvers. The solvers see only the operator, not the form-factor rule that
// built it, so the text names both rules.

namespace radfmm {

inline constexpr const char* kSpectralRadiusAboveOneHint =
    "the spectral radius of D F exceeds 1, where the system has no physical solution. With "
    "--form-factor point (Eq. 2 for every pair, method.md section 1) close pairs across concave "
    "edges are overestimated and row sums of F exceed 1 (inside a closed faceted sphere about "
    "1 + 2.65 / N). With --form-factor polygon the far pairs' point-rule error still leaves row "
    "sums up to about 1 + 5e-4 in a closed cube at the default --near-tol 1e-2 (1 + 1.5e-3 with "
    "--polygon-threshold 4), so a reflectance near 1 can still exceed it; a smaller --near-tol "
    "or --polygon-threshold inf (every pair exact, row sums <= 1) brings it to 1. "
    "Lower the reflectance, or use the polygon rule with a smaller --near-tol";

}  // namespace radfmm
