#pragma once
// Flat leaves (issue 11, part 5: each node gets the cheapest model exact
// for it). A planar leaf (methods/planar_nodes.hpp) whose patches lie in one
// coordinate plane of its cube, xi_k the same for every row (each of B's
// walls but the bilinear one, and the light), has Chebyshev weights
// (methods/chebyshev.hpp) that factor with xi_k shared: for the axes u < v
// other than k and point a = (a_u, a_v, a_k),
//
//   S_a(xi) = S(x_au, xi_u) S(x_av, xi_v) w_k(a_k),   w_k = S(., xi_k),
//
// and with a half second moment m (cubeWeights' moment rule)
//
//   S_a + m : Hess S_a = A(a_u, a_v) w_k(a_k) + B(a_u, a_v) dd_k(a_k) + C(a_u, a_v) d_k(a_k),
//   A = w_u w_v + m_uu dd_u w_v + m_vv w_u dd_v + 2 m_uv d_u d_v,
//   B = m_kk w_u w_v,   C = 2 (m_uk d_u w_v + m_vk w_u d_v).
//
// So P2M sums p^2 weights a row (3 p^2 with moments) instead of p^3 and
// expands the sums along k once per leaf; L2P contracts the local along k
// once per leaf, then takes p^2 weights a row. The same sums as the full
// weights, in another order, to within the shared xi_k's tolerance.
//
// "Shared": every row's xi_k (its centre's coordinate in the cube's units,
// as mlfmm's leafWeights computes it) within kFlatTolerance of the first
// row's, which the flat form takes for all. That admits a flat wall's
// rounding noise in double (B's back wall, z = 559.2 interpolated over its
// grid, 1e-13 off, a leaf's half width 1 to 100 mm); a weight moves by at
// most |S'| kFlatTolerance <= (2/p) sum_{k<p} k^2 kFlatTolerance (12
// tolerances at p = 5, 57 at p = 10): 1.2e-10 at p = 5, about three
// orders below float's rounding; in double B's actual 1e-13 moves a
// weight by about 1e-12. In float the rows' coordinates are equal or an
// ulp apart (1e-7 of the coordinate, above the tolerance: such a leaf
// keeps the full weights).

#include <vector>

#include <Eigen/Core>

#include "boxes/box_tree.hpp"
#include "core/types.hpp"
#include "methods/chebyshev.hpp"
#include "methods/planar_nodes.hpp"

namespace radfmm {

constexpr double kFlatTolerance = 1e-11;

struct FlatLeaves {
  std::vector<signed char> axis;  // #nodes: k, or -1 where the node is not a flat leaf
  std::vector<double> xi;         // #nodes: the shared xi_k in [-1, 1] (0 where not flat)

  bool empty() const { return axis.empty(); }
  bool flat(int node) const { return !axis.empty() && axis[static_cast<size_t>(node)] >= 0; }
  Index count() const;  // flat leaves
};

// The flat leaves among the planar leaves of `tree`, from the sorted rows'
// centres (#N each, the tree's row order, in the kernel frame)
template <typename Real>
FlatLeaves flatLeaves(const BoxTree& tree, const PlanarNodes& planar, const Real* x, const Real* y, const Real* z);

// A row's weights in a flat leaf of axis k: out[p^2] = S(x_au, xi_u) S(x_av, xi_v)
// at a_u p + a_v, or with m (6 numbers, as cubeWeights) out[3 p^2] = [A | B | C].
// xi[k] is not read. Row by row: mlfmm makes a leaf's rows at once
// (methods/leaf_weights.hpp), checked against this.
template <typename Real>
void flatRowWeights(const ChebyshevBasis& basis, int k, const Real xi[3], const Real* m, Real* out);

// P2M's expansion along k: out (P by cols) from the rows' sums of
// flatRowWeights times their values, sums (p^2 by cols, or 3 p^2 by cols
// with moments: [A | B | C] stacked).
template <typename Real>
void expandFlat(const ChebyshevBasis& basis, int k, double xik, bool moments,
                const Eigen::Ref<const Eigen::Matrix<Real, Eigen::Dynamic, Eigen::Dynamic>>& sums,
                Eigen::Ref<Eigen::Matrix<Real, Eigen::Dynamic, Eigen::Dynamic>> out);

// L2P's contraction along k: out (p^2 by cols) = sum_ak w_k(a_k) local(a, .),
// local P by cols; a row's values are then flatRowWeights (no moments) times out.
template <typename Real>
void contractFlat(const ChebyshevBasis& basis, int k, double xik,
                  const Eigen::Ref<const Eigen::Matrix<Real, Eigen::Dynamic, Eigen::Dynamic>>& local,
                  Eigen::Ref<Eigen::Matrix<Real, Eigen::Dynamic, Eigen::Dynamic>> out);

}  // namespace radfmm
