// Visibility in the direct method (issue 12, parts 3, 5 and 7): a closed
// form with an occluder, reciprocity with V, V = 1 leaving the result bit
// for bit as without, and the audit's decisions on scenes A, B and C.

#include <gtest/gtest.h>

#include <cmath>

#include "kernel/polygon_form_factor.hpp"
#include "methods/direct.hpp"
#include "methods/near_field_correction.hpp"
#include "methods/visibility_correction.hpp"
#include "scene/generate.hpp"
#include "scene/scene_file.hpp"
#include "visibility/occlusion_audit.hpp"
#include "square_plates.hpp"

namespace radfmm {
namespace {

using testing::addSquare;
using testing::Triangles;

// Receiver plate [0, 1]^2 at z = 0 facing up (shape 0); emitter [-1.5,
// 2.5]^2 at z = 2 facing down (shape 1); with `blocker`, the square
// [0.25, 0.75]^2 at z = 1 (shape 2) between them.
Patches plates(int mReceiver, int mSource, int mBlocker, bool blocker) {
  std::vector<std::array<double, 9>> t;
  std::vector<int> shape;
  addSquare(t, shape, 0, mReceiver, 0.0, 1.0, 0.0, true);
  addSquare(t, shape, 1, mSource, -1.5, 4.0, 2.0, false);
  if (blocker) addSquare(t, shape, 2, mBlocker, 0.25, 0.5, 1.0, true);
  return testing::platePatches(t, shape, 1, {"receiver", "emitter", "blocker"});
}

// The exact factor from point x (normal +z) to the square [a, b]^2 at z = 2
// facing down (Lambert's contour integral, kernel/polygon_form_factor).
double toSquare(const double x[3], double a, double b) {
  const double n[3] = {0, 0, 1};
  const double t1[9] = {a, a, 2, a, b, 2, b, b, 2};
  const double t2[9] = {a, a, 2, b, b, 2, b, a, 2};
  return polygonFormFactor(x, n, t1) + polygonFormFactor(x, n, t2);
}

FormFactorOptions pointRule() {
  FormFactorOptions o;
  o.rule = FormFactorRule::Point;
  return o;
}

std::unique_ptr<GatherOperator> directWith(const Patches& p, VisibilityMode mode, int samples,
                                           VisibilityDecision& decision,
                                           const FormFactorOptions& rule = pointRule()) {
  VisibilityOptions v;
  v.mode = mode;
  v.samples = samples;
  v.shapeNames = {"receiver", "emitter", "blocker"};
  auto op = makeDirectOperator(p, Precision::Double);
  // As makeOperator composes it: the near field only under the polygon rule
  if (rule.rule == FormFactorRule::Polygon) op = withNearField(std::move(op), p, rule, Precision::Double);
  return withVisibility(std::move(op), "direct", p, rule, v, decision);
}

// Mean and max |y_i - F_vis(c_i)| over the receiver's patches, y = F V x
// with x = 1 on the emitter. F_vis(x) = F(x -> S) - F(x -> P(x)), P(x) the
// blocker's shadow on the emitter's plane seen from x: the square
// [0.5 - x, 1.5 - x] (per axis), inside the emitter for every x of the
// receiver, so the visible part of S is S minus that square: a closed form.
std::pair<double, double> shadowError(int mReceiver, int mSource, int samples) {
  const Patches p = plates(mReceiver, mSource, 4, true);
  VisibilityDecision d;
  auto op = directWith(p, VisibilityMode::Rays, samples, d);
  RgbField x = RgbField::Zero(p.size(), 3), y;
  for (Index i = 0; i < p.size(); ++i) x.row(i) = p.emission.row(i);
  op->apply(x, y);
  double sum = 0.0, worst = 0.0;
  const Index receivers = 2 * mReceiver * mReceiver;
  for (Index i = 0; i < receivers; ++i) {
    const double c[3] = {p.centre(i, 0), p.centre(i, 1), p.centre(i, 2)};
    const double shadowX = 0.5 - c[0], shadowY = 0.5 - c[1];
    // the shadow square's corners (per axis) and its exact factor
    const double n[3] = {0, 0, 1};
    const double s1[9] = {shadowX, shadowY, 2, shadowX, shadowY + 1, 2, shadowX + 1, shadowY + 1, 2};
    const double s2[9] = {shadowX, shadowY, 2, shadowX + 1, shadowY + 1, 2, shadowX + 1, shadowY, 2};
    const double exact = toSquare(c, -1.5, 2.5) - polygonFormFactor(c, n, s1) -
                         polygonFormFactor(c, n, s2);
    const double e = std::abs(y(i, 0) - exact);
    sum += e;
    worst = std::max(worst, e);
  }
  return {sum / static_cast<double>(receivers), worst};
}

// The emitter's light reaching the receiver around a blocker, against the
// closed form (F_vis about 0.5 here). The error is the point rule's over the
// emitter's cells and the shadow edge's (cells cut by the shadow's edge
// count as wholly hidden or visible with k = 1, in part with more), both
// shrinking with the emitter's cell size h. Measured on this machine (mean
// over the receiver's patches): k = 1, 24 x 24 cells 8.2e-3, 48 x 48
// 2.1e-3 (h^2: 3.9x lower); k = 16 at 48 x 48 3.6e-4. The bounds are these
// measurements with a 1.5x margin (they are deterministic: fixed geometry,
// fixed samples), and the finer mesh must cut the error at least in half.
TEST(VisibilityClosedForm, BlockerBetweenParallelPlatesMatchesTheShadowedFactor) {
  const auto [coarseMean, coarseMax] = shadowError(6, 24, 1);
  const auto [fineMean, fineMax] = shadowError(6, 48, 1);
  const auto [fineMean16, fineMax16] = shadowError(6, 48, 16);
  std::printf("shadowed factor error: 24x24 mean %.3e max %.3e, 48x48 mean %.3e max %.3e, "
              "48x48 k=16 mean %.3e max %.3e\n",
              coarseMean, coarseMax, fineMean, fineMax, fineMean16, fineMax16);
  EXPECT_LT(coarseMean, 1.5 * 8.2e-3);
  EXPECT_LT(fineMean, 1.5 * 2.1e-3);
  EXPECT_LT(fineMean16, 1.5 * 3.6e-4);
  EXPECT_LT(fineMean, 0.5 * coarseMean);
}

// With the blocker covering the receiver's whole view of a small emitter
// the exchange is 0: every segment is cut, so every F_ij V_ij is 0 exactly.
// The plates of AFullyBlockedPairOfPlatesExchangesNothing: receiver and
// emitter 4 x 4 quads (longest edges 0.35), `height` apart, behind a
// blocker far wider than both halfway between them.
Patches blockedPlates(double height) {
  std::vector<std::array<double, 9>> t;
  std::vector<int> shape;
  addSquare(t, shape, 0, 4, 0.0, 1.0, 0.0, true);       // receiver
  addSquare(t, shape, 1, 4, 0.0, 1.0, height, false);   // emitter, same size
  addSquare(t, shape, 2, 2, -1.0, 3.0, 0.5 * height, true);  // blocker far wider than both
  const Index n = static_cast<Index>(t.size());
  Triangles v(n, 9);
  for (Index i = 0; i < n; ++i) {
    for (int m = 0; m < 9; ++m) v(i, m) = t[static_cast<std::size_t>(i)][static_cast<std::size_t>(m)];
  }
  return makePatches(v, RgbField::Constant(n, 3, 0.5), RgbField::Zero(n, 3), shape,
                     {"receiver", "emitter", "blocker"});
}

// With the blocker covering the receiver's whole view of a small emitter
// the exchange is 0: every segment is cut, so every F_ij V_ij is 0 exactly,
// under every rule. The correction must remove the operator's own factor
// pair by pair (methods/near_rule): at height 2 (5.7 sizes) the default
// rule's moment band, which the correction replaced by the exact factor
// before (6.3e-7 was left); at 0.5 (1.4-3.5 sizes) the exact factor, the
// 6-point and 4-point rules, and issue 4's threshold of 4 sizes.
TEST(VisibilityClosedForm, AFullyBlockedPairOfPlatesExchangesNothing) {
  const std::vector<std::pair<std::string, FormFactorOptions>> rules = {
      {"point", pointRule()},
      {"default", parseFormFactorOptions("polygon", 0.0)},
      {"threshold 4", parseFormFactorOptions("polygon", 4.0)}};
  for (const double height : {2.0, 0.5}) {
    const Patches p = blockedPlates(height);
    const Index n = p.size();
    RgbField x = RgbField::Zero(n, 3);
    x.middleRows(32, 32).setOnes();
    for (const auto& [name, rule] : rules) {
      VisibilityDecision d;
      auto op = directWith(p, VisibilityMode::Rays, 4, d, rule);
      RgbField y;
      op->apply(x, y);
      // Rounding of F - F only (the correction subtracts the same rule's F in
      // double; under polygon the band and the exact correction sum it in
      // another order)
      EXPECT_LT(y.topRows(32).cwiseAbs().maxCoeff(), 1e-15) << name << ", height " << height;
      EXPECT_EQ(d.json["pairs_hidden"].get<long long>(), 32 * 32);
    }
    // The rules are what the cases test: without the blocker the polygon
    // rule's exchange differs from the point rule's
    RgbField yPoint, yPolygon;
    makeDirectOperator(p, Precision::Double)->apply(x, yPoint);
    withNearField(makeDirectOperator(p, Precision::Double), p, rules[1].second, Precision::Double)
        ->apply(x, yPolygon);
    EXPECT_GT((yPoint - yPolygon).topRows(32).cwiseAbs().maxCoeff(), 1e-6) << "height " << height;
  }
}

// A_i (F V)_ij = A_j (F V)_ji for every pair, columns read by unit applies.
// Tolerance 1e-13 relative to the largest entry: the point rule is
// reciprocal to rounding, V is symmetric exactly.
TEST(VisibilityClosedForm, ReciprocityHoldsWithV) {
  const Patches p = plates(3, 4, 2, true);
  VisibilityDecision d;
  auto op = directWith(p, VisibilityMode::Rays, 4, d);
  const Index n = p.size();
  Eigen::MatrixXd m(n, n);
  RgbField x = RgbField::Zero(n, 3), y;
  for (Index j = 0; j < n; ++j) {
    x.setZero();
    x(j, 0) = 1.0;
    op->apply(x, y);
    m.col(j) = y.col(0);
  }
  const Eigen::MatrixXd a = p.area.asDiagonal() * m;
  EXPECT_GT(d.json["pairs_partial"].get<long long>(), 0);
  EXPECT_LT((a - a.transpose()).cwiseAbs().maxCoeff(), 1e-13 * a.cwiseAbs().maxCoeff());
}

// Nothing between the plates: no pair is occluded, so rays leave the
// result bit for bit what it is without visibility.
TEST(VisibilityClosedForm, NothingInBetweenLeavesTheResultBitForBit) {
  const Patches p = plates(6, 12, 1, false);
  VisibilityDecision none, rays;
  auto a = directWith(p, VisibilityMode::None, 1, none);
  auto b = directWith(p, VisibilityMode::Rays, 4, rays);
  RgbField x = p.emission, ya, yb;
  x.topRows(72).setConstant(0.3);
  a->apply(x, ya);
  b->apply(x, yb);
  EXPECT_GT(rays.json["rays"].get<long long>(), 0);
  EXPECT_EQ(rays.json["pairs_hidden"].get<long long>() + rays.json["pairs_partial"].get<long long>(), 0);
  EXPECT_TRUE((ya.array() == yb.array()).all());
}

GeneratedScene sceneNamed(const std::string& name, Index n) {
  return generateScene(loadScene(std::string(RADFMM_SOURCE_DIR) + "/scenes/" + name + ".json"), n);
}

TEST(OcclusionAudit, ProvesSceneAFreeOfOcclusion) {
  const GeneratedScene a = sceneNamed("a", 2000);
  const OcclusionAudit audit = auditOcclusion(a.patches, a.shapeNames);
  EXPECT_FALSE(audit.anyNeedsRays()) << (audit.reasons.empty() ? "" : audit.reasons.front());
  EXPECT_EQ(audit.pairsProved, 15);
}

// Scene C's blocks cut segments between the floor and the ceiling.
TEST(OcclusionAudit, FindsSceneCsBlocks) {
  const GeneratedScene c = sceneNamed("c", 2000);
  const OcclusionAudit audit = auditOcclusion(c.patches, c.shapeNames);
  ASSERT_TRUE(audit.anyNeedsRays());
  const auto shape = [&](const std::string& name) {
    return static_cast<int>(std::find(c.shapeNames.begin(), c.shapeNames.end(), name) -
                            c.shapeNames.begin());
  };
  EXPECT_TRUE(audit.needs(shape("floor"), shape("ceiling")));
  EXPECT_TRUE(audit.needs(shape("tall block side 1"), shape("left (red)")));
  // Two faces of one convex block never face each other
  EXPECT_FALSE(audit.needs(shape("tall block top"), shape("tall block side 1")));
}

// Scene B is not free of occlusion as modelled: its light hangs 0.8 mm
// under a whole ceiling and hides the ceiling above it from the room, and
// its left wall is not planar (3.2 mm). The audit says so, and rays confirm
// that the light hides ceiling pairs (a fact of the scene file, reported
// with issue 12, not a wish of the test).
TEST(OcclusionAudit, FindsSceneBsLightUnderTheCeiling) {
  const GeneratedScene b = sceneNamed("b", 2000);
  const OcclusionAudit audit = auditOcclusion(b.patches, b.shapeNames);
  ASSERT_TRUE(audit.anyNeedsRays());
  const bool light = std::any_of(audit.reasons.begin(), audit.reasons.end(), [](const auto& r) {
    return r.rfind("'light' may cut", 0) == 0;
  });
  EXPECT_TRUE(light);
  const auto corr = makeVisibilityCorrection(b.patches, pointRule(), 1, &audit);
  const int floor = 0, ceiling = 1;
  EXPECT_GT(corr.occludedByShapes[static_cast<std::size_t>(floor * corr.shapes + ceiling)], 0);
}

TEST(VisibilityOptions, BadInputNamesTheOption) {
  try {
    parseVisibilityMode("ray");
    FAIL() << "no error";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("--visibility"), std::string::npos) << e.what();
  }
  const Patches p = plates(2, 2, 1, true);
  VisibilityDecision d;
  VisibilityOptions v;
  v.mode = VisibilityMode::Rays;
  v.shapeNames = {"receiver", "emitter", "blocker"};
  try {
    withVisibility(makeDirectOperator(p, Precision::Double), "mlfmm", p, pointRule(), v, d);
    FAIL() << "no error";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("--visibility rays"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace radfmm
