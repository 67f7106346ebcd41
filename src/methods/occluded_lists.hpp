#pragma once
// mlfmm's far field under visibility (issue 12, part 4; method.md,
// section 5): every far interaction of the dual-tree lists (an M2L, M2P or
// P2L entry, a node pair (T, S)) is classified once, as the single-level
// box methods classify their box pairs (visibility/far_field_classifier):
//
//   visible  (culled: no geometry can cut a segment between T and S) the
//            entry keeps its expansion;
//   hidden   (every segment the per-pair rule would trace is cut) dropped;
//   partial  refined: the node with the larger cell is split (both when
//            equal, as the traversal splits), and each child pair is
//            classified anew: by its clamps first (a zero child of an
//            admitted mixed pair is dropped, exactly), then by visibility.
//            A partial pair of two leaves is summed by P2P, and the
//            visibility correction scales its pairs by V_ij.
//
// A visible child pair takes the cheapest pass for it (dual_tree.hpp),
// P2P where that is cheaper than any expansion: P2P is exact, and culling
// proved V = 1 there, so it needs no ray. The classification of a node
// pair does not depend on its direction: each unordered pair is classified
// once, (T, S) and (S, T) share the verdict.
//
// The traversal's own P2P entries are given the proofs alone (no ray):
// culled ones need no V, proved hidden ones are dropped. What the
// visibility correction must then scale by V is every other P2P pair: the
// rest of the traversal's and the partial leaf pairs, as ordered (target
// leaf, source leaf) pairs.
//
// With a BlockScreen (--visibility-grain block) those leaf pairs are not
// given per-pair V: each (target leaf, source leaf) block is screened
// once, dropped where hidden, kept whole where visible, and otherwise
// listed for the correction to sample.

#include <functional>
#include <utility>
#include <vector>

#include "methods/dual_tree.hpp"
#include "visibility/far_field_classifier.hpp"

namespace radfmm {

// The verdict for nodes a and b (a <= b), counts added to; called from
// several threads at once.
using NodePairClassifier = std::function<FarClass(int a, int b, FarClassCounts& counts)>;
// The proofs alone, no ray: Visible (culled), Hidden (proved), else
// Partial; called from several threads at once.
using NodePairProof = std::function<FarClass(int a, int b)>;

// --visibility-grain block: the screen's verdict on the block of target
// leaf a's receivers gathering source leaf b; called from several threads
// at once.
using BlockScreen = std::function<FarClass(int a, int b, FarClassCounts& counts)>;

struct OccludedLists {
  DualTreeLists lists;  // the far lists without the hidden and partial entries, P2P with the refined
  // (target leaf, source leaf): the P2P pairs whose V the correction applies
  std::vector<std::pair<int, int>> pairByPair;
  FarClassCounts counts;     // one per unordered node pair classified (and the blocks screens' rays)
  Index refinedNodePairs = 0;  // ordered partial pairs split into their children
  Index partialLeafPairs = 0;  // ordered partial leaf pairs moved to P2P (screened first under blocks)
  // The traversal's P2P entries: all, those culled (no V), those proved hidden (dropped)
  Index directEntries = 0, directCulled = 0, directHidden = 0;
  // With a BlockScreen (pairByPair then empty): the partly visible
  // (target leaf, source leaf) blocks, and the leaf blocks screened,
  // dropped (hidden) and kept whole (visible)
  std::vector<std::pair<int, int>> sampledBlocks;
  long long blocksScreened = 0, blocksHidden = 0, blocksVisible = 0;
  long long blocksProved = 0;  // of those screened, settled by the proofs with no ray
};

OccludedLists occludeLists(const NormalSplitTree& split, const NodeBoxes& boxes, DualTreeLists lists,
                           int interpolationPoints, const FarCosts& costs,
                           const NodePairClassifier& classify, const NodePairProof& prove,
                           const BlockScreen& block = {});

}  // namespace radfmm
