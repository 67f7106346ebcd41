// The traversal's far-pass costs (FarCosts, methods/dual_tree.hpp): a
// cheaper M2L entry moves facing, separated pairs from P2P to M2L, and
// every patch pair stays in exactly one class whatever the costs.

#include <gtest/gtest.h>

#include <string>

#include "core/error.hpp"
#include "methods/dual_tree.hpp"
#include "methods/mlfmm.hpp"
#include "scene_tree.hpp"

namespace radfmm {
namespace {

// Scene B at N = 20,000, leaf size 64, order 5 (125 points): the default
// costs keep most separated pairs at the finer levels in P2P there
testing::SceneTree sceneB() { return testing::sceneTree("b.json", 20000, 64); }

TEST(FarCosts, CheaperM2lEntriesMovePairsFromP2pToM2l) {
  const testing::SceneTree t = sceneB();
  const int points = 125;
  // A tensor cost alone prices M2L as before FarCosts, P^2 tensor
  // evaluations (so every caller that passes one gets the lists it got);
  // a share scales M2L only
  EXPECT_EQ(FarCosts(kTensorCostPerPair).m2l(points), kTensorCostPerPair * points * points);
  EXPECT_EQ(FarCosts(kTensorCostPerPair, 0.25).m2l(points), 0.25 * kTensorCostPerPair * points * points);
  EXPECT_EQ(FarCosts(kTensorCostPerPair, 0.25).tensor, kTensorCostPerPair);
  const DualTreeLists plain = dualTreeLists(t.split, t.boxes, 0.5, points, kTensorCostPerPair);
  const DualTreeLists cheap =
      dualTreeLists(t.split, t.boxes, 0.5, points, FarCosts(kTensorCostPerPair, kPerOffsetM2lCostShare));
  // A quarter of the cost: more M2L entries, fewer P2P pairs (at this N
  // and leaf size, most of the far field's candidates are on the margin)
  EXPECT_GT(cheap.far.source.size(), plain.far.source.size());
  EXPECT_LT(cheap.directPairs, plain.directPairs);
  // Every patch pair in one class, under either costs (exact counts)
  const Index n = t.centres.rows();
  for (const DualTreeLists* l : {&plain, &cheap}) {
    EXPECT_EQ(l->zeroPairs + l->farPairs + l->directPairs, n * n);
  }
  // The zero pairs do not depend on the costs
  EXPECT_EQ(cheap.zeroPairs, plain.zeroPairs);
}

TEST(FarCosts, PerOffsetModeSetsItsShareAndBadSharesAreRefused) {
  MlfmmOptions o;
  EXPECT_EQ(o.m2lCostShare, 1.0);
  setM2lMode(o, "per-offset", kDefaultM2lRankTolerance);
  EXPECT_EQ(o.m2lCostShare, kPerOffsetM2lCostShare);
  MlfmmOptions onTheFly;
  setM2lMode(onTheFly, "on-the-fly", kDefaultM2lRankTolerance);
  EXPECT_EQ(onTheFly.m2lCostShare, 1.0);
  // A share of 0 or above 1 is no cost model: refused before any work
  const Patches& p = testing::cachedScene("b.json", 20000).patches;
  for (double share : {0.0, -1.0, 1.5}) {
    MlfmmOptions bad;
    bad.m2lCostShare = share;
    EXPECT_THROW(makeMlfmm(p, bad, Precision::Float), InputError) << share;
  }
}

}  // namespace
}  // namespace radfmm
