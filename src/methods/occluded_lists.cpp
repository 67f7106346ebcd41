#include "methods/occluded_lists.hpp"

#include <omp.h>

#include <algorithm>
#include <cstdint>
#include <unordered_map>

namespace radfmm {
namespace {

size_t at(int i) { return static_cast<size_t>(i); }

std::uint64_t key(int a, int b) {
  const auto lo = static_cast<std::uint32_t>(std::min(a, b)), hi = static_cast<std::uint32_t>(std::max(a, b));
  return (static_cast<std::uint64_t>(lo) << 32) | hi;
}

// The verdicts of the node pairs `keys` (a << 32 | b), made unique and
// sorted here, by judge(a, b, counts) in parallel; counts added to total
template <class Judge>
std::vector<FarClass> verdicts(std::vector<std::uint64_t>& keys, const Judge& judge, FarClassCounts& total) {
  std::sort(keys.begin(), keys.end());
  keys.erase(std::unique(keys.begin(), keys.end()), keys.end());
  std::vector<FarClass> out(keys.size());
  const auto count = static_cast<Index>(keys.size());
#pragma omp parallel
  {
    FarClassCounts mine;
#pragma omp for schedule(dynamic, 16)
    for (Index k = 0; k < count; ++k) {
      const std::uint64_t pair = keys[static_cast<size_t>(k)];
      out[static_cast<size_t>(k)] = judge(static_cast<int>(pair >> 32), static_cast<int>(pair & 0xffffffffu), mine);
    }
#pragma omp critical
    total += mine;
  }
  return out;
}

// A far interaction on its way down: mixed if its clamps were not proved
// positive for every pair (an admitted mixed pair, or a mixed child of one)
struct Item {
  int target, source;
  bool mixed;
};

class Refinement {
 public:
  Refinement(const NormalSplitTree& split, const NodeBoxes& boxes, DualTreeLists& lists, int points,
             const FarCosts& costs, const NodePairClassifier& classify, const NodePairProof& prove,
             const BlockScreen& block, OccludedLists& out)
      : t_(split.tree), boxes_(boxes), l_(lists), points_(points), costs_(costs),
        classify_(classify), prove_(prove), block_(block), out_(out) {}

  void run() {
    std::vector<Item> work;
    std::vector<std::pair<int, int>> directEntries;
    for (int target = 0; target < t_.nodes(); ++target) {
      for (const InteractionList* list : {&l_.far, &l_.m2p, &l_.p2l}) {
        for (int source : list->of(target)) {
          const bool mixed = classifyPair(boxes_, target, source) != PairClass::Facing;
          work.push_back({target, source, mixed});
          // Taken out of the counts; each comes back where it ends
          (mixed ? l_.mixedFarPairs : l_.farPairs) -= pairs(target, source);
        }
      }
      for (int source : l_.direct.of(target)) directEntries.emplace_back(target, source);
    }
    proveDirect(directEntries);
    while (!work.empty()) {
      classifyAll(work);
      std::vector<Item> next;
      for (const Item& item : work) place(item, next);
      work = std::move(next);
    }
    if (block_) settleBlocks();
    l_.far = farList(std::move(far_), t_.nodes());
    l_.m2p = farList(std::move(m2p_), t_.nodes());
    l_.p2l = farList(std::move(p2l_), t_.nodes());
    l_.direct = directList(std::move(direct_), t_);
  }

 private:
  Index pairs(int target, int source) const { return t_.patchesIn(target) * t_.patchesIn(source); }

  template <class Visit>
  void forEachLeaf(int node, Visit visit) const {
    if (t_.isLeaf(node)) {
      visit(node);
      return;
    }
    for (int c = t_.childBegin[at(node)]; c < t_.childEnd[at(node)]; ++c) forEachLeaf(c, visit);
  }

  // The traversal's own P2P entries by the proofs, in parallel: culled
  // ones stay with no V, proved hidden ones go, the rest get V pair by pair
  void proveDirect(const std::vector<std::pair<int, int>>& entries) {
    std::vector<FarClass> classes(entries.size());
    const auto count = static_cast<Index>(entries.size());
#pragma omp parallel for schedule(dynamic, 16)
    for (Index k = 0; k < count; ++k) {
      const auto [target, source] = entries[static_cast<size_t>(k)];
      classes[static_cast<size_t>(k)] = prove_(target, source);
    }
    out_.directEntries = count;
    for (size_t k = 0; k < entries.size(); ++k) {
      const int target = entries[k].first, source = entries[k].second;
      switch (classes[k]) {
        case FarClass::Visible:
          ++out_.directCulled;
          direct_.emplace_back(target, source);
          break;
        case FarClass::Hidden: {
          ++out_.directHidden;
          const Index n = pairs(target, source);
          l_.directPairs -= n;
          if (classifyPair(boxes_, target, source) == PairClass::Mixed) l_.directMixedPairs -= n;
          l_.hiddenPairs += n;
          break;
        }
        case FarClass::Partial:
          if (block_) {  // each source leaf a block of its own, counted in the lists already
            const bool mixed = classifyPair(boxes_, target, source) == PairClass::Mixed;
            forEachLeaf(source, [&](int leaf) { blocks_.push_back({target, leaf, mixed, true}); });
            break;
          }
          direct_.emplace_back(target, source);
          forEachLeaf(source, [&](int leaf) { out_.pairByPair.emplace_back(target, leaf); });
          break;
      }
    }
  }

  // The verdicts of the unordered pairs not classified yet, in parallel
  void classifyAll(const std::vector<Item>& work) {
    std::vector<std::uint64_t> keys;
    for (const Item& item : work) {
      if (const std::uint64_t k = key(item.target, item.source); !known_.contains(k)) keys.push_back(k);
    }
    const std::vector<FarClass> classes = verdicts(keys, classify_, out_.counts);
    for (size_t k = 0; k < keys.size(); ++k) known_.emplace(keys[k], classes[k]);
  }

  void place(const Item& item, std::vector<Item>& next) {
    const int target = item.target, source = item.source;
    const bool mixed = item.mixed;
    const Index n = pairs(target, source);
    switch (known_.at(key(target, source))) {
      case FarClass::Visible:
        visible(item);
        return;
      case FarClass::Hidden:
        l_.hiddenPairs += n;
        return;
      case FarClass::Partial:
        break;
    }
    const bool tLeaf = t_.isLeaf(target), sLeaf = t_.isLeaf(source);
    if (tLeaf && sLeaf) {  // per-pair V from here on
      ++out_.partialLeafPairs;
      if (block_) {
        blocks_.push_back({target, source, mixed, false});
        return;
      }
      direct_.emplace_back(target, source);
      out_.pairByPair.emplace_back(target, source);
      l_.directPairs += n;
      if (mixed) l_.directMixedPairs += n;
      return;
    }
    ++out_.refinedNodePairs;
    // Split as the traversal does (dual_tree.cpp): the larger cell, both when equal
    const double ht = t_.halfWidth[at(target)], hs = t_.halfWidth[at(source)];
    const bool splitT = !tLeaf && (sLeaf || ht >= hs);
    const bool splitS = !sLeaf && (tLeaf || hs >= ht);
    const int t0 = splitT ? t_.childBegin[at(target)] : target, t1 = splitT ? t_.childEnd[at(target)] : target + 1;
    const int s0 = splitS ? t_.childBegin[at(source)] : source, s1 = splitS ? t_.childEnd[at(source)] : source + 1;
    for (int a = t0; a < t1; ++a) {
      for (int b = s0; b < s1; ++b) {
        // A child of a facing pair is facing; one of an admitted mixed pair
        // may be zero (dropped: exact, where the parent's smooth model was not)
        const PairClass cls = mixed ? classifyPair(boxes_, a, b) : PairClass::Facing;
        if (cls == PairClass::Zero) {
          l_.zeroPairs += pairs(a, b);
          continue;
        }
        next.push_back({a, b, cls == PairClass::Mixed});
      }
    }
  }

  // The leaf blocks screened, in parallel (one per directed block), then
  // each dropped, kept whole or kept for the correction to sample
  void settleBlocks() {
    // Directed: the estimate screens the target's receivers
    const auto directed = [](int target, int source) {
      return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(target)) << 32) | static_cast<std::uint32_t>(source);
    };
    std::vector<std::uint64_t> keys;
    for (const Block& b : blocks_) keys.push_back(directed(b.target, b.source));
    // The proofs first, per leaf block (a traversal entry's source node
    // may not be culled whole while its leaves are): no ray where they hold
    long long proved = 0;
    const auto judge = [&](int target, int source, FarClassCounts& c) {
      const FarClass k = prove_(target, source);
      if (k != FarClass::Partial) {
#pragma omp atomic
        ++proved;
        return k;
      }
      return block_(target, source, c);
    };
    const std::vector<FarClass> verdict = verdicts(keys, judge, out_.counts);
    out_.blocksProved = proved;
    out_.blocksScreened = static_cast<long long>(keys.size());
    for (const Block& b : blocks_) {
      const auto found = std::lower_bound(keys.begin(), keys.end(), directed(b.target, b.source)) - keys.begin();
      const FarClass v = verdict[static_cast<size_t>(found)];
      const Index n = pairs(b.target, b.source);
      if (v == FarClass::Hidden) {  // dropped: the traversal's entries were counted as P2P
        ++out_.blocksHidden;
        if (b.listed) {
          l_.directPairs -= n;
          if (b.mixed) l_.directMixedPairs -= n;
        }
        l_.hiddenPairs += n;
        continue;
      }
      direct_.emplace_back(b.target, b.source);
      if (!b.listed) {
        l_.directPairs += n;
        if (b.mixed) l_.directMixedPairs += n;
      }
      if (v == FarClass::Partial) {
        out_.sampledBlocks.emplace_back(b.target, b.source);
      } else {
        ++out_.blocksVisible;
      }
    }
  }

  // A visible pair through its cheapest pass; P2P (exact, V = 1 proved)
  // where that is cheaper than every expansion
  void visible(const Item& item) {
    const int target = item.target, source = item.source;
    const bool mixed = item.mixed;
    const Index n = pairs(target, source);
    switch (cheapestPass(t_, target, source, points_, costs_)) {
      case FarPass::M2L: far_.emplace_back(target, source); break;
      case FarPass::M2P: m2p_.emplace_back(target, source); break;
      case FarPass::P2L: p2l_.emplace_back(target, source); break;
      case FarPass::P2P:
        // Under blocks a pair the screen (not a proof) called visible
        // goes to the leaf blocks' screen like any other P2P block (a
        // visible leaf pair was culled: leaf pairs are not screened here)
        if (block_ && !(t_.isLeaf(target) && t_.isLeaf(source)) && prove_(target, source) != FarClass::Visible) {
          forEachLeaf(target, [&](int t) {
            forEachLeaf(source, [&](int s) { blocks_.push_back({t, s, mixed, false}); });
          });
          return;
        }
        forEachLeaf(target, [&](int leaf) { direct_.emplace_back(leaf, source); });
        l_.directPairs += n;
        if (mixed) l_.directMixedPairs += n;
        return;
    }
    (mixed ? l_.mixedFarPairs : l_.farPairs) += n;
  }

  const BoxTree& t_;
  const NodeBoxes& boxes_;
  DualTreeLists& l_;
  int points_;
  FarCosts costs_;
  const NodePairClassifier& classify_;
  const NodePairProof& prove_;
  const BlockScreen& block_;
  OccludedLists& out_;
  // --visibility-grain block: the leaf blocks to estimate; listed: one of
  // the traversal's P2P entries (its pairs counted as P2P already)
  struct Block {
    int target, source;
    bool mixed, listed;
  };
  std::vector<Block> blocks_;
  std::unordered_map<std::uint64_t, FarClass> known_;
  std::vector<std::pair<int, int>> far_, m2p_, p2l_, direct_;
};

}  // namespace

OccludedLists occludeLists(const NormalSplitTree& split, const NodeBoxes& boxes, DualTreeLists lists,
                           int interpolationPoints, const FarCosts& costs,
                           const NodePairClassifier& classify, const NodePairProof& prove,
                           const BlockScreen& block) {
  OccludedLists out;
  out.lists = std::move(lists);
  Refinement(split, boxes, out.lists, interpolationPoints, costs, classify, prove, block, out).run();
  return out;
}

}  // namespace radfmm
