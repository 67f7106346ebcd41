#include "boxes/normal_split.hpp"

#include <algorithm>
#include <cmath>

#include "boxes/octree.hpp"

namespace radfmm {

int normalClass(const Vec3& n) {
  int axis = 0;
  for (int d = 1; d < 3; ++d) {
    if (std::abs(n[d]) > std::abs(n[axis])) axis = d;
  }
  return 2 * axis + (n[axis] < 0.0 ? 1 : 0);
}

namespace {

// Appends tree t (patch ids `ids` of its rows' local indices) to the forest.
void append(BoxTree& f, const BoxTree& t, const std::vector<Index>& ids) {
  const int nodeOffset = f.nodes();
  const auto rowOffset = static_cast<Index>(f.order.size());
  for (int node = 0; node < t.nodes(); ++node) {
    const auto u = static_cast<size_t>(node);
    f.centre.push_back(t.centre[u]);
    f.halfWidth.push_back(t.halfWidth[u]);
    f.level.push_back(t.level[u]);
    f.cell.push_back(t.cell[u]);
    f.parent.push_back(t.parent[u] < 0 ? -1 : t.parent[u] + nodeOffset);
    f.childBegin.push_back(t.childBegin[u] + nodeOffset);
    f.childEnd.push_back(t.childEnd[u] + nodeOffset);
    f.patchBegin.push_back(t.patchBegin[u] + rowOffset);
    f.patchEnd.push_back(t.patchEnd[u] + rowOffset);
    f.leafIndex.push_back(t.leafIndex[u] < 0 ? -1 : t.leafIndex[u] + static_cast<int>(f.leaves.size()));
  }
  for (int leaf : t.leaves) f.leaves.push_back(leaf + nodeOffset);
  for (Index r : t.order) f.order.push_back(ids[static_cast<size_t>(r)]);
}

}  // namespace

NormalSplitTree normalSplitTree(const Vec3Field& centres, const Vec3Field& normals, int leafSize, bool sharedCube) {
  const OctreeCube all = boundingCube(centres);
  std::vector<std::vector<Index>> ids(kNormalClasses);
  for (Index i = 0; i < centres.rows(); ++i) {
    ids[static_cast<size_t>(normalClass(normals.row(i).transpose()))].push_back(i);
  }
  NormalSplitTree out;
  for (int c = 0; c < kNormalClasses; ++c) {
    const auto& members = ids[static_cast<size_t>(c)];
    if (members.empty()) continue;
    Vec3Field sub(static_cast<Index>(members.size()), 3);
    for (size_t k = 0; k < members.size(); ++k) sub.row(static_cast<Index>(k)) = centres.row(members[k]);
    const BoxTree t = sharedCube ? adaptiveOctree(sub, leafSize, all) : adaptiveOctree(sub, leafSize);
    out.roots.push_back(out.tree.nodes());
    out.rootClass.push_back(c);
    for (int l : t.level) out.depth = std::max(out.depth, l);
    append(out.tree, t, members);
  }
  return out;
}

}  // namespace radfmm
