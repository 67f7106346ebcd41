// Zero chunks (methods/zero_chunks.hpp): every pair of a dropped chunk is
// exactly zero, in float and in double; the chunks whose every pair is
// zero (but for pairs within the margin) are dropped; and mlfmm with and
// without the pruning differs by the order of its sums only.

#include <fmt/core.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "kernel/form_factor.hpp"
#include "kernel/p2p.hpp"
#include "kernel/point_cloud.hpp"
#include "methods/mlfmm.hpp"
#include "methods/zero_chunks.hpp"
#include "scene_fields.hpp"
#include "small_tree_options.hpp"

namespace radfmm {
namespace {

using testing::applyOnce;
using testing::cachedScene;
using testing::testField;

// Scene A in patch id order (each sphere's patches contiguous), cut into
// nodes of 64 rows, each node's list every other node: the terminators
// between the spheres make zero chunks, and sources of the node's own
// sphere (which cannot face it) too.
template <typename Real>
void checkDroppedPairsAreZero() {
  const Patches& p = cachedScene("a.json", 3000).patches;
  const KernelFrame frame = kernelFrame(p);
  const PointCloud<Real> c = makePointCloud<Real>(p, frame);
  const PointCloud<double> d = makePointCloud<double>(p, frame);
  const Index n = c.size(), rows = 64;
  NodeRows nodes;
  std::vector<Ranges> compiled;
  std::vector<int> targets;
  for (Index r0 = 0; r0 < n; r0 += rows) {
    const Index r1 = std::min(n, r0 + rows);
    nodes.begin.push_back(r0);
    nodes.end.push_back(r1);
    Ranges list;
    if (r0 > 0) list.emplace_back(0, r0);
    if (r1 < n) list.emplace_back(r1, n);
    compiled.push_back(list);
    targets.push_back(static_cast<int>(targets.size()));
  }
  const std::vector<Ranges> before = compiled;
  const ZeroChunkCounts counts = dropZeroChunks(c, nodes, targets, compiled);

  Index dropped = 0, allZeroChunkPairs = 0;
  for (size_t k = 0; k < compiled.size(); ++k) {
    const Index r0 = nodes.begin[k], r1 = nodes.end[k];
    std::vector<char> kept(static_cast<size_t>(n), 0);
    for (size_t q = 0; q < compiled[k].size(); ++q) {
      const auto [first, last] = compiled[k][q];
      ASSERT_LT(first, last);
      if (q > 0) {
        ASSERT_LT(compiled[k][q - 1].second, first) << "ranges sorted, adjacent ones merged";
      }
      for (Index j = first; j < last; ++j) kept[static_cast<size_t>(j)] = 1;
    }
    for (const auto& [first, last] : before[k]) {
      for (Index j0 = first; j0 < last; j0 += kZeroChunk) {
        const Index j1 = std::min(last, j0 + kZeroChunk);
        bool allZero = true;  // every pair of the chunk zero in double
        for (Index j = j0; j < j1; ++j) {
          const auto s = static_cast<size_t>(j);
          for (Index r = r0; r < r1; ++r) {
            const auto t = static_cast<size_t>(r);
            const Real g = pointKernel(c.x[s] - c.x[t], c.y[s] - c.y[t], c.z[s] - c.z[t], c.nx[t],
                                       c.ny[t], c.nz[t], c.nx[s], c.ny[s], c.nz[s]);
            const double gd = pointKernel(d.x[s] - d.x[t], d.y[s] - d.y[t], d.z[s] - d.z[t],
                                          d.nx[t], d.ny[t], d.nz[t], d.nx[s], d.ny[s], d.nz[s]);
            allZero = allZero && gd == 0.0;
            if (!kept[s]) {
              ASSERT_EQ(g, Real(0)) << "row " << r << ", dropped source " << j;
              ASSERT_EQ(gd, 0.0) << "row " << r << ", dropped source " << j;
            }
          }
          if (!kept[s]) dropped += r1 - r0;
        }
        if (allZero) allZeroChunkPairs += (r1 - r0) * (j1 - j0);
      }
    }
  }
  EXPECT_EQ(dropped, counts.pairs);
  // Through the vectorised four-row gather too, with and without the
  // moment term (whose zeros are the point kernel's): every group of four
  // rows of a node sums exactly 0 over each dropped run of sources
  PointCloud<Real> withMoments = c;
  setSecondMoments(withMoments, p, frame);
  SourceWeights<Real> w;
  w.r.assign(static_cast<size_t>(n), Real(1)), w.g = w.r, w.b = w.r;
  Index groups = 0;
  for (size_t k = 0; k < compiled.size(); ++k) {
    const Index r0 = nodes.begin[k], r1 = nodes.end[k];
    std::vector<char> kept(static_cast<size_t>(n), 0);
    for (const auto& [first, last] : compiled[k])
      std::fill(kept.begin() + first, kept.begin() + last, 1);
    for (const auto& [first, last] : before[k]) {
      for (Index j0 = first; j0 < last;) {
        if (kept[static_cast<size_t>(j0)]) {
          ++j0;
          continue;
        }
        Index j1 = j0;
        while (j1 < last && !kept[static_cast<size_t>(j1)]) ++j1;
        for (Index r = r0; r + kGatherRows <= r1; r += kGatherRows) {
          const Index rows[kGatherRows] = {r, r + 1, r + 2, r + 3};
          for (const PointCloud<Real>* s :
               {&c, static_cast<const PointCloud<Real>*>(&withMoments)}) {
            Real out[kGatherRows][3];
            p2pGather4(c, rows, *s, w, j0, j1, out);
            for (int q = 0; q < kGatherRows; ++q) {
              for (int ch = 0; ch < 3; ++ch)
                ASSERT_EQ(out[q][ch], Real(0)) << "rows from " << r << ", run " << j0;
            }
            ++groups;
          }
        }
        j0 = j1;
      }
    }
  }
  EXPECT_GT(groups, 0);
  EXPECT_GT(counts.chunks, 0);
  // What the margin keeps of the chunks that are zero in double: chunks
  // with a pair within 1e-5 |d|_1 of a horizon. Measured 0.99889 in float
  // and in double (5,530,048 of 5,536,192 pairs: 6 chunks kept); 0.995
  // leaves room for a few more such chunks in another build, and fails if
  // the pruning drops much less.
  const double share = static_cast<double>(counts.pairs) / static_cast<double>(allZeroChunkPairs);
  ::testing::Test::RecordProperty("dropped_share_of_all_zero_chunks", fmt::format("{:.6g}", share));
  EXPECT_GE(share, 0.995) << counts.pairs << " of " << allZeroChunkPairs;
  EXPECT_LE(counts.pairs, allZeroChunkPairs);
}

TEST(ZeroChunks, DroppedPairsAreExactlyZeroInFloat) { checkDroppedPairsAreZero<float>(); }
TEST(ZeroChunks, DroppedPairsAreExactlyZeroInDouble) { checkDroppedPairsAreZero<double>(); }

TEST(ZeroChunks, MlfmmWithAndWithoutDiffersByTheOrderOfItsSums) {
  // Scene A at 3000, leaves of 64 (so that chunks of 16 lie below the
  // leaves), smallTree's options, with the point rule and with every pair
  // taking the moment rule (the moment term has the point kernel's zeros).
  // Only the sums' order changes: 1e-12 relative in double (far above
  // double's rounding over a few thousand terms; measured 3.7e-16); in
  // float, measured 2.3e-7 relative (1.8e-7 with moments), bound 2e-6 (float's partial sums over
  // blocks of up to 1024 sources move at its rounding).
  const Patches& p = cachedScene("a.json", 3000).patches;
  const RgbField x = testField(p.size());
  for (const bool moments : {false, true}) {
    for (const Precision precision : {Precision::Double, Precision::Float}) {
      SCOPED_TRACE(std::string(precision == Precision::Double ? "double" : "float") +
                   (moments ? ", moments" : ""));
      MlfmmOptions o = testing::smallTree(64);
      o.sourceMoments = moments;
      auto with = makeMlfmm(p, o, precision);
      o.zeroChunks = false;
      auto without = makeMlfmm(p, o, precision);
      const auto pw = with->parameters(), p0 = without->parameters();
      EXPECT_GT(pw["zero_chunks"]["patch_pairs"].get<Index>(), 0);
      EXPECT_EQ(p0["zero_chunks"]["patch_pairs"].get<Index>(), 0);
      EXPECT_LT(pw["patch_pairs"]["direct_zero_chunks"].get<Index>(),
                pw["patch_pairs"]["direct"].get<Index>());
      const RgbField y = applyOnce(*with, x), y0 = applyOnce(*without, x);
      const double rel = (y - y0).cwiseAbs().maxCoeff() / y0.cwiseAbs().maxCoeff();
      RecordProperty(std::string(precision == Precision::Double ? "rel_double" : "rel_float") +
                         (moments ? "_moments" : ""),
                     fmt::format("{:.3g}", rel));
      EXPECT_LT(rel, precision == Precision::Double ? 1e-12 : 2e-6);
    }
  }
}

}  // namespace
}  // namespace radfmm
