#pragma once
// A bilinear grid with itself (issue 11): a closed-form bound on every
// receiver's sum of |F_ij| over the grid's other triangles, under every
// rule an operator may give a pair (the point rule, the moment rule, the
// 6- and 4-point source rules, the exact point-to-triangle factor), so
// that mlfmm's mixed-pair budget (mixed_pairs.hpp) can drop the whole
// pair at the cost of that bound, before its traversal: no boxes, screens,
// checks, far field or near field for it. Scene B's left wall (3.2 mm off
// planar) against itself is the case: the box bounds call its node pairs
// mixed at every level, and at N = 1e6 they were 48% of the exact checks'
// patch pairs (1.29e9) and most of the near field's, for a sum the bound
// puts at 4.6e-6 of the sources' largest radiosity.
//
// The closed form. With the grid of scene/bilinear_grid.hpp, triangle i
// has its right-angle corner (U_i, V_i) in parameter space and L_i, the
// affine map of its parameters onto its plane through its three vertices.
// P - L_i is bilinear, vanishes at i's vertices and has P's uv term, so
//
//   P(s, t) - L_i(s, t) = tw (s - U_i)(t - V_i)      exactly.
//
// c_i and every L_i(q) lie in i's plane, so with c_j the mean of j's
// vertices q_k,
//
//   a_ij = n_i.(c_j - c_i) = n_i.tw / 3 sum_k (s_k - U_i)(t_k - V_i),
//
// and b_ij the same with i and j swapped: for a source cell p, q cells
// away, |a|, |b| <= |tw| (|p| + 1)(|q| + 1) / (u v), second order in the
// separation, where the boxes' bounds are first order. At a point y of j
// (the source rules, the exact factor) a gains at most |tw| / (u v) more
// (y = L_j, not P). The distance, from the Jacobian J = [P_s / u, P_t / v]
// (per cell) whose least singular value over the square is sigma:
//
//   |y - c_i| >= sigma rho - |tw| / (u v) ((|p| + 1)(|q| + 1) + 10 / 9)
//
// with rho the least parameter distance, in cells, from i's parameter
// centroid to j's cell (1 / (3 sqrt 2) to the other half of its own cell),
// the bilinear term of P, j's offset from P and i's centroid's (1/9 of a
// cell's twist) subtracted. The moment term 1/2 H : M_j is bounded by
// |b| tr(M_j) (14 |a| / r^6 + 4 |n_i - n_j| / r^5) (M_j lies in j's plane,
// so n_i.M_j.d = (n_i - n_j).M_j.d), and |n_i - n_j| from the normals
// (P_s x P_t at the corner, affine in (U, V)) over their least length; r
// there at least kMomentRampInner source sizes, closer than which no rule
// has the term (the moment base's ramp is 0 there, and the rules' moment
// radius is past their exact radius, kMinExactRadius = 2.1 sizes or more).
// Then per pair
//
//   |F_ij| <= A_max / pi (2.125 |a|_y |b| / r^4 + moment bound),
//
// 2.125 the 4-point rule's sum of |weights| (the others' are 1), and the
// sum over every offset in the grid (each twice: both halves of a cell)
// bounds every receiver's (each receiver's own range of offsets, by 2-D
// prefix sums). Rounding: the vertices' error e (BilinearGrid::
// vertexError; 2 e (2 + |p| + |q| + 2) through the affine maps) and 1e-12
// of the grid's diameter or distance from the origin (the stored normals'
// and centres' rounding, 1e-16 relative) are added to |a|, |b| and taken
// from r; 4 e over the shortest edge is added to |n_i - n_j|.
//
// Dropped whole, the pair must be missing from every part of the operator
// that computes it, or a part left would add its share of the rule (the
// band's quadrature - point, say) to a pair the others no longer carry.
// mlfmm's traversal drops node pairs of the grid's rows only
// (ZeroByShape), so the grid must be alone in its normal classes (the
// trees' first split); the exact near-field correction skips it pair by
// pair; the middle band (methods/near_band.hpp) only by blocks of one
// shape, so make_operator drops nothing when it builds one (--band sum).

#include <limits>
#include <vector>

#include "scene/bilinear_grid.hpp"
#include "scene/patches.hpp"
#include "visibility/shape_facing.hpp"

namespace radfmm {

// The 4-point outer rule's sum of |weights| (triangle_quadrature.hpp:
// 3 x 25/48 + 27/48): the largest factor any rule puts on the kernel's
// bound over the triangle.
constexpr double kRuleWeightBound = 102.0 / 48.0;

// The bound above: sum_j |F_ij| <= this for every receiver i of the grid
// (j over its other triangles), any rule; infinity where the distance
// bound fails (a grid too twisted for it).
double bilinearSelfBound(const BilinearGrid& grid, const Patches& patches);

// A grid's self pair is dropped only if it spends at most this share of
// each receiver's budget, leaving the rest to its other mixed pairs: on
// scene B the spend (bound x w) is 9.9e-5 at N = 1e4, where dropping
// would leave the left wall's receivers nothing for their pairs with the
// other walls (refined then, exactly but in P2P); 2.2e-5 at 5e4, 7.6e-6
// at 2e5 and 3.7e-6 at 1e6.
constexpr double kDroppedSelfShare = 0.25;

// The facing with the self pair of every twisted bilinear grid (one not
// already zero by its shape) that is alone in its normal classes and
// whose bound, times the largest weight w_j of its patches (weightsById:
// #N, mixed_pairs.hpp's radiosity bounds; > 0), is at most
// kDroppedSelfShare x `tolerance`: marked never facing, and recorded in
// droppedSelf with what each receiver of the grid spends. Only for
// mlfmm's budget, and a near field without the middle band.
ShapeFacing dropBilinearSelfPairs(ShapeFacing facing, const Patches& patches,
                                  const std::vector<double>& weightsById, double tolerance);

}  // namespace radfmm
