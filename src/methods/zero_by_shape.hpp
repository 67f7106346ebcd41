#pragma once
// Node pairs that are zero by their shapes alone (issue 11): a pair of
// nodes, each holding patches of one shape, whose shapes cannot face each
// other (visibility/shape_facing.hpp: the same sphere, the same wall, a
// shape wholly behind a planar one) has F_ij = 0 for every patch pair, so
// mlfmm's traversal (methods/dual_tree.hpp) drops it before its bounds,
// screens and budget. The bounds of boxes/admissibility.hpp cannot see
// this for two nearby nodes of one sphere: their normal cones and centre
// boxes overlap, so both cosines straddle 0 and the pair is "mixed" down
// to the leaves, though every one of its patches is behind every other's
// plane.

#include <vector>

#include "boxes/box_tree.hpp"
#include "scene/patches.hpp"
#include "visibility/shape_facing.hpp"

namespace radfmm {

struct ZeroByShape {
  std::vector<int> nodeShape;  // #nodes: the one shape of the node's patches, or kSeveralShapes
  ShapeFacing facing;
  double seconds = 0.0;  // the nodes' shapes (the proof's own: facing.seconds)

  // Every patch pair of (target, source) is zero by the shapes.
  bool zero(int target, int source) const {
    return facing.cannotFace(nodeShape[static_cast<std::size_t>(target)],
                             nodeShape[static_cast<std::size_t>(source)]);
  }
};

// tree over `patches` (tree.order: patch id of each row); facing:
// shapeFacing(patches).
ZeroByShape zeroByShape(const BoxTree& tree, const Patches& patches, ShapeFacing facing);

}  // namespace radfmm
