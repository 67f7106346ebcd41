#pragma once
// Node pairs that are zero by their shapes alone (issue 11): a pair of
// nodes where no shape of the one may face a shape of the other
// (visibility/shape_facing.hpp: the same sphere, the same wall, a shape
// wholly behind a planar one) has F_ij = 0 for every patch pair, so
// mlfmm's traversal (methods/dual_tree.hpp) drops it before its bounds,
// screens and budget. The bounds of boxes/admissibility.hpp cannot see
// this for two nearby nodes of one sphere: their normal cones and centre
// boxes overlap, so both cosines straddle 0 and the pair is "mixed" down
// to the leaves, though every one of its patches is behind every other's
// plane. A node may hold several shapes: scene B's light, 0.8 mm below
// the ceiling, shares the ceiling's nodes, whose pairs with each other the
// bounds call mixed (the light's offset widens the boxes' cosines) and the
// budget checked exactly: proving them cut the checks' patch pairs at
// N = 1e6 from 3.17e9 to 2.69e9. With a facing whose droppedSelf is not
// empty (methods/bilinear_self.hpp) "zero" also means dropped by the
// budget: a bilinear grid with itself, within its bound.

#include <bit>
#include <cstdint>
#include <vector>

#include "boxes/box_tree.hpp"
#include "scene/patches.hpp"
#include "visibility/shape_facing.hpp"

namespace radfmm {

// Shape sets as bit masks up to this many shapes; beyond, only nodes of
// one shape are proved.
constexpr int kMaskShapes = 64;

struct ZeroByShape {
  std::vector<int> nodeShape;  // #nodes: the one shape of the node's patches, or kSeveralShapes
  // With at most kMaskShapes shapes (else empty): #nodes, bit s set where
  // the node holds shape s; and #shapes, bit t set where s may face t
  std::vector<std::uint64_t> nodeShapes, mayFace;
  ShapeFacing facing;
  double seconds = 0.0;  // the nodes' shapes (the proof's own: facing.seconds)

  // Every patch pair of (target, source) is zero by the shapes.
  bool zero(int target, int source) const {
    const auto t = static_cast<std::size_t>(target), s = static_cast<std::size_t>(source);
    if (nodeShapes.empty()) return facing.cannotFace(nodeShape[t], nodeShape[s]);
    const std::uint64_t sources = nodeShapes[s];
    for (std::uint64_t targets = nodeShapes[t]; targets != 0; targets &= targets - 1) {
      if (mayFace[static_cast<std::size_t>(std::countr_zero(targets))] & sources) return false;
    }
    return nodeShapes[t] != 0 && sources != 0;
  }
};

// tree over `patches` (tree.order: patch id of each row); facing:
// shapeFacing(patches).
ZeroByShape zeroByShape(const BoxTree& tree, const Patches& patches, ShapeFacing facing);

}  // namespace radfmm
