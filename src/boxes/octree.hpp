#pragma once
// An adaptive octree over the patch centres (method.md, section 5; Ying,
// Biros and Zorin 2004, section 3.1): the bounding cube of the centres
// (made as makeBoxGrid makes it), patches sorted in Morton order, a node
// split while it holds more than leafSize patches, only non-empty children
// kept. The result fills the same BoxTree arrays as the seed's one-level
// tree, so the passes of methods/fmm_passes.hpp run on it unchanged.

#include "boxes/box_tree.hpp"

namespace radfmm {

// Depth cap: a node at this level is never split. Cells at the cap are
// 2^-20 of the cube (about 1e-6 of the scene), far below any patch size
// worth separating; 3 x 20 bits of Morton key fit one 64-bit word.
constexpr int kMaxOctreeDepth = 20;

// centres: #N by 3, in the kernel frame. leafSize >= 1 (InputError otherwise).
// A node is split while it holds more than leafSize patches, unless it is at
// kMaxOctreeDepth or all its centres fall in one cell of the finest level
// (coincident centres): such a leaf may hold more than leafSize patches.
// Node order: breadth first, so the children of a node are contiguous and
// come after it; node 0 is the root. Patch rows are in Morton order (stable:
// id order among equal keys); each node's patches are one contiguous range.
// cell[n] is the node's integer coordinates among the 2^level cells per axis
// of its level. leaves are in patch (Morton) order. An empty input gives a
// root leaf holding nothing, the only empty node.
BoxTree adaptiveOctree(const Vec3Field& centres, int leafSize);

// The cube an octree divides: low corner and side.
struct OctreeCube {
  Vec3 lo = Vec3::Zero();
  double side = 1.0;
};
// The bounding cube of the centres (#N by 3), as makeBoxGrid makes it: the
// one adaptiveOctree(centres, leafSize) divides. {0, 1} for no centres.
OctreeCube boundingCube(const Vec3Field& centres);
// The same octree over a given cube, which must hold every centre (those
// outside are clamped into its boundary cells): several trees over one cube
// put their nodes of a level on one lattice (boxes/normal_split.hpp).
BoxTree adaptiveOctree(const Vec3Field& centres, int leafSize, const OctreeCube& cube);

// Node `node` covers, at the finest level L = kMaxOctreeDepth, the integer
// cells [lo, lo + size) per axis, lo = cell << (L - level).
struct FinestCells {
  std::array<long, 3> lo;
  long size;
};
FinestCells finestCells(const BoxTree& tree, int node);

// Two nodes (of any levels) whose closed cubes meet: they overlap, share a
// face, an edge or a corner. A node is adjacent to itself and its ancestors.
bool adjacent(const BoxTree& tree, int a, int b);

}  // namespace radfmm
