#pragma once
// Nodes whose patches share one normal (a planar wall's nodes; issue 11,
// part 5: every pair gets the cheapest model that is exact for it). For
// such a node S the multipole of mlfmm (methods/mlfmm.hpp) is n_S (x) m,
// M_a = sum_j S_a(c_j) (A_j / pi) x_j n_j = n_S m_a, and of a planar
// target T only n_T . L reaches L2P (L2L takes it to T's children, whose
// normals are T's to the tolerance), so M2L between them needs the scalar
// kernel
//
//   (n_T . d)(n_S . d) / r^4   (P x P)
//
// instead of the tensor d d^T / r^4 (3P x 3P), and a planar node on one
// side only its 3P x P or P x 3P part (methods/m2l_per_offset.hpp).
//
// "One normal": every component within kPlanarNormalTolerance of the node's
// first patch's; the node's normal is that first normal rounded to a
// multiple of the tolerance and renormalised (the planar forms take
// |n| = 1: n_S . M = |n_S|^2 m), so that the nodes of one flat wall share
// it bit for bit (per-offset M2L keys its operators by it): always for a
// wall along the axes, and for a tilted one unless its noise straddles a
// rounding midpoint (then two keys, a cost, not an error). That admits
// the rounding noise of a wall's coordinates (B's back wall, z = 559.2
// interpolated over its grid, gives normals whose zero components are
// 1e-13-ish, not 0): each patch's normal is within about 1.5e-9 per
// component of its node's (and L2P reads a leaf's against an ancestor's,
// another as much), which moves each side's factor n . d by a few 1e-9
// |d|, below float's rounding (6e-8) and far below the far field's own
// error in double. In float, components above 2^-6 differ by at least an
// ulp of 1.9e-9, so float and double may call different nodes planar.
// B's bilinear left wall (3.2 mm off planar, normals 1e-4 apart at
// N = 3000) keeps the tensor form.

#include <vector>

#include "boxes/box_tree.hpp"
#include "core/types.hpp"

namespace radfmm {

constexpr double kPlanarNormalTolerance = 1e-9;

struct PlanarNodes {
  std::vector<char> planar;  // #nodes: 1 when the node's patches have one normal
  std::vector<Vec3> normal;  // #nodes: that normal, rounded (zero where not planar)

  bool empty() const { return planar.empty(); }
  Index count() const;  // planar nodes
};

// From the normals of the sorted rows (#N each, the tree's row order, in
// the kernel frame). A node without rows is not planar.
template <typename Real>
PlanarNodes planarNodes(const BoxTree& tree, const Real* nx, const Real* ny, const Real* nz);

extern template PlanarNodes planarNodes(const BoxTree&, const float*, const float*, const float*);
extern template PlanarNodes planarNodes(const BoxTree&, const double*, const double*, const double*);

}  // namespace radfmm
