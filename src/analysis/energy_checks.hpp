#pragma once
// The physical sanity checks of a discrete operator (method.md, section 1;
// issue 4): its row sums sum_j F_ij (at most 1; exactly 1 in a closed room
// with exact form factors) and the furnace test, uniform E and rho, where
// after k Jacobi steps R = E (1 + rho + ... + rho^k) in a closed room.

#include "methods/gather_operator.hpp"
#include "scene/patches.hpp"

namespace radfmm {

// sum_j F_ij for every receiver i (one apply to the ones field). #N.
Eigen::VectorXd rowSums(GatherOperator& op, Index n);

struct FurnaceResult {
  double rho = 0.0;
  int iterations = 0;
  double expected = 0.0;           // 1 + rho + ... + rho^k (E = 1)
  Eigen::VectorXd radiosity;       // #N, channel 0 (all channels are equal)
  // |R_i - expected| / (expected - 1): the error as a fraction of the
  // reflected term (E is exact by construction). #N.
  Eigen::VectorXd reflectedError;
};

// The furnace on the geometry of `patches` (its own rho and E ignored):
// E = 1 and reflectance `rho` everywhere, `iterations` Jacobi steps through
// `op`, which must have been built on the same geometry. Meaningful in a
// closed scene; in an open one it measures what leaks out.
FurnaceResult furnace(GatherOperator& op, const Patches& patches, double rho, int iterations);

}  // namespace radfmm
