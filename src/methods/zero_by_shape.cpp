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
  if (z.facing.shapes == 0) return z;  // no shapes to prove anything with
  // Each node's rows scanned (O(N x depth) in all): no node is empty
#pragma omp parallel for schedule(dynamic, 64)
  for (int node = 0; node < nodes; ++node) {
    const auto u = static_cast<std::size_t>(node);
    const Index r0 = tree.patchBegin[u], r1 = tree.patchEnd[u];
    if (r0 >= r1) continue;
    const int first = patches.shape[static_cast<std::size_t>(tree.order[static_cast<std::size_t>(r0)])];
    bool one = true;
    for (Index r = r0 + 1; r < r1 && one; ++r) {
      one = patches.shape[static_cast<std::size_t>(tree.order[static_cast<std::size_t>(r)])] == first;
    }
    if (one) z.nodeShape[u] = first;
  }
  z.seconds = timer.seconds();
  return z;
}

}  // namespace radfmm
