#include "boxes/octree_lists.hpp"

#include <algorithm>

#include "boxes/octree.hpp"

namespace radfmm {
namespace {

using Rows = std::vector<std::vector<int>>;

InteractionList compress(Rows& rows) {
  InteractionList list;
  list.begin.assign(1, 0);
  for (auto& row : rows) {
    std::sort(row.begin(), row.end());
    list.source.insert(list.source.end(), row.begin(), row.end());
    list.begin.push_back(list.entries());
  }
  return list;
}

// Below `node`, adjacent to leaf b: adjacent leaves go to U(b); the first
// non-adjacent node on each path goes to W(b) (its parent is adjacent, and
// nothing below it is: a child's cube lies inside its parent's).
void descend(const BoxTree& t, int node, int b, std::vector<int>& u, std::vector<int>& w) {
  for (int d = t.childBegin[static_cast<size_t>(node)]; d < t.childEnd[static_cast<size_t>(node)]; ++d) {
    if (!adjacent(t, d, b)) {
      w.push_back(d);
    } else if (t.isLeaf(d)) {
      u.push_back(d);
    } else {
      descend(t, d, b, u, w);
    }
  }
}

}  // namespace

OctreeLists octreeLists(const BoxTree& t) {
  const auto nodes = static_cast<size_t>(t.nodes());
  Rows colleagues(nodes), u(nodes), v(nodes), w(nodes), x(nodes);
  if (nodes == 0) return {};

  // Colleagues top down (parents precede children, octree.hpp): those of B
  // are among the children of its parent's colleagues, and so is V(B)
  colleagues[0] = {0};
  for (int b = 1; b < t.nodes(); ++b) {
    const int p = t.parent[static_cast<size_t>(b)];
    for (int c : colleagues[static_cast<size_t>(p)]) {
      for (int d = t.childBegin[static_cast<size_t>(c)]; d < t.childEnd[static_cast<size_t>(c)]; ++d) {
        (adjacent(t, d, b) ? colleagues : v)[static_cast<size_t>(b)].push_back(d);
      }
    }
  }

  for (int b : t.leaves) {
    const auto ub = static_cast<size_t>(b);
    // Coarser adjacent leaves: colleagues of a strict ancestor (the ancestor
    // of a node adjacent to b is adjacent to b's ancestor of its level)
    for (int a = t.parent[ub]; a >= 0; a = t.parent[static_cast<size_t>(a)]) {
      for (int c : colleagues[static_cast<size_t>(a)]) {
        if (c != a && t.isLeaf(c) && adjacent(t, c, b)) u[ub].push_back(c);
      }
    }
    // Same level and finer: b's colleagues and, below inner ones, U and W
    for (int c : colleagues[ub]) {
      if (t.isLeaf(c)) {
        u[ub].push_back(c);
      } else {
        descend(t, c, b, u[ub], w[ub]);
      }
    }
    // X is W transposed
    for (int s : w[ub]) x[static_cast<size_t>(s)].push_back(b);
  }

  OctreeLists lists;
  lists.colleagues = compress(colleagues);
  lists.u = compress(u);
  lists.v = compress(v);
  lists.w = compress(w);
  lists.x = compress(x);
  return lists;
}

}  // namespace radfmm
