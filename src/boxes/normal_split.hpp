#pragma once
// The tree split by dominant normal direction first (issue 11, part 4;
// method.md, section 5): every patch gets one of six normal classes (the
// axis of its normal's largest component, and its sign: +x, -x, +y, ...),
// and each class gets its own adaptive octree (boxes/octree.hpp) over its
// patch centres. No node then mixes the walls of a room, so a wall's nodes
// keep one exact normal and the box bound of boxes/admissibility.hpp
// proves them zero against themselves; a sphere's nodes keep a normal cone
// of at most about 55 degrees.
//
// The six trees are stacked into one BoxTree (a forest): node ids and patch
// rows of class c follow those of class c - 1, each class's root has
// parent -1, `roots` lists them. Cells and levels are those of each class's
// own octree (its own bounding cube), so octree adjacency between classes
// means nothing: the forest is traversed by geometry (dual-tree), not by
// the cell lists of boxes/octree_lists.hpp.

#include <vector>

#include "boxes/box_tree.hpp"

namespace radfmm {

constexpr int kNormalClasses = 6;

// 2 * axis + (component < 0): the axis of the largest |component| (the
// lowest axis among ties).
int normalClass(const Vec3& normal);

struct NormalSplitTree {
  BoxTree tree;            // the forest, node 0 the first non-empty class's root
  std::vector<int> roots;  // one per non-empty class, in class order
  std::vector<int> rootClass;
  int depth = 0;           // the deepest level of any class's tree
};

// centres (kernel frame) and normals: #N by 3. leafSize >= 1. sharedCube:
// every class's octree over the bounding cube of all the centres instead of
// its own, so that the nodes of one level, of any class, lie on one lattice
// and far pairs of equal nodes repeat their offsets (methods/m2l_offsets.hpp;
// mlfmm's per-offset M2L, its default).
NormalSplitTree normalSplitTree(const Vec3Field& centres, const Vec3Field& normals, int leafSize,
                                bool sharedCube = false);

}  // namespace radfmm
