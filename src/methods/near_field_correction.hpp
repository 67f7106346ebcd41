#pragma once
// The exact near field (issue 4) as a correction on top of any method:
//
//   F_polygon x = F_point x + C x,   C_ij = F_exact(c_i, n_i -> T_j) - F_point_ij
//
// over the near pairs |c_i - c_j| < threshold * size_j, zero elsewhere.
// Every method (the direct sum and the near field of the fast methods,
// which hold these pairs in their P2P) keeps its vectorised point-rule loop
// and adds C x, a sparse product precomputed in setup (C does not depend on
// the radiosities). So each fast method is compared with a direct method
// that uses the same form factor, through the same C.

#include <memory>
#include <vector>

#include <Eigen/SparseCore>

#include "methods/form_factor_rule.hpp"
#include "methods/gather_operator.hpp"
#include "scene/patches.hpp"

namespace radfmm {

struct NearFieldCorrection {
  Eigen::SparseMatrix<double, Eigen::RowMajor> c;  // #rows by N
  double threshold = 0.0;
  Index candidatePairs = 0;  // pairs within the threshold; C stores those where the rules differ
  double setupSeconds = 0.0;

  Index pairs() const { return c.nonZeros(); }
  std::size_t bytes() const;
};

// C for receivers `rows` (all patches when empty), in the order given.
// Throws InputError when the pairs would not fit in memory (threshold too
// large for N), before allocating them.
NearFieldCorrection makeNearFieldCorrection(const Patches& patches, double threshold,
                                            const std::vector<Index>& rows = {});

// The longest edge of each triangle: the "size" the threshold counts in. #N.
Eigen::VectorXd triangleSizes(const Patches& patches);

// `inner` (a point-rule operator) plus C x, timed as the stage "near-exact".
std::unique_ptr<GatherOperator> withExactNearField(std::unique_ptr<GatherOperator> inner,
                                                   NearFieldCorrection correction);

}  // namespace radfmm
