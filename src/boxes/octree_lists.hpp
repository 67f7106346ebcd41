#pragma once
// The interaction lists of an adaptive octree (Ying, Biros and Zorin 2004,
// section 3.1; method.md, section 5), as compressed rows over node ids in
// the form of interaction_lists.hpp. With "adjacent" meaning that the closed
// cubes meet (boxes/octree.hpp, adjacent), and the colleagues of B the nodes
// of B's level adjacent to B (B included):
//
//   U(B), B a leaf: every leaf adjacent to B, B itself included, of any
//         level (direct pairs, P2P)
//   V(B), any B: children of the colleagues of B's parent that are not
//         adjacent to B, all of B's level (M2L)
//   W(B), B a leaf: descendants of B's colleagues that are not adjacent to B
//         but whose parent is (finer than B: the source's multipole meets B's
//         patches, M2P)
//   X(B), any B: the leaves A with B in W(A) (coarser sources: A's patches
//         meet B's local expansion, P2L)
//
// The lists need no 2:1 balance. Through them, for target leaf t and source
// leaf s, exactly one of: s in U(t); b in V(a) for some ancestor-or-self a
// of t and b of s; b in W(t) for some ancestor-or-self b of s; s in X(a) for
// some ancestor-or-self a of t (tests/test_octree.cpp counts it).

#include "boxes/interaction_lists.hpp"

namespace radfmm {

struct OctreeLists {
  InteractionList colleagues;  // same level and adjacent, the node itself included
  InteractionList u, v, w, x;  // rows of inner nodes are empty in U and W

  // The U and V lists alone, in the seam's form (what the one-level methods use)
  InteractionLists uv() const { return {u, v}; }
};

// tree from adaptiveOctree (adjacency reads its cells at kMaxOctreeDepth).
OctreeLists octreeLists(const BoxTree& tree);

}  // namespace radfmm
