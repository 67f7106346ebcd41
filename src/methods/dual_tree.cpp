#include "methods/dual_tree.hpp"

#include <algorithm>
#include <cmath>
#include <deque>
#include <utility>

#include "core/timer.hpp"

namespace radfmm {
namespace {

size_t at(int i) { return static_cast<size_t>(i); }

// Pairs (target, source) as compressed rows over target ids, sources
// ordered by `key` within a row. Bucketed by target (counting sort), then
// each row sorted alone: one sort of the whole vector, by (target, key),
// was most of the lists' 4 s at N = 1e6 on scene A. No two pairs of a row
// share a key (a patch pair is in one node pair only; a node and its first
// child share patchBegin, but one covers the other), so the rows do not
// depend on the sort.
template <class Key>
InteractionList toList(std::vector<std::pair<int, int>> pairs, int nodes, Key key) {
  InteractionList l;
  l.begin.assign(at(nodes) + 1, 0);
  for (const auto& p : pairs) ++l.begin[at(p.first) + 1];
  for (size_t k = 1; k < l.begin.size(); ++k) l.begin[k] += l.begin[k - 1];
  l.source.resize(pairs.size());
  std::vector<Index> next(l.begin.begin(), l.begin.end() - 1);
  for (const auto& [t, s] : pairs) l.source[static_cast<size_t>(next[at(t)]++)] = s;
  pairs = {};
#pragma omp parallel for schedule(dynamic, 256)
  for (int t = 0; t < nodes; ++t) {
    std::sort(l.source.begin() + l.begin[at(t)], l.source.begin() + l.begin[at(t) + 1],
              [&](int x, int y) { return key(x) < key(y); });
  }
  return l;
}

// A pass's cost for a pair, in P2P pairs (dual_tree.hpp)
double farPassCost(const BoxTree& t, int target, int source, int points, const FarCosts& costs, FarPass pass) {
  const double p = static_cast<double>(points);
  switch (pass) {
    case FarPass::M2L: return costs.m2l(points);
    case FarPass::M2P: return t.isLeaf(target) ? costs.tensor * static_cast<double>(t.patchesIn(target)) * p : INFINITY;
    case FarPass::P2L: return costs.p2l && t.isLeaf(source) ? costs.tensor * static_cast<double>(t.patchesIn(source)) * p : INFINITY;
    case FarPass::P2P: break;
  }
  return static_cast<double>(t.patchesIn(target)) * static_cast<double>(t.patchesIn(source));
}

class Traversal {
 public:
  // What the traversal does with a screenable mixed pair (mixed_order.hpp):
  //   Greedy   screens it and lets the budget decide, in queue order
  //   Survey   records it as a candidate and refines it (no budget spent)
  //   Planned  admits it as `plan` says, else refines it (no screens)
  enum class Mode { Greedy, Survey, Planned };

  Traversal(const NormalSplitTree& split, const NodeBoxes& boxes, double theta, int points,
            const FarCosts& costs, MixedPairBudget* mixed, const ZeroByShape* byShape, Mode mode = Mode::Greedy,
            const MixedPlan* plan = nullptr)
      : t_(split.tree), boxes_(boxes), theta_(theta), points_(points),
        costs_(costs), mixed_(mixed), byShape_(byShape), mode_(mode), plan_(plan) {}

  // The survey's candidates (Mode::Survey), in visit order
  std::vector<MixedCandidate>& candidates() { return candidates_; }

  DualTreeLists run(const std::vector<int>& roots) {
    for (int a : roots) {
      for (int b : roots) queue_.push_back({a, b, -1});
    }
    // In chunks of the queue: the classification and the mixed pairs'
    // screens (pure functions of the pair and of the budget spent before the
    // chunk) in parallel; then, in queue order, which screened pairs the
    // exact check gets within its cap; those checks in parallel; then the
    // visits in queue order, so that the budget is spent as by one thread
    std::vector<Queued> chunk;
    std::vector<size_t> storageAt;  // per chunk pair: its screen's and check's rows in the buffers
    std::vector<Classified> classified;
    std::vector<size_t> toScreen, toCheck;
    // The per-receiver rows of a chunk's screens and of its checks, reused
    // from chunk to chunk (they only grow), for the pairs screened only:
    // rows for every checkable pair (most are zero or facing on scene B)
    // grew them to 32 MB, zeroed and faulted in
    std::vector<double> screenRows, checkRows;
    Timer timer;
    while (!queue_.empty()) {
      chunk.clear();
      size_t checkableRows = 0;
      while (!queue_.empty() && chunk.size() < kChunkPairs && checkableRows < kChunkRows) {
        chunk.push_back(queue_.front());
        queue_.pop_front();
        const Queued& q = chunk.back();
        if (screening() && mixed_->checkable(q.target, q.source)) checkableRows += mixed_->errorRows(q.target);
      }
      classified.assign(chunk.size(), {});
      const auto count = static_cast<Index>(chunk.size());
#pragma omp parallel for schedule(dynamic, 16)
      for (Index k = 0; k < count; ++k) {
        const int target = chunk[static_cast<size_t>(k)].target, source = chunk[static_cast<size_t>(k)].source;
        Classified& c = classified[static_cast<size_t>(k)];
        c.bounds = pairBounds(boxes_, target, source);
        c.cls = classify(c.bounds);
        if (byShape_ && byShape_->zero(target, source)) {
          // Zero whatever the bounds say (their class kept for the metrics)
          c.byShape = true;
          c.boundsCls = c.cls;
          c.cls = PairClass::Zero;
          continue;
        }
        c.screened = c.cls == PairClass::Mixed && mixed_ && mixed_->checkable(target, source);
        if (!c.screened) continue;
        c.smooth = separated(target, source) &&
                   farCost(target, source) < static_cast<double>(t_.patchesIn(target) * t_.patchesIn(source));
      }
      // The screened pairs' rows in the buffers (breadth first only)
      toScreen.clear();
      storageAt.assign(chunk.size(), 0);
      size_t rows = 0;
      for (size_t k = 0; k < chunk.size(); ++k) {
        if (!classified[k].screened || !screening()) continue;
        toScreen.push_back(k);
        storageAt[k] = rows;
        rows += mixed_->errorRows(chunk[k].target);
      }
      if (screenRows.size() < rows) {
        screenRows.resize(rows);
        checkRows.resize(rows);
      }
      // No team for an empty or one-pair loop: past the check's cap, most
      // chunks at N = 1e6 check nothing, and on two cores of a virtual
      // machine each wake-up of the sleeping threads costs (passive waits,
      // Makefile)
      const auto screens = static_cast<Index>(toScreen.size());
#pragma omp parallel for schedule(dynamic, 1) if (screens > 1)
      for (Index m = 0; m < screens; ++m) {
        const size_t k = toScreen[static_cast<size_t>(m)];
        Classified& c = classified[k];
        c.screen = mixed_->screen(chunk[k].target, chunk[k].source, c.smooth, screenRows.data() + storageAt[k], c.bounds);
      }
      lap(out_.stages.classifyAndScreen, timer);
      toCheck.clear();
      for (size_t k = 0; k < chunk.size(); ++k) {
        Classified& c = classified[k];
        if (c.screened && screening() && mixed_->reserveCheck(chunk[k].target, chunk[k].source, c.screen, c.smooth)) {
          toCheck.push_back(k);
        }
      }
      lap(out_.stages.reserve, timer);
      const auto checks = static_cast<Index>(toCheck.size());
#pragma omp parallel for schedule(dynamic, 1) if (checks > 1)
      for (Index m = 0; m < checks; ++m) {
        const size_t k = toCheck[static_cast<size_t>(m)];
        classified[k].check = mixed_->check(chunk[k].target, chunk[k].source, checkRows.data() + storageAt[k]);
        classified[k].checked = true;
      }
      lap(out_.stages.check, timer);
      for (size_t k = 0; k < chunk.size(); ++k) visit(chunk[k], classified[k]);
      lap(out_.stages.visit, timer);
    }
    if (mode_ == Mode::Survey) return std::move(out_);  // its counts only: the lists are the planned traversal's
    out_.far = farList(std::move(far_), t_.nodes());
    out_.m2p = farList(std::move(m2p_), t_.nodes());
    out_.p2l = farList(std::move(p2l_), t_.nodes());
    out_.direct = directList(std::move(direct_), t_);
    lap(out_.stages.lists, timer);
    return std::move(out_);
  }

 private:
  // Node pairs per parallel chunk, and the receiver rows of the screens and
  // exact checks a chunk may hold (two doubles each in each buffer): 4096
  // pairs keep two threads busy, 2^21 doubles per buffer bound them to 32 MB.
  static constexpr size_t kChunkPairs = 4096;
  static constexpr size_t kChunkRows = size_t(1) << 21;

  // A node pair to visit, and the candidate (Mode::Survey) it descends from, -1 for none
  struct Queued {
    int target, source, owner;
  };

  // Breadth first only: the survey and the planned traversal screen nothing
  bool screening() const { return mixed_ != nullptr && mode_ == Mode::Greedy; }

  static void lap(double& stage, Timer& timer) {
    stage += timer.seconds();
    timer.restart();
  }

  struct Classified {
    PairBounds bounds{};
    PairClass cls = PairClass::Mixed;
    bool byShape = false;   // zero by its shapes (ZeroByShape)
    PairClass boundsCls = PairClass::Mixed;  // then: the class its bounds gave
    bool screened = false;  // a mixed pair the budget screened
    bool smooth = false;    // and may admit as smooth (separated, far pass cheaper than P2P)
    MixedPairBudget::Screen screen;
    bool checked = false;   // and checked exactly
    MixedPairBudget::Errors check;
  };

  void visit(const Queued& q, const Classified& c) {
    const int target = q.target, source = q.source;
    int owner = q.owner;
    ++out_.nodePairsVisited;
    const Index pairs = t_.patchesIn(target) * t_.patchesIn(source);
    const PairClass cls = c.cls;
    if (cls == PairClass::Zero) {
      out_.zeroPairs += pairs;
      if (c.byShape) {
        out_.shapeZeroPairs += pairs;
        ++out_.shapeZeroNodePairs;
        ++(c.boundsCls == PairClass::Zero     ? out_.shapeZeroBoundsZero
           : c.boundsCls == PairClass::Mixed ? out_.shapeZeroBoundsMixed
                                             : out_.shapeZeroBoundsFacing);
      }
      return;
    }
    if (cls == PairClass::Facing && separated(target, source)) {
      charge(owner, farOrDirect(target, source, pairs));
      return;
    }
    if (c.screened && mode_ == Mode::Survey) {
      MixedCandidate m;
      m.target = target;
      m.source = source;
      m.parent = owner;
      m.smoothAllowed = c.smooth;
      const ErrorEstimates e = mixedErrorEstimates(boxes_, target, source, c.bounds, mixed_->sourceWeight(source));
      m.zeroError = static_cast<float>(e.zero);
      m.smoothError = static_cast<float>(e.smooth);
      m.farCost = c.smooth ? static_cast<float>(farCost(target, source)) : 0.0f;
      owner = static_cast<int>(candidates_.size());
      candidates_.push_back(m);
    } else if (c.screened) {
      MixedPairBudget::Treatment treatment = MixedPairBudget::Treatment::Refine;
      if (mode_ == Mode::Greedy) {
        treatment = mixed_->admit(target, source, c.screen, c.checked ? &c.check : nullptr, c.smooth);
      } else if (const auto planned = plan_->find(pairKey(target, source)); planned != plan_->end()) {
        treatment = planned->second;
      }
      switch (treatment) {
        case MixedPairBudget::Treatment::Zero:
          out_.mixedZeroPairs += pairs;
          return;
        case MixedPairBudget::Treatment::Smooth:
          addFar(target, source);
          out_.mixedFarPairs += pairs;
          return;
        case MixedPairBudget::Treatment::Refine:
          break;
      }
    }
    const bool tLeaf = t_.isLeaf(target), sLeaf = t_.isLeaf(source);
    if (tLeaf && sLeaf) {
      addDirect(target, source, cls);
      charge(owner, static_cast<double>(pairs));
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
      for (int b = s0; b < s1; ++b) queue_.push_back({a, b, owner});
    }
  }

  // A product's cost for one apply, to the candidate it descends from (Mode::Survey)
  void charge(int owner, double cost) {
    if (owner >= 0) candidates_[static_cast<size_t>(owner)].work += cost;
  }

  double farCost(int target, int source) const {
    return farPassCost(t_, target, source, points_, costs_, cheapestFarPass(t_, target, source, points_, costs_));
  }

  // The cheapest pass for a facing, separated pair (dual_tree.hpp); returns its cost
  double farOrDirect(int target, int source, Index pairs) {
    if (cheapestPass(t_, target, source, points_, costs_) == FarPass::P2P) {
      addDirect(target, source, PairClass::Facing);
      return static_cast<double>(pairs);
    }
    out_.farPairs += pairs;
    addFar(target, source);
    return farCost(target, source);
  }

  // Into the cheapest far pass's list
  void addFar(int target, int source) {
    switch (cheapestFarPass(t_, target, source, points_, costs_)) {
      case FarPass::M2L: far_.emplace_back(target, source); break;
      case FarPass::M2P: m2p_.emplace_back(target, source); break;
      default: p2l_.emplace_back(target, source); break;
    }
  }

  bool separated(int target, int source) const {
    const double r = std::sqrt(3.0) * (t_.halfWidth[at(target)] + t_.halfWidth[at(source)]);
    if (!(r <= theta_ * (t_.centre[at(target)] - t_.centre[at(source)]).norm())) return false;
    return costs_.minFarGap.empty() || cubeGap(t_, target, source) >= costs_.minFarGap[at(source)];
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
  double theta_;
  int points_;
  FarCosts costs_;
  MixedPairBudget* mixed_;
  const ZeroByShape* byShape_;
  Mode mode_;
  const MixedPlan* plan_;  // Mode::Planned
  std::vector<MixedCandidate> candidates_;  // Mode::Survey
  std::deque<Queued> queue_;  // the pairs to visit, a queue (breadth first)
  std::vector<std::pair<int, int>> far_, m2p_, p2l_, direct_;
  DualTreeLists out_;
};

}  // namespace

FarPass cheapestFarPass(const BoxTree& tree, int target, int source, int points, const FarCosts& costs) {
  const double m2l = farPassCost(tree, target, source, points, costs, FarPass::M2L);
  const double m2p = farPassCost(tree, target, source, points, costs, FarPass::M2P);
  const double p2l = farPassCost(tree, target, source, points, costs, FarPass::P2L);
  if (m2l <= std::min(m2p, p2l)) return FarPass::M2L;
  return m2p <= p2l ? FarPass::M2P : FarPass::P2L;
}

FarPass cheapestPass(const BoxTree& tree, int target, int source, int points, const FarCosts& costs) {
  const FarPass far = cheapestFarPass(tree, target, source, points, costs);
  const double p2p = farPassCost(tree, target, source, points, costs, FarPass::P2P);
  return p2p <= farPassCost(tree, target, source, points, costs, far) ? FarPass::P2P : far;
}

InteractionList farList(std::vector<std::pair<int, int>> pairs, int nodes) {
  return toList(std::move(pairs), nodes, [](int s) { return s; });
}

InteractionList directList(std::vector<std::pair<int, int>> pairs, const BoxTree& tree) {
  return toList(std::move(pairs), tree.nodes(), [&](int s) { return tree.patchBegin[at(s)]; });
}

DualTreeLists dualTreeLists(const NormalSplitTree& split, const NodeBoxes& boxes, double theta,
                            int interpolationPoints, const FarCosts& costs, MixedPairBudget* mixed,
                            const ZeroByShape* byShape, MixedOrder order) {
  if (!mixed || order == MixedOrder::BreadthFirst) {
    return Traversal(split, boxes, theta, interpolationPoints, costs, mixed, byShape).run(split.roots);
  }
  // Survey, plan, then the traversal that admits the plan (mixed_order.hpp)
  Timer timer;
  std::vector<MixedCandidate> candidates;
  Index surveyed = 0;
  {
    Traversal survey(split, boxes, theta, interpolationPoints, costs, mixed, byShape, Traversal::Mode::Survey);
    surveyed = survey.run(split.roots).nodePairsVisited;
    candidates = std::move(survey.candidates());
  }
  const double surveySeconds = timer.seconds();
  const std::vector<double> priorities = mixedPriorities(candidates, split.tree);
  double screen = 0.0, check = 0.0, admit = 0.0;
  const MixedPlan plan = planMixedPairs(*mixed, candidates, priorities, &screen, &check, &admit);
  const auto count = static_cast<Index>(candidates.size());
  candidates = {};
  DualTreeLists out = Traversal(split, boxes, theta, interpolationPoints, costs, mixed, byShape,
                                Traversal::Mode::Planned, &plan)
                          .run(split.roots);
  out.mixedCandidates = count;
  out.surveyNodePairsVisited = surveyed;
  out.stages.survey = surveySeconds;
  out.stages.planScreen = screen;
  out.stages.planCheck = check;
  out.stages.planAdmit = admit;
  return out;
}

}  // namespace radfmm
