#include "boxes/interaction_lists.hpp"

namespace radfmm {

std::array<int, 3> relativeOffset(const BoxTree& tree, int target, int source) {
  const auto& t = tree.cell[static_cast<size_t>(target)];
  const auto& s = tree.cell[static_cast<size_t>(source)];
  return {s[0] - t[0], s[1] - t[1], s[2] - t[2]};
}

InteractionLists oneLevelLists(const BoxTree& tree, const BoxGrid& grid) {
  InteractionLists lists;
  lists.u.begin.assign(1, 0);
  lists.v.begin.assign(1, 0);
  const int nodeOfBox = 1;  // leaf of box b is node b + 1 (oneLevelTree)
  for (int node = 0; node < tree.nodes(); ++node) {
    const int b = tree.leafIndex[static_cast<size_t>(node)];
    if (node != 0 && b >= 0) {
      // U: the neighbourhood; V: the boxes outside it, both ascending
      const std::vector<int>& near = grid.near[static_cast<size_t>(b)];
      size_t k = 0;
      for (int s = 0; s < grid.boxes(); ++s) {
        if (k < near.size() && near[k] == s) {
          lists.u.source.push_back(s + nodeOfBox);
          ++k;
          continue;
        }
        lists.v.source.push_back(s + nodeOfBox);
      }
    }
    lists.u.begin.push_back(lists.u.entries());
    lists.v.begin.push_back(lists.v.entries());
  }
  return lists;
}

}  // namespace radfmm
