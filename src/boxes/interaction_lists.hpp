#pragma once
// Interaction lists (Ying, Biros and Zorin 2004; method.md, section 5) as
// compressed rows over node ids of a BoxTree: which source nodes each target
// node meets, and through which pass.
//
//   U  adjacent leaves, the leaf itself included: direct pairs (P2P)
//   V  well-separated nodes of the same level whose parents are adjacent:
//      expansions (M2L, or M2P / P2L in the pre-FMM methods)
//
// In the one-level tree every non-adjacent leaf is in V (the seed's "far"),
// W and X are empty. A V entry's relative offset (source cell minus target
// cell, relativeOffset) is the key under which M2L operators repeat; it is
// computed from the cells rather than stored (the one-level V list has B^2
// entries).

#include <array>
#include <span>
#include <vector>

#include "boxes/box_grid.hpp"
#include "boxes/box_tree.hpp"

namespace radfmm {

// The sources of target node t are source[begin[t] .. begin[t+1]), ascending.
struct InteractionList {
  std::vector<Index> begin;  // #nodes + 1
  std::vector<int> source;   // node ids

  std::span<const int> of(int target) const {
    const auto t = static_cast<size_t>(target);
    return {source.data() + begin[t], static_cast<size_t>(begin[t + 1] - begin[t])};
  }
  Index entries() const { return static_cast<Index>(source.size()); }
};

struct InteractionLists {
  InteractionList u;
  InteractionList v;
};

// Source cell minus target cell, for two nodes of the same level.
std::array<int, 3> relativeOffset(const BoxTree& tree, int target, int source);

// The seed's lists on the one-level tree of `grid` (oneLevelTree(grid)):
// U = the grid's neighbourhood of each box, V = every other box.
InteractionLists oneLevelLists(const BoxTree& tree, const BoxGrid& grid);

}  // namespace radfmm
