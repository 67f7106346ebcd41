// --visibility-grain block (issue 12): mlfmm's P2P blocks sampled per
// receiver and source leaf (methods/block_visibility_correction.hpp) in
// place of k rays per patch pair, checked against the per-pair rule it
// estimates (direct with the same k): exact where the proofs decide,
// closer as the draws grow, with far fewer rays.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "core/error.hpp"
#include "kernel/form_factor.hpp"
#include "visibility/far_field_classifier.hpp"
#include "visibility/occlusion_audit.hpp"
#include "visibility/pair_visibility.hpp"
#include "methods/direct.hpp"
#include "methods/mlfmm.hpp"
#include "methods/visibility_correction.hpp"
#include "scene_fields.hpp"
#include "small_tree_options.hpp"
#include "square_plates.hpp"

namespace radfmm {
namespace {

using testing::addSquare;
using testing::applyOnce;
using testing::platePatches;
using testing::pointRule;
using testing::smallTree;
using testing::testField;

std::unique_ptr<GatherOperator> with(std::unique_ptr<GatherOperator> op, const std::string& method,
                                     const Patches& p, VisibilityGrain grain, int samples,
                                     VisibilityDecision& d, const std::vector<std::string>& names) {
  VisibilityOptions v;
  v.mode = VisibilityMode::Rays;
  v.grain = grain;
  v.samples = samples;
  v.shapeNames = names;
  return withVisibility(std::move(op), method, p, pointRule(), v, d);
}

long long at(const nlohmann::json& j, const char* key) { return j.at(key).get<long long>(); }

// Receiver [0, 1]^2 at z = 0 facing up, emitter at z = 2 facing down, and
// optionally the wall [x0, x0 + side]^2 at z = 1.
Patches plates(bool wall, double x0, double side, std::vector<std::string>& names) {
  std::vector<std::array<double, 9>> t;
  std::vector<int> shape;
  addSquare(t, shape, 0, 8, 0.0, 1.0, 0.0, true);
  addSquare(t, shape, 1, 8, 0.0, 1.0, 2.0, false);
  names = {"receiver", "emitter"};
  if (wall) {
    addSquare(t, shape, 2, 8, x0, side, 1.0, true);
    names.push_back("wall");
  }
  return platePatches(t, shape, 1, names);
}

void expectEveryPatchPairInOneClass(const GatherOperator& op, Index n) {
  const auto params = op.parameters();
  const auto& pairs = params["patch_pairs"];
  EXPECT_EQ(pairs["zero"].get<Index>() + pairs["facing_far_field"].get<Index>() +
                pairs["mixed_dropped"].get<Index>() + pairs["mixed_far_field"].get<Index>() +
                pairs["direct"].get<Index>() + pairs["hidden"].get<Index>(),
            n * n);
}

// Nothing between the plates: every pair culled, no ray, no entry, the
// result mlfmm's without visibility bit for bit.
TEST(VisibilityBlocks, UnoccludedSceneIsUnchanged) {
  std::vector<std::string> names;
  const Patches p = plates(false, 0, 0, names);
  const RgbField x = testField(p.size());
  const RgbField plain = applyOnce(*makeMlfmm(p, smallTree(4), Precision::Double), x);
  VisibilityDecision d;
  auto vis = with(makeMlfmm(p, smallTree(4), Precision::Double), "mlfmm", p, VisibilityGrain::Block, 16, d, names);
  EXPECT_EQ(at(d.json, "rays"), 0);
  EXPECT_TRUE((applyOnce(*vis, x).array() == plain.array()).all());
}

// A wall wider than both plates: proved hidden with no ray, the receiver
// exactly dark, every patch pair still in one class.
TEST(VisibilityBlocks, AWallBetweenIsDarkAndEveryPairIsCounted) {
  std::vector<std::string> names;
  const Patches p = plates(true, -1.0, 3.0, names);
  const Index receivers = 2 * 8 * 8;
  RgbField x = RgbField::Zero(p.size(), 3);
  x.middleRows(receivers, receivers).setOnes();  // the emitter alone
  VisibilityDecision d;
  auto vis = with(makeMlfmm(p, smallTree(4), Precision::Double), "mlfmm", p, VisibilityGrain::Block, 16, d, names);
  EXPECT_EQ(applyOnce(*vis, x).topRows(receivers).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_GT(at(d.json.at("far_field"), "hidden_proved"), 0);
  expectEveryPatchPairInOneClass(*vis, p.size());
}

// Only mlfmm has leaf blocks to sample: direct and the box methods refuse
// the grain before any work, naming the option.
TEST(VisibilityBlocks, OtherMethodsRefuseTheBlockGrain) {
  for (const char* method : {"direct", "slfmm", "pre-fmm-s"}) {
    EXPECT_THROW(checkVisibilityGrain(VisibilityGrain::Block, method), InputError) << method;
    EXPECT_NO_THROW(checkVisibilityGrain(VisibilityGrain::Pair, method)) << method;
    try {
      checkVisibilityGrain(VisibilityGrain::Block, method);
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("--visibility-grain"), std::string::npos) << e.what();
    }
  }
  EXPECT_NO_THROW(checkVisibilityGrain(VisibilityGrain::Block, "mlfmm"));
  EXPECT_THROW(parseVisibilityGrain("blocks"), InputError);
}

// The sampler alone, on the plates with the wall [-1, 0.6]^2 half way: a
// receiver near (0, 0) has every segment to the emitter cut (they cross
// z = 1 at x, y <= 0.53), and its entries sum to exactly -F_ib (x = 1:
// every draw cut, each -F/k; F the point rule's sum over the emitter, to
// 1e-12 relative: the same terms in another order), and the screen calls
// the block hidden. One near (0.7, 0.7) is partly cut (a quarter of its
// flux): its estimate of the occluded flux sum_j (1 - V_ij) F_ij (the
// per-pair rule, k = 16) is within F/k of it, one draw's weight, the step
// the estimate moves in: a bound for this one fixed (hashed) case, not a
// guarantee (measured: 1.8% of the occluded flux, 4 of the 16 draws cut),
// and the screen calls it partly visible.
TEST(VisibilityBlocks, SampledRowsEstimateTheOccludedFlux) {
  std::vector<std::string> names;
  const Patches p = plates(true, -1.0, 1.6, names);
  const OcclusionScene scene(p);
  const OcclusionAudit audit = auditOcclusion(p, names);
  const PairVisibility visibility(p, scene, 16);
  const auto receiverAt = [&](double x, double y) {
    Index best = -1;
    double d = 1e300;
    for (Index i = 0; i < 2 * 8 * 8; ++i) {
      const double e = std::hypot(p.centre(i, 0) - x, p.centre(i, 1) - y);
      if (e < d) d = e, best = i;
    }
    return best;
  };
  // Groups: 0 and 1, one receiver each; 2, the emitter
  std::vector<Index> ids = {receiverAt(0.0, 0.0), receiverAt(0.7, 0.7)};
  std::vector<Index> begin = {0, 1, 2};
  for (Index j = 2 * 8 * 8; j < 4 * 8 * 8; ++j) ids.push_back(j);
  begin.push_back(static_cast<Index>(ids.size()));
  const FarFieldClassifier c(p, scene, audit, ids, begin, &visibility);
  FarClassCounts counts;
  for (int g : {0, 1}) {
    const Index i = c.group(g).front();
    double f = 0.0, occluded = 0.0;  // sum_j F_ij and sum_j (1 - V_ij) F_ij, the point rule
    for (Index j : c.group(2)) {
      const double ci[3] = {p.centre(i, 0), p.centre(i, 1), p.centre(i, 2)};
      const double ni[3] = {p.normal(i, 0), p.normal(i, 1), p.normal(i, 2)};
      const double cj[3] = {p.centre(j, 0), p.centre(j, 1), p.centre(j, 2)};
      const double nj[3] = {p.normal(j, 0), p.normal(j, 1), p.normal(j, 2)};
      const double fij = pointFormFactor(ci, ni, cj, nj, p.area(j));
      f += fij;
      occluded += (1.0 - visibility(i, j)) * fij;
    }
    std::vector<std::pair<Index, double>> row;
    c.sampledOcclusion(i, c.group(2), row, counts);
    double sum = 0.0;
    for (const auto& [j, v] : row) sum += v;
    std::printf("receiver %lld: %zu cut draws, estimate %.6e, per-pair %.6e, F %.6e\n",
                static_cast<long long>(i), row.size(), -sum, occluded, f);
    if (g == 0) {
      ASSERT_NEAR(occluded, f, 1e-12 * f) << "every segment cut";
      EXPECT_EQ(row.size(), 16u);
      EXPECT_NEAR(-sum, f, 1e-12 * f);
      EXPECT_EQ(c.screenBlock(g, 2, counts), FarClass::Hidden);
    } else {
      ASSERT_GT(occluded, 0.05 * f);
      ASSERT_LT(occluded, 0.95 * f);
      EXPECT_NEAR(-sum, occluded, f / 16);
      EXPECT_EQ(c.screenBlock(g, 2, counts), FarClass::Partial);
    }
  }
  EXPECT_GT(counts.rays, 0);
}

struct Compared {
  double maxAbs, meanAbs, meanSigned;
  long long rays;
};

// Block grain with k draws against direct with k segments per pair (what
// it estimates), one apply of a smooth field
Compared blockAgainstPairs(const GeneratedScene& s, int k) {
  const Patches& p = s.patches;
  const RgbField x = testField(p.size());
  VisibilityDecision dd, d;
  const RgbField yd = applyOnce(
      *with(makeDirectOperator(p, Precision::Double), "direct", p, VisibilityGrain::Pair, k, dd, s.shapeNames), x);
  auto vis = with(makeMlfmm(p, smallTree(16), Precision::Double), "mlfmm", p, VisibilityGrain::Block, k, d,
                  s.shapeNames);
  expectEveryPatchPairInOneClass(*vis, p.size());
  const RgbField e = applyOnce(*vis, x) - yd;
  return {e.cwiseAbs().maxCoeff(), e.cwiseAbs().mean(), e.mean(), at(d.json, "rays")};
}

// Scenes C and D at N = 1,500, leaves of 16: the block grain against the
// per-pair rule with the same k. Measured at this commit (printed): at
// k = 16 mean abs 4.6e-3 (C) and 4.0e-3 (D), max 0.084 and 0.109, with
// 13x and 12x fewer rays than the per-pair rule (16 receivers per leaf
// here, and most blocks get one draw: k is the brightest block's); k = 64
// cuts the mean error of k = 4 by 68% (C) and 58% (D): the sampling's
// share falls as 1/sqrt(k), the screens' misses do not (C's largest error
// at k = 64 is 0.15, a missed block). Bounds: those figures with room
// (1.5x for the errors; the rays' ratio 5 against 12: it moves with the
// tree), as a regression guard: the estimate is not exact, and what it
// costs at the default leaf size is in README, "Visibility".
TEST(VisibilityBlocks, EstimateThePerPairRuleWithFarFewerRays) {
  for (const char* file : {"c.json", "d.json"}) {
    SCOPED_TRACE(file);
    const GeneratedScene& s = testing::cachedScene(file, 1500);
    VisibilityDecision dp;
    with(makeMlfmm(s.patches, smallTree(16), Precision::Double), "mlfmm", s.patches, VisibilityGrain::Pair, 16, dp,
         s.shapeNames);
    const Compared c4 = blockAgainstPairs(s, 4), c16 = blockAgainstPairs(s, 16), c64 = blockAgainstPairs(s, 64);
    for (const auto& [k, c] : {std::pair{4, c4}, std::pair{16, c16}, std::pair{64, c64}}) {
      std::printf("%s N=%lld block k=%d: max abs %.3e, mean abs %.3e, mean signed %+.3e, %lld rays (%.1f per patch)\n",
                  file, static_cast<long long>(s.patches.size()), k, c.maxAbs, c.meanAbs, c.meanSigned, c.rays,
                  static_cast<double>(c.rays) / static_cast<double>(s.patches.size()));
    }
    const long long pairRays = at(dp.json, "rays");
    std::printf("%s pair k=16: %lld rays\n", file, pairRays);
    EXPECT_LT(5 * c16.rays, pairRays);
    EXPECT_LT(c16.meanAbs, 7e-3);
    EXPECT_LT(c16.maxAbs, 0.17);
    EXPECT_LT(c64.meanAbs, 0.6 * c4.meanAbs);
  }
}

}  // namespace
}  // namespace radfmm
