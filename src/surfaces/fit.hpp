#pragma once
// The fit of Eq. (9), A x = b (method.md, section 3): proxy radiosities x
// chosen so that, seen from the check triangles, the proxies act like the
// sources they stand for. A is over-determined and ill-conditioned, so it is
// solved through a truncated-SVD pseudo-inverse (as exafmm-t and PVFMM do),
// never through the normal equations, which square the condition number.

#include "core/types.hpp"
#include "surfaces/surface.hpp"

namespace radfmm {

// F(receiver m <- source p) by Eq. (2), through kernel/form_factor.hpp's
// pointFormFactor so the fits use the one kernel every method uses:
// A_p * cos_m * cos_p / (pi r^2). #receivers by #sources; both surfaces in
// the same frame.
Eigen::MatrixXd formFactorMatrix(const Surface& receivers, const Surface& sources);

struct FitStats {
  // sigma_max / sigma_min over all singular values (inf if sigma_min = 0)
  double conditionNumber = 0.0;
  Index rank = 0;  // singular values kept
  // sigma_max / (smallest kept sigma): the pseudo-inverse's amplification,
  // at most 1 / cutoff (0 when nothing is kept)
  double keptConditionNumber = 0.0;
  Index rows = 0;  // of the fitted matrix (checks)
  Index cols = 0;  // (proxies)
  double sigmaMax = 0.0;
};

// Truncation of the fit's pseudo-inverse, relative to sigma_max, chosen by
// measurement. Relative L2 error of the expansions (boxes of
// tests/test_expansions_setup.hpp: "corner" 384 patches on three walls,
// "mixed" corner plus a ball, 464, "ball" 320; receivers or sources in the
// ring of far boxes at D h; S-xyz / S-ico: S-expansion, subset proxies,
// icosa-xyz / icosa checks; R: R-expansion, subset checks; M = 4P; then P,
// radius in h, D), and the rank kept:
//   cutoff                   0      1e-12  1e-10  1e-8   1e-7   1e-6   1e-5   1e-4   1e-2
//   S-xyz corner  80 5.2 D8  1.1e-4 1.1e-4 1.1e-4 1.1e-4 1.1e-4 1.1e-4 5.6e-5 5.4e-5 7.3e-4
//   S-xyz mixed   80 5.2 D8  1.1e-3 1.1e-3 1.1e-3 1.1e-3 1.1e-3 1.1e-3 1.1e-3 1.1e-3 6.6e-3
//   R     corner  80 5.2 D8  1.1e-5 1.1e-5 1.1e-5 1.1e-5 1.1e-5 1.2e-5 1.7e-5 2.8e-5 1.7e-3
//   S-xyz corner 320 5.2 D4  1.2e+1 4.0e-1 1.2e-2 6.5e-4 4.2e-4 1.1e-4 8.3e-5 7.3e-5 1.4e-3
//     rank                   320    317    298    254    211    163    112    63     13
//   S-xyz mixed  320 2.95 D4 1.1e-1 1.1e-1 1.1e-1 8.1e-3 1.5e-3 9.8e-4 1.3e-4 7.8e-5 9.0e-4
//   S-ico corner 320 2.95 D8 1.1e+0 2.5e-3 2.2e-4 1.6e-5 7.7e-6 8.5e-6 1.1e-5 2.2e-5 1.3e-3
//   R     corner 320 5.2 D8  1.0e-3 3.5e-6 4.7e-6 7.0e-6 8.8e-6 1.1e-5 1.4e-5 2.7e-5 1.6e-3
//   R     ball   160 5.2 D8  1.6e-13 (every cutoff to 1e-6)             9.9e-5 5.8e-4 1.1e-2
//   worst of 108 cases,      1.6e5  7.7e3  7.7e3  302    61     12.6   2.4e3  5.8e3  1.1e5
//   error / max(case best, 1e-7)
// (108 cases: the three boxes, P = 80, 160, 320, S with icosa-xyz and icosa
// checks and R, radii 5.2 h and 2.95 h, D = 4 and 8.) With the seed's
// P = 80 (condition numbers 2e2 to 1e8) every cutoff up to 1e-6 gives the
// same errors, or smaller ones (S-ico corner at 4 h: 4.2e-4 down to
// 1.4e-4). With P = 160 or 320 (condition up to 1e16; neighbouring patches
// on a wall are nearly the same column) small cutoffs let the fit use
// directions the checks barely see, which the receivers do see: kernel (2)
// is not harmonic, so matching it on one sphere does not pin it elsewhere.
// Cutoffs of 1e-5 and above break fits that are exact (ball R). 1e-6 is the
// only value within 13x of every case's best. The FMM codes' 4 * machine-eps
// is far into the noisy end for this kernel. At 1e-6 the S-proxy values
// stay within 35x of the source values, and evaluating the proxies in float
// changed no error above by more than rounding.
inline constexpr double kDefaultFitCutoff = 1e-6;

// The pseudo-inverse (#cols by #rows) of `a` (#rows by #cols) by SVD
// (BDCSVD), with the singular values below cutoff * sigma_max zeroed
// (cutoff >= 0; 0 keeps every non-zero one). A zero or empty matrix gives
// a zero pseudo-inverse of rank 0. `stats` receives the condition number,
// rank and shape.
Eigen::MatrixXd regularisedPseudoInverse(const Eigen::MatrixXd& a, double cutoff, FitStats& stats);

}  // namespace radfmm
