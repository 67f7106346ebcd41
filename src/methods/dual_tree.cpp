#include "methods/dual_tree.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

namespace radfmm {
namespace {

size_t at(int i) { return static_cast<size_t>(i); }

// Pairs (target, source) as compressed rows over target ids, sources
// ordered by `key` within a row.
template <class Key>
InteractionList toList(std::vector<std::pair<int, int>> pairs, int nodes, Key key) {
  std::sort(pairs.begin(), pairs.end(), [&](const auto& x, const auto& y) {
    return x.first != y.first ? x.first < y.first : key(x.second) < key(y.second);
  });
  InteractionList l;
  l.begin.assign(at(nodes) + 1, 0);
  for (const auto& [t, s] : pairs) {
    ++l.begin[at(t) + 1];
    l.source.push_back(s);
  }
  for (size_t k = 1; k < l.begin.size(); ++k) l.begin[k] += l.begin[k - 1];
  return l;
}

class Traversal {
 public:
  Traversal(const NormalSplitTree& split, const NodeBoxes& boxes, double theta, int points,
            double tensorCost)
      : t_(split.tree), boxes_(boxes), theta_(theta), points_(static_cast<double>(points)),
        tensorCost_(tensorCost) {}

  DualTreeLists run(const std::vector<int>& roots) {
    for (int a : roots) {
      for (int b : roots) stack_.emplace_back(a, b);
    }
    while (!stack_.empty()) {
      const auto [target, source] = stack_.back();
      stack_.pop_back();
      visit(target, source);
    }
    const auto byId = [](int s) { return s; };
    out_.far = toList(std::move(far_), t_.nodes(), byId);
    out_.m2p = toList(std::move(m2p_), t_.nodes(), byId);
    out_.p2l = toList(std::move(p2l_), t_.nodes(), byId);
    out_.direct = toList(std::move(direct_), t_.nodes(),
                         [&](int s) { return t_.patchBegin[at(s)]; });
    return std::move(out_);
  }

 private:
  void visit(int target, int source) {
    ++out_.nodePairsVisited;
    const Index pairs = t_.patchesIn(target) * t_.patchesIn(source);
    const PairClass cls = classifyPair(boxes_, target, source);
    if (cls == PairClass::Zero) {
      out_.zeroPairs += pairs;
      return;
    }
    if (cls == PairClass::Facing && separated(target, source)) {
      farOrDirect(target, source, pairs);
      return;
    }
    const bool tLeaf = t_.isLeaf(target), sLeaf = t_.isLeaf(source);
    if (tLeaf && sLeaf) {
      addDirect(target, source, cls);
      return;
    }
    const double ht = t_.halfWidth[at(target)], hs = t_.halfWidth[at(source)];
    const bool splitT = !tLeaf && (sLeaf || ht >= hs);
    const bool splitS = !sLeaf && (tLeaf || hs >= ht);
    const auto children = [&](int n, bool split) {
      return split ? std::pair{t_.childBegin[at(n)], t_.childEnd[at(n)]} : std::pair{n, n + 1};
    };
    const auto [t0, t1] = children(target, splitT);
    const auto [s0, s1] = children(source, splitS);
    for (int a = t0; a < t1; ++a) {
      for (int b = s0; b < s1; ++b) stack_.emplace_back(a, b);
    }
  }

  // The cheapest pass for a facing, separated pair (dual_tree.hpp)
  void farOrDirect(int target, int source, Index pairs) {
    const double nt = static_cast<double>(t_.patchesIn(target));
    const double ns = static_cast<double>(t_.patchesIn(source));
    const double m2l = tensorCost_ * points_ * points_;
    const double m2p = t_.isLeaf(target) ? tensorCost_ * nt * points_ : INFINITY;
    const double p2l = t_.isLeaf(source) ? tensorCost_ * ns * points_ : INFINITY;
    const double p2p = nt * ns;
    if (p2p <= std::min({m2l, m2p, p2l})) {
      addDirect(target, source, PairClass::Facing);
      return;
    }
    out_.farPairs += pairs;
    if (m2l <= std::min(m2p, p2l)) {
      far_.emplace_back(target, source);
    } else if (m2p <= p2l) {
      m2p_.emplace_back(target, source);
    } else {
      p2l_.emplace_back(target, source);
    }
  }

  bool separated(int target, int source) const {
    const double r = std::sqrt(3.0) * (t_.halfWidth[at(target)] + t_.halfWidth[at(source)]);
    return r <= theta_ * (t_.centre[at(target)] - t_.centre[at(source)]).norm();
  }

  // The target's leaves each gather the source's patches.
  void addDirect(int target, int source, PairClass cls) {
    const Index pairs = t_.patchesIn(target) * t_.patchesIn(source);
    out_.directPairs += pairs;
    if (cls == PairClass::Mixed) out_.directMixedPairs += pairs;
    if (t_.isLeaf(target)) {
      direct_.emplace_back(target, source);
      return;
    }
    for (int c = t_.childBegin[at(target)]; c < t_.childEnd[at(target)]; ++c) pushDown(c, source);
  }
  void pushDown(int node, int source) {
    if (t_.isLeaf(node)) {
      direct_.emplace_back(node, source);
      return;
    }
    for (int c = t_.childBegin[at(node)]; c < t_.childEnd[at(node)]; ++c) pushDown(c, source);
  }

  const BoxTree& t_;
  const NodeBoxes& boxes_;
  double theta_, points_, tensorCost_;
  std::vector<std::pair<int, int>> stack_, far_, m2p_, p2l_, direct_;
  DualTreeLists out_;
};

}  // namespace

DualTreeLists dualTreeLists(const NormalSplitTree& split, const NodeBoxes& boxes, double theta,
                            int interpolationPoints, double tensorCost) {
  return Traversal(split, boxes, theta, interpolationPoints, tensorCost).run(split.roots);
}

}  // namespace radfmm
