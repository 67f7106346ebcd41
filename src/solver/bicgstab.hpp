#pragma once
// BiCGSTAB (van der Vorst 1992) for (I - D F) R = E, Eq. (5) of method.md,
// on the same gather operator y = F x that Jacobi uses: Eigen's BiCGSTAB
// with a matrix-free operator (Eigen's "Matrix-free solvers" page), no
// preconditioner (the diagonal of I - D F is 1, so Jacobi preconditioning
// would change nothing), started from R = E as Jacobi is.
//
// Near rho = 1 Jacobi needs about ln(1/tol) / (1 - rho) steps; BiCGSTAB's
// count depends on the spread of the spectrum of D F rather than on its
// radius, for two applies of F per iteration.
//
// Stopping rule: the relative residual |E_c - (I - D_c F) R_c| / |E_c| of
// every channel c at or below the tolerance. Eigen stops on its recursively
// updated residual (with the channels stacked, on the stacked residual of
// the channels each scaled to about unit |E_c|, asked for a tolerance small
// enough to bound each); after it, one more apply computes the true
// residual of each channel, and a true residual above the tolerance is a
// SolveError (an operator whose products are not linear to that accuracy,
// such as --precision float near rho = 1) rather than a restart that would
// hide it. Jacobi's update size is the residual divided by |R| instead
// (R^(k+1) - R^(k) is the residual of R^(k)), Frobenius over all channels;
// since F, D and E are non-negative, R >= E and |R| >= |E|, so at the same
// tolerance BiCGSTAB's rule is the stricter of the two.

#include <functional>
#include <string>
#include <vector>

#include "methods/gather_operator.hpp"
#include "scene/patches.hpp"

namespace radfmm {

// How the three colour channels, independent systems with one operator F,
// share Eigen's solver, which takes one vector right-hand side.
enum class ChannelCoupling {
  // One solve of the 3N system diag(I - D_r F, I - D_g F, I - D_b F): each
  // product is one apply of F to all three channels.
  Stacked,
  // One solve per channel: each product applies F to one channel (the other
  // two zero), and an apply costs the same for one channel as for three, so
  // this takes about three times the applies of Stacked.
  Separate,
};

struct BicgstabOptions {
  double tolerance =
      1e-6;  // > 0: stop when every channel's |E_c - (I - D_c F) R_c| / |E_c| <= this
  int maxIterations = 10000;  // cap per solve: a budget of 2 * maxIterations + 1 applies (and one
                              // more for the check of the true residual)
  ChannelCoupling channels = ChannelCoupling::Stacked;
};

// One product y = F x inside the solver.
struct ApplyRecord {
  double seconds = 0.0;
  std::vector<StageTime> stages;
};

struct BicgstabResult {
  RgbField radiosity;  // #N by 3
  int iterations = 0;  // BiCGSTAB iterations (two applies each), summed over the solves
  std::vector<ApplyRecord> applies;  // every F x: the initial residuals' and the check's included
  // Eigen's recursive estimate at the stop, bounding every channel's
  // |E_c - (I - D_c F) R_c| / |E_c| (stacked: |r'| / min_c |E_c'| over the
  // scaled channels; separate: the largest over the solves)
  double residual = 0.0;
  // The same, true: the largest over the channels from one more apply (0
  // when E = 0: no apply)
  double trueResidual = 0.0;
  bool converged = false;  // true whenever a result is returned (failures throw)
};

using ApplyCallback = std::function<void(int apply, const ApplyRecord&)>;

// Throws InputError for a tolerance that is not positive or a cap below 1;
// SolveError on breakdown (a non-finite iterate: a zero denominator in the
// recurrence, or a non-finite product), when the cap is reached above the
// tolerance (naming the residual reached), when the solution has negative
// radiosities, i.e. the spectral radius of D F exceeds 1, and when the true
// residual is above the tolerance.
BicgstabResult solveBicgstab(GatherOperator& gather, const Patches& patches,
                             const BicgstabOptions& options, const ApplyCallback& onApply = {});

std::string channelCouplingName(ChannelCoupling coupling);
// "stacked" or "separate"; anything else is an InputError naming --bicgstab-channels.
ChannelCoupling parseChannelCoupling(const std::string& name);

}  // namespace radfmm
