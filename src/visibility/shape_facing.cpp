#include "visibility/shape_facing.hpp"

#include "core/timer.hpp"
#include "visibility/shape_geometry.hpp"

namespace radfmm {

ShapeFacing shapeFacing(const Patches& patches) { return shapeFacing(SharedShapeGeometries(patches)); }

ShapeFacing shapeFacing(const SharedShapeGeometries& shapes) {
  Timer timer;
  ShapeFacing f;
  if (!shapes.valid()) return f;
  f.shapes = shapes.shapes();
  const int n = f.shapes;
  f.never.assign(static_cast<std::size_t>(n) * static_cast<std::size_t>(n), 0);
  const std::vector<ShapeGeometry>& g = shapes.get().shapes;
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
