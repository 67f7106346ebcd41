#include "visibility/shape_facing.hpp"

#include <algorithm>

#include "core/timer.hpp"
#include "visibility/shape_geometry.hpp"

namespace radfmm {

ShapeFacing shapeFacing(const Patches& patches) {
  Timer timer;
  ShapeFacing f;
  const bool valid = static_cast<Index>(patches.shape.size()) == patches.size() &&
                     std::none_of(patches.shape.begin(), patches.shape.end(), [](int s) { return s < 0; });
  if (!valid) return f;
  for (int s : patches.shape) f.shapes = std::max(f.shapes, s + 1);
  const int n = f.shapes;
  f.never.assign(static_cast<std::size_t>(n) * static_cast<std::size_t>(n), 0);
  const std::vector<ShapeGeometry> g = shapeGeometries(patches, n);
  for (int s = 0; s < n; ++s) {
    for (int t = s; t < n; ++t) {
      const ShapeGeometry& gs = g[static_cast<std::size_t>(s)];
      const ShapeGeometry& gt = g[static_cast<std::size_t>(t)];
      if (gs.vertices.empty() || gt.vertices.empty() || !cannotFace(gs, gt, s == t)) continue;
      f.never[static_cast<std::size_t>(s * n + t)] = 1;
      f.never[static_cast<std::size_t>(t * n + s)] = 1;
      ++f.pairsNever;
    }
  }
  f.seconds = timer.seconds();
  return f;
}

}  // namespace radfmm
