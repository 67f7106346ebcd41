// The order in which mixed pairs get the budget (methods/mixed_order.hpp):
// a candidate's work is its subtree's, its priority work saved per unit of
// error; the plan hands the budget to the higher priority first, skips the
// descendants of an admitted pair (its ancestors may absorb it), and on scene A admits in descending
// priority within the budget, leaving fewer mixed direct pairs than the
// breadth-first order.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "boxes/admissibility.hpp"
#include "methods/dual_tree.hpp"
#include "methods/mixed_order.hpp"
#include "methods/mixed_pairs.hpp"
#include "methods/mlfmm.hpp"
#include "mixed_budget_inputs.hpp"
#include "scene_fields.hpp"

namespace radfmm {
namespace {

using testing::BudgetInputs;
using testing::budgetInputs;

const Patches& sceneA() { return testing::cachedScene("a.json", 3000).patches; }

TEST(MixedOrder, PrioritiesAddTheSubtreesWork) {
  // Four hand-built candidates on real nodes: 0 <- 1 <- 2 and 0 <- 3. Work
  // is summed bottom up; priority = work / (receivers x error), the better
  // of zero and (when allowed) smooth less its far pass. The same double
  // operations as the code: equal to rounding (EXPECT_DOUBLE_EQ, 4 ulp).
  const BudgetInputs inputs = budgetInputs(sceneA());
  const BoxTree& t = inputs.split.tree;
  const int node = t.leaves.front();
  std::vector<MixedCandidate> c(4);
  for (auto& m : c) {
    m.target = m.source = node;
    m.zeroError = 0.5f;
  }
  c[0].work = 10.0;
  c[1].parent = 0;
  c[1].work = 5.0;
  c[2].parent = 1;
  c[2].work = 3.0;
  c[3].parent = 0;
  c[3].work = 1.0;
  c[3].smoothAllowed = true;
  c[3].smoothError = 0.125f;
  c[3].farCost = 0.5f;
  const std::vector<double> p = mixedPriorities(c, t);
  EXPECT_DOUBLE_EQ(c[2].work, 3.0);
  EXPECT_DOUBLE_EQ(c[1].work, 8.0);
  EXPECT_DOUBLE_EQ(c[3].work, 1.0);
  EXPECT_DOUBLE_EQ(c[0].work, 19.0);
  const double receivers = static_cast<double>(t.patchesIn(node));
  EXPECT_DOUBLE_EQ(p[0], 19.0 / (receivers * 0.5));
  EXPECT_DOUBLE_EQ(p[1], 8.0 / (receivers * 0.5));
  EXPECT_DOUBLE_EQ(p[3], 0.5 / (receivers * 0.125)) << "smooth's 4 beats zero's 2 per receiver";
}

// Two mixed leaf pairs with one target whose zero bounds (cap 0: bounds
// only) each fit `tolerance` alone but not together: found on scene A.
struct Rivals {
  int target = -1, first = -1, second = -1;
  double tolerance = 0.0;
};
Rivals findRivals(const BudgetInputs& inputs) {
  const BoxTree& t = inputs.split.tree;
  const MixedPairBudget probe = inputs.budget(0.5, 0.0);
  std::vector<double> a, b;
  for (int target : t.leaves) {
    std::vector<int> mixed;
    for (int source : t.leaves) {
      if (classifyPair(inputs.boxes, target, source) == PairClass::Mixed) mixed.push_back(source);
    }
    for (size_t x = 0; x + 1 < mixed.size(); ++x) {
      a.resize(probe.errorRows(target));
      b.resize(probe.errorRows(target));
      const auto sa = probe.screen(target, mixed[x], false, a.data());
      const auto sb = probe.screen(target, mixed[x + 1], false, b.data());
      if (sa.decidedRefine || sb.decidedRefine) continue;  // rows incomplete
      double maxA = 0, maxB = 0, maxSum = 0;
      for (Index k = 0; k < sa.bound.rows; ++k) {
        maxA = std::max(maxA, sa.bound.zero[k]);
        maxB = std::max(maxB, sb.bound.zero[k]);
        maxSum = std::max(maxSum, sa.bound.zero[k] + sb.bound.zero[k]);
      }
      const double tolerance = std::max(maxA, maxB) * (1 + 1e-6);
      if (maxA > 0 && maxB > 0 && maxSum > tolerance && tolerance < 0.5) {
        return {target, mixed[x], mixed[x + 1], tolerance};
      }
    }
  }
  return {};
}

TEST(MixedOrder, PlanGivesTheBudgetToTheHigherPriorityFirst) {
  // The rivals as two candidates, the first in survey order: with equal
  // priorities (ties keep survey order, as breadth first does) the first
  // is admitted and the second no longer fits; with the second's priority
  // higher, the second is admitted and the first refined. Either way the
  // budget holds (largest spent <= tolerance, no margin: the admission is
  // an inequality against the same doubles).
  const BudgetInputs inputs = budgetInputs(sceneA());
  const Rivals r = findRivals(inputs);
  ASSERT_GE(r.target, 0) << "scene A at N = 3000 has rival mixed leaf pairs";
  std::vector<MixedCandidate> c(2);
  c[0].target = c[1].target = r.target;
  c[0].source = r.first;
  c[1].source = r.second;
  for (const bool secondFirst : {false, true}) {
    SCOPED_TRACE(secondFirst ? "second's priority higher" : "equal priorities");
    MixedPairBudget budget = inputs.budget(r.tolerance, 0.0);
    double screen = 0, check = 0, admit = 0;
    const MixedPlan plan = planMixedPairs(budget, c, {1.0, secondFirst ? 2.0 : 1.0}, &screen, &check, &admit);
    ASSERT_EQ(plan.size(), 1u);
    const int admitted = secondFirst ? r.second : r.first;
    EXPECT_EQ(plan.count(pairKey(r.target, admitted)), 1u);
    EXPECT_EQ(plan.at(pairKey(r.target, admitted)), MixedPairBudget::Treatment::Zero);
    EXPECT_LE(budget.largestSpent(), r.tolerance);
  }
}

TEST(MixedOrder, AnAdmittedPairsDescendantsAreSkippedItsAncestorsNot) {
  // A mixed pair (T, S), T not a leaf, and its child pair (T's child, S),
  // also mixed, as parent and child candidates, a budget (0.99) that admits
  // both together (each one's exact zero error is below 0.5): the parent
  // first, the child is skipped (the planned traversal would never reach
  // it); the child first, the parent is still admitted and absorbs it.
  const BudgetInputs inputs = budgetInputs(sceneA());
  const BoxTree& t = inputs.split.tree;
  const MixedPairBudget probe = inputs.budget(0.99, INFINITY);
  const auto smallError = [&](int target, int source) {
    std::vector<double> rows(probe.errorRows(target));
    const auto e = probe.check(target, source, rows.data());
    return *std::max_element(e.zero, e.zero + e.rows) < 0.5;
  };
  int parentTarget = -1, childTarget = -1, source = -1;
  for (int target = 0; target < t.nodes() && source < 0; ++target) {
    if (t.isLeaf(target) || t.patchesIn(target) > 4 * BudgetInputs::kLeafSize) continue;
    for (int s : t.leaves) {
      if (classifyPair(inputs.boxes, target, s) != PairClass::Mixed) continue;
      const int child = t.childBegin[static_cast<size_t>(target)];
      if (classifyPair(inputs.boxes, child, s) != PairClass::Mixed) continue;
      if (!smallError(target, s) || !smallError(child, s)) continue;
      parentTarget = target;
      childTarget = child;
      source = s;
      break;
    }
  }
  ASSERT_GE(source, 0);
  std::vector<MixedCandidate> c(2);
  c[0].target = parentTarget;
  c[1].target = childTarget;
  c[0].source = c[1].source = source;
  c[1].parent = 0;
  for (const bool childFirst : {false, true}) {
    SCOPED_TRACE(childFirst ? "child first" : "parent first");
    MixedPairBudget budget = inputs.budget(0.99, INFINITY);
    double screen = 0, check = 0, admit = 0;
    const MixedPlan plan = planMixedPairs(budget, c, {1.0, childFirst ? 2.0 : 0.5}, &screen, &check, &admit);
    EXPECT_EQ(plan.count(pairKey(parentTarget, source)), 1u);
    EXPECT_EQ(plan.count(pairKey(childTarget, source)), childFirst ? 1u : 0u);
    EXPECT_EQ(budget.admitted().size(), childFirst ? 2u : 1u);
    EXPECT_LE(budget.largestSpent(), 0.99);
  }
}

TEST(MixedOrder, SceneAAdmitsByDescendingPriorityWithinTheBudget) {
  // Scene A at N = 3000, leaf size 16, the default cap and theta, a budget
  // of 1e-4 (the default): the planned traversal admits in descending
  // priority (every admitted priority > 0: breadth first records 0, so this
  // fails on the old order), within the budget per receiver, and its classes
  // still add up to N^2.
  const double tolerance = 1e-4;
  const Patches& p = sceneA();
  const BudgetInputs inputs = budgetInputs(p);
  const double cap = kMixedCheckLeavesPerPatch * BudgetInputs::kLeafSize * static_cast<double>(p.size());
  MixedPairBudget budget = inputs.budget(tolerance, cap);
  const DualTreeLists lists = dualTreeLists(inputs.split, inputs.boxes, kDefaultTheta, 125,
                                            kTensorCostPerPair, &budget, nullptr, MixedOrder::SavedWorkPerError);
  const auto& admitted = budget.admitted();
  ASSERT_GT(admitted.size(), 0u);
  for (size_t k = 0; k < admitted.size(); ++k) {
    ASSERT_GT(admitted[k].priority, 0.0) << k;
    if (k > 0) {
      ASSERT_LE(admitted[k].priority, admitted[k - 1].priority) << k;
    }
  }
  EXPECT_LE(budget.largestSpent(), tolerance);
  EXPECT_EQ(lists.zeroPairs + lists.farPairs + lists.mixedZeroPairs + lists.mixedFarPairs + lists.directPairs,
            p.size() * p.size());
  EXPECT_GT(lists.mixedCandidates, static_cast<Index>(admitted.size()));
  // Against breadth first on the same inputs (no shapes' zeros): fewer
  // mixed direct pairs, measured 1,573,963 against 1,592,777 (with the
  // shapes' zeros, as mlfmm runs, 1,348,403 against 1,450,972:
  // test_zero_by_shape.cpp)
  MixedPairBudget breadth = inputs.budget(tolerance, cap);
  const DualTreeLists old = dualTreeLists(inputs.split, inputs.boxes, kDefaultTheta, 125, kTensorCostPerPair,
                                          &breadth, nullptr, MixedOrder::BreadthFirst);
  RecordProperty("direct_mixed_saved_work_per_error", std::to_string(lists.directMixedPairs));
  RecordProperty("direct_mixed_breadth_first", std::to_string(old.directMixedPairs));
  RecordProperty("direct_saved_work_per_error", std::to_string(lists.directPairs));
  RecordProperty("direct_breadth_first", std::to_string(old.directPairs));
  std::printf("direct mixed: saved work per error %ld, breadth first %ld; direct %ld / %ld\n",
              static_cast<long>(lists.directMixedPairs), static_cast<long>(old.directMixedPairs),
              static_cast<long>(lists.directPairs), static_cast<long>(old.directPairs));
  EXPECT_LT(lists.directMixedPairs, old.directMixedPairs);
}

}  // namespace
}  // namespace radfmm
