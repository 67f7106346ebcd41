#pragma once
// Clamp-aware admissibility of a pair of nodes (issue 11, part 4; method.md,
// section 5, "Where the clamps bite"). For receivers i in node T and sources
// j in node S, d = c_j - c_i, Eq. (2) has two clamps:
//
//   a = n_i . d  (receiver faces the source)     b = -n_j . d  (source faces the receiver)
//
// Both are bounded over the pair from each node's boxes: the bounding box of
// its patch centres (so d lies in the box S - T) and the bounding box of its
// normals, by interval arithmetic on n.d = sum_k n_k d_k. n.d over a box is
// a linear function's range, so a flat wall against itself (n fixed, d in
// the wall's plane) gets exactly [0, 0] at any separation, neighbours
// included, where any cone test with a positive half-angle leaves it
// "mixed". The cone bound (axis a and chord c = max |n - a|:
// n.d in a.D +- c |d|max) is intersected with it; it is the sharper of the
// two for curved nodes. A third bound keeps what the boxes lose, that a
// patch's normal and centre belong together: with o_T the middle of T's
// centre box, a = n_i.(c_j - o_T) - e_i, e_i = n_i.(c_i - o_T), whose range
// over T is stored per node (on a sphere e_i is nearly constant, so a's
// range is about the source box's alone, not both boxes').
//
//   Zero    a <= tau |d|max for every pair, or b <= tau |d|max: either clamp
//           holds the kernel at 0 (tau = kZeroCosineTolerance), dropped
//   Facing  a > 0 and b > 0 for every pair: Eq. (2) is the smooth kernel
//           (10), F_ij = -A_j n_i^T T(d) n_j, with no clamp
//   Mixed   neither: refine

#include <vector>

#include "boxes/box_tree.hpp"

namespace radfmm {

// A pair is "zero" when a (or b) is at most this times the largest |d| of
// the pair, for every pair: n.d of exactly coplanar patches is 0, but normals
// of a tilted plane differ by rounding (1e-16), so exact 0 is asked of
// axis-aligned walls only. 1e-12 is far below float's rounding of the kernel
// itself (about 1e-7 relative), so dropping such pairs changes nothing the
// direct sum in float resolves.
constexpr double kZeroCosineTolerance = 1e-12;

enum class PairClass { Zero, Facing, Mixed };
const char* pairClassName(PairClass c);  // "zero" | "facing" | "mixed"

// Per-node boxes of a BoxTree's nodes (any tree: one octree, or a forest).
struct NodeBoxes {
  std::vector<Vec3> lo, hi;    // bounding box of the patch centres
  std::vector<Vec3> nlo, nhi;  // bounding box of the patch normals
  std::vector<Vec3> axis;      // unit mean normal (+z where the normals cancel)
  std::vector<double> chord;   // max |n - axis| over the node (2 where they cancel)
  std::vector<double> eLo, eHi;  // range of n_i.(c_i - o) over the node, o = (lo + hi) / 2
};

// centres / normals: #N by 3 in patch id order (tree.order indexes them).
// Bottom-up: each node's boxes are the union of its children's (O(N) in all).
NodeBoxes nodeBoxes(const BoxTree& tree, const Vec3Field& centres, const Vec3Field& normals);

// [lo, hi] of n.d over n in [nlo, nhi], d in [dlo, dhi] (per component).
struct Interval {
  double lo, hi;
};
Interval dotRange(const Vec3& nlo, const Vec3& nhi, const Vec3& dlo, const Vec3& dhi);

// The bounds of a = n_i.d and b = -n_j.d over receivers of `target` and
// sources of `source`, and |d|max.
struct PairBounds {
  Interval a, b;
  double dMax;
};
PairBounds pairBounds(const NodeBoxes& boxes, int target, int source);

PairClass classify(const PairBounds& bounds);
inline PairClass classifyPair(const NodeBoxes& boxes, int target, int source) {
  return classify(pairBounds(boxes, target, source));
}

}  // namespace radfmm
