// Mirrored P2P (methods/mirrored_p2p.hpp): a leaf pair in both directions
// summed by one loop gives what the gather gives for both entries; the
// entries it takes and leaves add up to the list; chunks and threads do not
// change a bit; mlfmm with it on equals mlfmm with it off to rounding.

#include <gtest/gtest.h>
#include <fmt/format.h>
#include <omp.h>

#include <string>
#include <utility>
#include <vector>

#include "boxes/box_tree.hpp"
#include "methods/box_layout.hpp"
#include "methods/dual_tree.hpp"
#include "methods/fmm_passes.hpp"
#include "methods/mirrored_p2p.hpp"
#include "methods/mlfmm.hpp"
#include "scene/random_patches.hpp"
#include "scene_fields.hpp"

namespace radfmm {
namespace {

using testing::applyOnce;
using testing::testField;

// Random patches on a 4^3 grid of leaves (one-level tree): every leaf's list
// holds every leaf but, for a third of the pairs, only one direction, so
// that the mirrored pass takes some entries and the gather keeps the rest.
struct Fixture {
  Patches patches = randomPatches(1500, 11, 0.03);
  BoxLayout<double> layout = makeBoxLayout<double>(patches, 4);
  BoxTree tree = oneLevelTree(layout.grid);
  InteractionList direct;
  SourceWeights<double> w;

  Fixture() {
    std::vector<std::pair<int, int>> pairs;
    for (int a : tree.leaves) {
      for (int b : tree.leaves) {
        // One direction only where (a + b) % 3 == 0, a < b
        if (a > b && (a + b) % 3 == 0) continue;
        pairs.emplace_back(a, b);
      }
    }
    direct = directList(std::move(pairs), tree);
    const RgbField x = testField(patches.size());
    setWeights(layout.sorted, x, w);
  }

  NodeRows rows() const { return {tree.patchBegin, tree.patchEnd}; }

  // The gather of a list over all leaves
  RgbField gather(const InteractionList& list) const {
    RgbField y = RgbField::Zero(patches.size(), 3);
    const std::vector<Ranges> compiled = compileList(list, rows());
    gatherList(layout.sorted, rows(), tree.leaves, layout.sorted, w, compiled, y);
    return y;
  }

  RgbField mirrored(const MirroredPairs& m, const InteractionList& remaining) const {
    RgbField y = gather(remaining);
    std::vector<double> buffer;
    applyMirrored(m, tree, layout.sorted, w, y, buffer);
    return y;
  }
};

Index pairsOf(const InteractionList& list, const BoxTree& tree) {
  Index n = 0;
  for (int t = 0; t < tree.nodes(); ++t) {
    for (int s : list.of(t)) n += tree.patchesIn(t) * tree.patchesIn(s);
  }
  return n;
}

TEST(MirroredP2p, EqualsTheGatherOfBothDirections) {
  // Double precision: the kernel's value is the same for (i, j) and (j, i)
  // to the bit (pointKernel negates d and swaps its two cosines), so the two
  // ways differ only in the order of the sums: measured 3.8e-16 of the
  // largest row; 1e-13 allows a few hundred roundings of 1.1e-16 in sums of
  // 1,500 terms, while one pair missed or counted twice moves a row by far
  // more (a pair's share of its row: about 1e-3 here).
  const Fixture f;
  InteractionList remaining;
  const MirroredPairs m = mirroredPairs(f.direct, f.tree, remaining, 0.0);
  ASSERT_GT(m.pairs.size(), 100u) << "the mirrored pass has pairs";
  ASSERT_GT(remaining.entries(), 0) << "the gather keeps the one-way entries and the leaves' own";
  EXPECT_EQ(pairsOf(remaining, f.tree) + m.patchPairs, pairsOf(f.direct, f.tree))
      << "every patch pair of the list once, in one pass or the other";
  // Below the least share, nothing is mirrored and the gather keeps all
  InteractionList all;
  const double share = static_cast<double>(m.patchPairs) / static_cast<double>(pairsOf(f.direct, f.tree));
  EXPECT_TRUE(mirroredPairs(f.direct, f.tree, all, share + 0.01).pairs.empty());
  EXPECT_EQ(all.source, f.direct.source);
  EXPECT_FALSE(mirroredPairs(f.direct, f.tree, all, share - 0.01).pairs.empty());
  const RgbField ref = f.gather(f.direct);
  const RgbField y = f.mirrored(m, remaining);
  const double rel = (y - ref).cwiseAbs().maxCoeff() / ref.cwiseAbs().maxCoeff();
  RecordProperty("max_rel", fmt::format("{:.3g}", rel));
  EXPECT_LT(rel, 1e-13);
}

TEST(MirroredP2p, ChunksAndThreadsChangeNoBit) {
  // Chunks of at most 200 column rows (the default holds 2^20): many chunks,
  // owners moved to the next chunk. A row's additions come in an order fixed
  // by the lists and the chunks, whatever the threads.
  const Fixture f;
  InteractionList remaining, remainingSmall;
  const MirroredPairs whole = mirroredPairs(f.direct, f.tree, remaining, 0.0);
  const MirroredPairs chunked = mirroredPairs(f.direct, f.tree, remainingSmall, 0.0, 200);
  ASSERT_EQ(whole.chunkPairs.size(), 2u) << "one chunk by default";
  ASSERT_GT(chunked.chunkPairs.size(), 10u) << "many chunks";
  EXPECT_EQ(chunked.patchPairs, whole.patchPairs);
  const int saved = omp_get_max_threads();
  omp_set_num_threads(1);
  const RgbField one = f.mirrored(chunked, remainingSmall);
  const RgbField oneWhole = f.mirrored(whole, remaining);
  omp_set_num_threads(2);
  const RgbField two = f.mirrored(chunked, remainingSmall);
  omp_set_num_threads(saved);
  EXPECT_EQ((one - two).cwiseAbs().maxCoeff(), 0.0) << "1 and 2 threads";
  // Chunks interleave a leaf's row sums (as owner) with its column sums (as
  // partner) in another order: rounding only, as in the test above
  // (measured 1.4e-16)
  const double rel = (one - oneWhole).cwiseAbs().maxCoeff() / oneWhole.cwiseAbs().maxCoeff();
  RecordProperty("max_rel_chunked", fmt::format("{:.3g}", rel));
  EXPECT_LT(rel, 1e-13) << "chunked and whole";
}

TEST(MirroredP2p, MlfmmMatchesItselfWithoutTheMirroredPass) {
  // Scene A at N = 3,000, default options but leaf 16: most of the P2P
  // pairs are leaf pairs in both directions. The two operators share the
  // tree and lists and differ only in the P2P's order of summation: in
  // double measured 1.2e-15 of the largest |y| (bound 1e-13, as above), in
  // float 1.1e-7 (bound 2e-6: float's 6e-8 roundoff over partial sums of up
  // to 1,024 terms, in another order).
  const Patches& p = testing::cachedScene("a.json", 3000).patches;
  const RgbField x = testField(p.size());
  for (const Precision precision : {Precision::Double, Precision::Float}) {
    SCOPED_TRACE(precision == Precision::Double ? "double" : "float");
    MlfmmOptions o;
    o.leafSize = 16;
    auto on = makeMlfmm(p, o, precision);
    o.mirroredP2p = false;
    auto off = makeMlfmm(p, o, precision);
    const auto lists = on->parameters()["lists"];
    const auto direct = on->parameters()["patch_pairs"]["direct"].get<double>();
    EXPECT_GT(lists["direct_mirrored_patch_pairs"].get<double>(), 0.5 * direct) << "mirrored pairs are most";
    EXPECT_EQ(off->parameters()["lists"]["direct_mirrored_leaf_pairs"].get<Index>(), 0);
    const RgbField a = applyOnce(*on, x);
    const RgbField b = applyOnce(*off, x);
    const double tol = precision == Precision::Double ? 1e-13 : 2e-6;
    const double rel = (a - b).cwiseAbs().maxCoeff() / b.cwiseAbs().maxCoeff();
    RecordProperty(precision == Precision::Double ? "max_rel_double" : "max_rel_float", fmt::format("{:.3g}", rel));
    EXPECT_LT(rel, tol);
  }
}

}  // namespace
}  // namespace radfmm
