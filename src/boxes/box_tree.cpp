#include "boxes/box_tree.hpp"

#include <algorithm>
#include <cmath>

namespace radfmm {

double cubeGap(const BoxTree& tree, int a, int b) {
  const auto ua = static_cast<size_t>(a), ub = static_cast<size_t>(b);
  const double h = tree.halfWidth[ua] + tree.halfWidth[ub];
  double g2 = 0.0;
  for (int d = 0; d < 3; ++d) {
    const double g = std::max(0.0, std::abs(tree.centre[ua][d] - tree.centre[ub][d]) - h);
    g2 += g * g;
  }
  return std::sqrt(g2);
}

std::vector<double> nodeMaxima(const BoxTree& tree, std::span<const double> rows) {
  std::vector<double> out(static_cast<size_t>(tree.nodes()), 0.0);
  for (int node = 0; node < tree.nodes(); ++node) {
    const auto u = static_cast<size_t>(node);
    for (Index r = tree.patchBegin[u]; r < tree.patchEnd[u]; ++r) out[u] = std::max(out[u], rows[static_cast<size_t>(r)]);
  }
  return out;
}

BoxTree oneLevelTree(const BoxGrid& grid) {
  BoxTree t;
  const int boxes = grid.boxes();
  const auto nodes = static_cast<size_t>(boxes + 1);
  t.centre.resize(nodes);
  t.halfWidth.resize(nodes);
  t.level.resize(nodes);
  t.cell.resize(nodes);
  t.parent.resize(nodes);
  t.childBegin.resize(nodes);
  t.childEnd.resize(nodes);
  t.patchBegin.resize(nodes);
  t.patchEnd.resize(nodes);
  t.leafIndex.resize(nodes);
  t.order = grid.order;

  // Root: the grid's whole cube, every patch
  t.centre[0] = grid.lo + Vec3::Constant(grid.k * grid.halfWidth);
  t.halfWidth[0] = grid.k * grid.halfWidth;
  t.level[0] = 0;
  t.cell[0] = {0, 0, 0};
  t.parent[0] = -1;
  t.childBegin[0] = 1;
  t.childEnd[0] = boxes + 1;
  t.patchBegin[0] = 0;
  t.patchEnd[0] = grid.begin.back();
  t.leafIndex[0] = boxes == 0 ? 0 : -1;  // an empty scene's root is its only leaf
  if (boxes == 0) {
    t.childEnd[0] = 1;
    t.leaves = {0};
  }

  // Leaves: the non-empty boxes, in the grid's (patch) order
  for (int b = 0; b < boxes; ++b) {
    const auto node = static_cast<size_t>(b + 1);
    t.centre[node] = grid.centre(b);
    t.halfWidth[node] = grid.halfWidth;
    t.level[node] = 1;
    t.cell[node] = grid.cell[static_cast<size_t>(b)];
    t.parent[node] = 0;
    t.childBegin[node] = t.childEnd[node] = 0;
    t.patchBegin[node] = grid.begin[static_cast<size_t>(b)];
    t.patchEnd[node] = grid.begin[static_cast<size_t>(b) + 1];
    t.leafIndex[node] = b;
    t.leaves.push_back(b + 1);
  }
  return t;
}

}  // namespace radfmm
