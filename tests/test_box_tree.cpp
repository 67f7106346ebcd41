// The tree and interaction lists the box methods pass over (method.md,
// sections 2 and 5): the one-level tree mirrors the grid, and through U and
// V every receiver meets every source exactly once.

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>

#include "boxes/box_tree.hpp"
#include "boxes/interaction_lists.hpp"
#include "methods/fmm_passes.hpp"
#include "scene/random_patches.hpp"

namespace radfmm {
namespace {

TEST(BoxTree, OneLevelTreeIsTheGridUnderARoot) {
  const Patches p = randomPatches(2000, 5);
  const BoxGrid g = makeBoxGrid(p.centre, 6);
  const BoxTree t = oneLevelTree(g);
  ASSERT_EQ(t.nodes(), g.boxes() + 1);
  EXPECT_EQ(t.parent[0], -1);
  EXPECT_EQ(t.patchesIn(0), p.size()) << "the root holds every patch";
  EXPECT_FALSE(t.isLeaf(0));
  ASSERT_EQ(static_cast<int>(t.leaves.size()), g.boxes());
  for (int b = 0; b < g.boxes(); ++b) {
    const int node = t.leaves[static_cast<size_t>(b)];
    EXPECT_TRUE(t.isLeaf(node));
    EXPECT_EQ(t.parent[static_cast<size_t>(node)], 0);
    EXPECT_EQ(t.level[static_cast<size_t>(node)], 1);
    EXPECT_EQ(t.leafIndex[static_cast<size_t>(node)], b);
    EXPECT_GT(t.patchesIn(node), 0) << "no empty node";
    EXPECT_EQ(t.patchBegin[static_cast<size_t>(node)], g.begin[static_cast<size_t>(b)]);
    EXPECT_EQ(t.patchEnd[static_cast<size_t>(node)], g.begin[static_cast<size_t>(b) + 1]);
    // Exact: both centres are lo + h * odd integers
    EXPECT_EQ((t.centre[static_cast<size_t>(node)] - g.centre(b)).norm(), 0.0);
    // The root's cube contains the leaf's, to rounding of the corner (1e-12 of its size)
    const Vec3 gap = (t.centre[static_cast<size_t>(node)] - t.centre[0]).cwiseAbs();
    EXPECT_LE(gap.maxCoeff() + t.halfWidth[static_cast<size_t>(node)], t.halfWidth[0] * (1 + 1e-12));
  }
}

// Unit densities counted through the lists: each target leaf meets each
// source patch exactly once, by U (adjacent) or by V (separated), never both.
TEST(InteractionLists, EveryReceiverMeetsEverySourceExactlyOnce) {
  const Patches p = randomPatches(3000, 9);
  for (int k : {1, 2, 3, 7}) {
    const BoxGrid g = makeBoxGrid(p.centre, k);
    const BoxTree t = oneLevelTree(g);
    const InteractionLists lists = oneLevelLists(t, g);
    for (int node : t.leaves) {
      std::vector<int> met(static_cast<size_t>(t.nodes()), 0);
      for (int s : lists.u.of(node)) ++met[static_cast<size_t>(s)];
      for (int s : lists.v.of(node)) ++met[static_cast<size_t>(s)];
      Index patches = 0;
      for (int s : t.leaves) {
        EXPECT_EQ(met[static_cast<size_t>(s)], 1) << "K " << k << " target " << node << " source " << s;
        patches += met[static_cast<size_t>(s)] * t.patchesIn(s);
      }
      EXPECT_EQ(patches, p.size()) << "K " << k;
      EXPECT_EQ(met[0], 0) << "the root is in no list";
      // U is adjacency (offsets within 1), V separation (some offset >= 2)
      for (int s : lists.u.of(node)) {
        const auto d = relativeOffset(t, node, s);
        EXPECT_LE(std::max({std::abs(d[0]), std::abs(d[1]), std::abs(d[2])}), 1);
      }
      for (int s : lists.v.of(node)) {
        const auto d = relativeOffset(t, node, s);
        EXPECT_GE(std::max({std::abs(d[0]), std::abs(d[1]), std::abs(d[2])}), 2);
      }
    }
    EXPECT_TRUE(lists.u.of(0).empty());
    EXPECT_TRUE(lists.v.of(0).empty());
  }
}

TEST(InteractionLists, CompiledRangesMergeAdjacentNodes) {
  // Nodes 0..4 own rows [0,3) [3,3) [3,7) [7,10) [10,12); node 1 owns none
  const NodeRows rows{{0, 3, 3, 7, 10}, {3, 3, 7, 10, 12}};
  const std::vector<int> a = {0, 1, 2}, b = {0, 3}, c = {2, 4};
  EXPECT_EQ(rangesOfNodes(a, rows), (Ranges{{0, 7}}));
  EXPECT_EQ(rangesOfNodes(b, rows), (Ranges{{0, 3}, {7, 10}}));
  EXPECT_EQ(rangesOfNodes(c, rows), (Ranges{{3, 7}, {10, 12}}));
  EXPECT_EQ(rangesOfNodes({}, rows), Ranges{});
  // Targets 0, 1, 2: node 0 meets 3 and 4 (adjacent rows: one range), node 1
  // nothing, node 2 meets node 1 (no rows)
  const InteractionList list{{0, 2, 2, 3}, {3, 4, 1}};
  const std::vector<Ranges> compiled = compileList(list, rows);
  ASSERT_EQ(compiled.size(), 3u);
  EXPECT_EQ(compiled[0], (Ranges{{7, 12}}));
  EXPECT_EQ(compiled[1], Ranges{});
  EXPECT_EQ(compiled[2], Ranges{});
}

}  // namespace
}  // namespace radfmm
