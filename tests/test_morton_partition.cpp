// The Morton partition estimate of methods/morton_partition.hpp (issue 13,
// part 7): one rank needs nothing from elsewhere; over P ranks every row
// is owned once, leaf work (P2P, M2P) is split without repeats, and each
// rank's remote patches and multipoles are exactly those a plain
// enumeration of its targets' lists finds outside its own rows.

#include <gtest/gtest.h>

#include <set>
#include <string>

#include "boxes/admissibility.hpp"
#include "boxes/normal_split.hpp"
#include "methods/dual_tree.hpp"
#include "methods/morton_partition.hpp"
#include "scene_tree.hpp"

namespace radfmm {
namespace {

size_t at(int i) { return static_cast<size_t>(i); }

struct SceneLists {
  NormalSplitTree split;
  DualTreeLists lists;
};

// Scene B at N = 3000, leaf size 32; tensor cost 0.05 sends most facing,
// separated pairs through the far field (at this N the default keeps
// nearly all of them P2P), so that every list is exercised.
SceneLists sceneLists() {
  const testing::SceneTree tree = testing::sceneTree("b.json", 3000, 32);
  SceneLists s;
  s.split = tree.split;
  s.lists = dualTreeLists(s.split, tree.boxes, 0.5, 27, 0.05);
  return s;
}

// Rank q's rows [first, last), from the estimate's row counts (contiguous, in order)
std::pair<Index, Index> rowsOf(const PartitionEstimate& e, int q) {
  Index first = 0;
  for (int k = 0; k < q; ++k) first += e.perRank[at(k)].rows;
  return {first, first + e.perRank[at(q)].rows};
}

TEST(MortonPartition, OneRankNeedsNothingFromElsewhere) {
  const SceneLists s = sceneLists();
  const BoxTree& t = s.split.tree;
  ASSERT_GT(s.lists.far.entries(), 0) << "the far field is exercised";
  const PartitionEstimate e = estimatePartition(t, s.lists, 1, 27, 0.05);
  ASSERT_EQ(e.perRank.size(), 1u);
  const RankShare& r = e.perRank[0];
  EXPECT_EQ(r.rows, static_cast<Index>(t.order.size()));
  EXPECT_EQ(r.remoteMultipoles, 0);
  EXPECT_EQ(r.remotePatches, 0);
  EXPECT_EQ(r.sharedNodes, 0);
  EXPECT_EQ(r.peers, 0);
  // Shares are ratios of the same integer counts: exact up to rounding
  EXPECT_NEAR(r.p2p, 1.0, 1e-12);
  EXPECT_NEAR(r.m2l, 1.0, 1e-12);
}

TEST(MortonPartition, RanksSplitTheWorkAndNeedWhatTheirListsName) {
  const SceneLists s = sceneLists();
  const BoxTree& t = s.split.tree;
  const auto n = static_cast<Index>(t.order.size());
  for (int ranks : {2, 4, 7}) {
    SCOPED_TRACE(ranks);
    const PartitionEstimate e = estimatePartition(t, s.lists, ranks, 27, 0.05);
    ASSERT_EQ(e.perRank.size(), at(ranks));
    Index rows = 0;
    double p2p = 0, m2l = 0;
    for (const RankShare& r : e.perRank) {
      EXPECT_GT(r.rows, 0) << "every rank gets leaves: " << t.leaves.size() << " of them";
      rows += r.rows;
      p2p += r.p2p;
      m2l += r.m2l;
    }
    EXPECT_EQ(rows, n);
    // A leaf is one rank's: P2P is split without repeats (rounding only);
    // shared inner nodes repeat their M2L on each owner
    EXPECT_NEAR(p2p, 1.0, 1e-12);
    EXPECT_GE(m2l, 1.0 - 1e-12);
    // The plain enumeration: row owners, then each rank's targets' sources
    std::vector<int> owner(at(static_cast<int>(n)));
    for (int q = 0; q < ranks; ++q) {
      const auto [b, e2] = rowsOf(e, q);
      for (Index r = b; r < e2; ++r) owner[static_cast<size_t>(r)] = q;
    }
    for (int q = 0; q < ranks; ++q) {
      std::set<Index> patches;
      std::set<int> multipoles;
      std::set<int> peers;
      Index shared = 0;
      for (int node = 0; node < t.nodes(); ++node) {
        std::set<int> holders;
        for (Index r = t.patchBegin[at(node)]; r < t.patchEnd[at(node)]; ++r) holders.insert(owner[static_cast<size_t>(r)]);
        if (!holders.count(q)) continue;
        if (holders.size() > 1) ++shared;
        const auto needPatches = [&](int source) {
          for (Index r = t.patchBegin[at(source)]; r < t.patchEnd[at(source)]; ++r) {
            if (owner[static_cast<size_t>(r)] != q) {
              patches.insert(r);
              peers.insert(owner[static_cast<size_t>(r)]);
            }
          }
        };
        const auto needMultipole = [&](int source) {
          std::set<int> of;
          for (Index r = t.patchBegin[at(source)]; r < t.patchEnd[at(source)]; ++r) of.insert(owner[static_cast<size_t>(r)]);
          if (of.size() == 1 && *of.begin() == q) return;
          multipoles.insert(source);
          for (int o : of) {
            if (o != q) peers.insert(o);
          }
        };
        for (int source : s.lists.far.of(node)) needMultipole(source);
        for (int source : s.lists.m2p.of(node)) needMultipole(source);
        for (int source : s.lists.p2l.of(node)) needPatches(source);
        for (int source : s.lists.direct.of(node)) needPatches(source);
      }
      const RankShare& r = e.perRank[at(q)];
      EXPECT_EQ(r.remotePatches, static_cast<Index>(patches.size())) << "rank " << q;
      EXPECT_EQ(r.remoteMultipoles, static_cast<Index>(multipoles.size())) << "rank " << q;
      EXPECT_EQ(r.sharedNodes, shared) << "rank " << q;
      EXPECT_EQ(r.peers, static_cast<int>(peers.size())) << "rank " << q;
      EXPECT_GT(r.remotePatches, 0) << "neighbouring ranks' leaves meet";
    }
  }
}

}  // namespace
}  // namespace radfmm
