#pragma once
// The hierarchy the fast methods pass over (method.md, sections 2 and 5):
// nodes as flat arrays, each a cube whose patches are one contiguous range
// of the sorted patch order, children contiguous, no empty node. The seed's
// methods live on its one-level case, a root whose children are the K^3
// grid's non-empty boxes; an adaptive octree fills the same arrays deeper.

#include <array>
#include <span>
#include <vector>

#include "boxes/box_grid.hpp"

namespace radfmm {

struct BoxTree {
  // Node 0 is the root. Arrays are #nodes long.
  std::vector<Vec3> centre;
  std::vector<double> halfWidth;
  std::vector<int> level;                 // 0 at the root
  std::vector<std::array<int, 3>> cell;   // integer coordinates among the nodes of its level
  std::vector<int> parent;                // -1 at the root
  std::vector<int> childBegin, childEnd;  // children are nodes [childBegin, childEnd)
  std::vector<Index> patchBegin, patchEnd;  // rows [patchBegin, patchEnd) of the sorted order
  std::vector<int> leafIndex;             // position in `leaves`, -1 for inner nodes

  std::vector<int> leaves;   // leaf node ids in patch order: leaf l holds rows of leaves[l]
  std::vector<Index> order;  // #N: patch id of each sorted row

  int nodes() const { return static_cast<int>(centre.size()); }
  bool isLeaf(int node) const { return childBegin[static_cast<size_t>(node)] == childEnd[static_cast<size_t>(node)]; }
  Index patchesIn(int node) const {
    return patchEnd[static_cast<size_t>(node)] - patchBegin[static_cast<size_t>(node)];
  }
};

// The distance between two nodes' cubes (centre +- halfWidth; 0 when they
// touch or overlap): no patch centre of one is closer to one of the other.
double cubeGap(const BoxTree& tree, int a, int b);

// Per node, the largest of `rows` (#N, one value per sorted row) over its
// rows [patchBegin, patchEnd); 0 for a node without rows.
std::vector<double> nodeMaxima(const BoxTree& tree, std::span<const double> rows);

// The grid's boxes as the leaves (level 1) of a root at level 0: leaf l is
// grid box l, node l + 1, with the grid's cell coordinates and patch ranges.
BoxTree oneLevelTree(const BoxGrid& grid);

}  // namespace radfmm
