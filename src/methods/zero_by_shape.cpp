#include "methods/zero_by_shape.hpp"

#include <utility>

#include "core/timer.hpp"

namespace radfmm {

ZeroByShape zeroByShape(const BoxTree& tree, const Patches& patches, ShapeFacing facing) {
  Timer timer;
  ZeroByShape z;
  z.facing = std::move(facing);
  const int nodes = tree.nodes();
  z.nodeShape.assign(static_cast<std::size_t>(nodes), kSeveralShapes);
  const int shapes = z.facing.shapes;
  if (shapes == 0) return z;  // no shapes to prove anything with
  const bool masks = shapes <= kMaskShapes;
  if (masks) {
    z.nodeShapes.assign(static_cast<std::size_t>(nodes), 0);
    z.mayFace.assign(static_cast<std::size_t>(shapes), 0);
    for (int s = 0; s < shapes; ++s) {
      for (int t = 0; t < shapes; ++t) {
        if (!z.facing.cannotFace(s, t)) {
          z.mayFace[static_cast<std::size_t>(s)] |= std::uint64_t{1} << t;
        }
      }
    }
  }
  // Each node's rows scanned (O(N x depth) in all): no node is empty
#pragma omp parallel for schedule(dynamic, 64)
  for (int node = 0; node < nodes; ++node) {
    const auto u = static_cast<std::size_t>(node);
    const Index r0 = tree.patchBegin[u], r1 = tree.patchEnd[u];
    if (r0 >= r1) continue;
    const int first = patches.shape[static_cast<std::size_t>(tree.order[static_cast<std::size_t>(r0)])];
    bool one = true, shapeless = false;
    std::uint64_t held = 0;
    for (Index r = r0; r < r1 && (one || masks); ++r) {
      const int shape =
          patches.shape[static_cast<std::size_t>(tree.order[static_cast<std::size_t>(r)])];
      one = one && shape == first;
      // A shape the proof does not know (negative, or from other patches'
      // ShapeFacing) proves nothing
      const bool known = shape >= 0 && shape < shapes;
      shapeless = shapeless || !known;
      if (masks && known) held |= std::uint64_t{1} << shape;
    }
    if (one) z.nodeShape[u] = first;
    // A patch without a known shape may face anything: the node proves nothing (mask 0)
    if (masks) z.nodeShapes[u] = shapeless ? 0 : held;
  }
  z.seconds = timer.seconds();
  return z;
}

}  // namespace radfmm
