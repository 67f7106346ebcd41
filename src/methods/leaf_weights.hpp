#pragma once
// The interpolation weights of a leaf's rows (P2M's and L2P's W), computed
// for all rows at once: the basis' 1-D weights by the Chebyshev recurrence
// vectorised over the rows (ChebyshevBasis::weightsOfPoints), then their
// products column by column. The same numbers as cubeWeights and
// flatRowWeights row by row (methods/chebyshev.hpp, methods/flat_leaves.hpp),
// which a profile of scene B at N = 1e6 found taking about 13% of an apply
// in scalar code, one row at a time (README, "Leaf weights").

#include <Eigen/Core>
#include <array>
#include <vector>

#include "core/types.hpp"
#include "methods/chebyshev.hpp"

namespace radfmm {

// A leaf's weights, #rows by P (or by p^2, 3 p^2 on a flat leaf), by columns
template <typename Real>
using LeafWeightMatrix = Eigen::Matrix<Real, Eigen::Dynamic, Eigen::Dynamic>;

// The rows' coordinates in the cube's units and, with moments, their half
// second moments in them (as cubeWeights' m), one array per component:
// xi[k][r], m[e][r] (m read only with moments).
template <typename Real>
struct LeafRows {
  std::array<std::vector<Real>, 3> xi;
  std::array<std::vector<Real>, 6> m;
  bool moments = false;
  Index rows() const { return static_cast<Index>(xi[0].size()); }
};

// out = the rows' weights: cubeWeights' for flatAxis < 0, else
// flatRowWeights' for that axis. scratch: the 1-D weights, reused.
template <typename Real>
void leafRowWeights(const ChebyshevBasis& basis, const LeafRows<Real>& rows, int flatAxis,
                    std::vector<Real>& scratch, LeafWeightMatrix<Real>& out);

}  // namespace radfmm
