// Visibility in the far field of the single-level box methods (issue 12,
// part 4): each far box pair classified once (culled, visible, hidden,
// partial), hidden pairs dropped, partial ones summed pair by pair with V,
// checked against the direct method with the same visibility.

#include <gtest/gtest.h>

#include <cstdio>

#include "core/error.hpp"
#include "methods/box_methods.hpp"
#include "methods/direct.hpp"
#include "methods/near_field_correction.hpp"
#include "methods/visibility_correction.hpp"
#include "visibility/far_field_classifier.hpp"
#include "visibility/occlusion_audit.hpp"
#include "square_plates.hpp"

namespace radfmm {
namespace {

using testing::addSquare;
using testing::platePatches;

const std::vector<std::string> kNames = {"receiver", "emitter", "wall"};

FormFactorOptions pointRule() {
  FormFactorOptions o;
  o.rule = FormFactorRule::Point;
  return o;
}

std::unique_ptr<GatherOperator> boxMethod(BoxMethod m, const Patches& p, int boxes) {
  BoxMethodOptions o;
  o.boxes = boxes;
  return makeBoxMethod(m, p, o, Precision::Double);
}

std::unique_ptr<GatherOperator> with(std::unique_ptr<GatherOperator> op, const std::string& method,
                                     const Patches& p, VisibilityMode mode, VisibilityDecision& d,
                                     const FormFactorOptions& rule = pointRule()) {
  VisibilityOptions v;
  v.mode = mode;
  v.samples = 4;
  v.shapeNames = kNames;
  // As makeOperator composes it: the near field only under the polygon rule
  if (rule.rule == FormFactorRule::Polygon) op = withNearField(std::move(op), p, rule, Precision::Double);
  return withVisibility(std::move(op), method, p, rule, v, d);
}

RgbField applied(GatherOperator& op, const RgbField& x) {
  RgbField y;
  op.apply(x, y);
  return y;
}

// A source field with every patch lit a little and the emitter fully, so
// that every box pair carries something.
RgbField field(const Patches& p) {
  RgbField x = RgbField::Constant(p.size(), 3, 0.25);
  for (Index i = 0; i < p.size(); ++i) {
    if (p.emission(i, 0) > 0.0) x.row(i).setOnes();
  }
  return x;
}

const nlohmann::json& far(const VisibilityDecision& d) { return d.json.at("far_field"); }

long long classSum(const nlohmann::json& f) {
  return f["culled"].get<long long>() + f["visible_by_rays"].get<long long>() +
         f["hidden"].get<long long>() + f["partial"].get<long long>();
}

// Receiver [0, 1]^2 at z = 0 facing up, emitter [0, 1]^2 at z = height
// facing down; with a wall, the square [x0, x0 + side]^2 at z = height / 2
// facing up.
Patches platesWithWall(int m, bool wall, double x0, double side, double height = 2.0) {
  std::vector<std::array<double, 9>> t;
  std::vector<int> shape;
  addSquare(t, shape, 0, m, 0.0, 1.0, 0.0, true);
  addSquare(t, shape, 1, m, 0.0, 1.0, height, false);
  if (wall) addSquare(t, shape, 2, m, x0, side, 0.5 * height, true);
  return platePatches(t, shape, 1, wall ? kNames : std::vector<std::string>{"receiver", "emitter"});
}

// Two facing plates and nothing between: the audit clears the pair, so
// culling proves every far pair visible with no ray, no list changes, and
// the result is the method's without visibility, bit for bit.
TEST(FarFieldVisibility, UnoccludedSceneIsAllVisibleWithNoRay) {
  const Patches p = platesWithWall(8, false, 0, 0);
  for (BoxMethod m : {BoxMethod::PreFmmS, BoxMethod::PreFmmR, BoxMethod::Slfmm}) {
    VisibilityDecision d;
    auto plain = boxMethod(m, p, 4);
    auto vis = with(boxMethod(m, p, 4), boxMethodName(m), p, VisibilityMode::Rays, d);
    const auto& f = far(d);
    EXPECT_GT(f["interactions"].get<long long>(), 0) << boxMethodName(m);
    EXPECT_EQ(f["culled"].get<long long>(), f["interactions"].get<long long>());
    EXPECT_EQ(f["rays"].get<long long>(), 0);
    EXPECT_EQ(d.json["rays"].get<long long>(), 0);  // near field culled too
    const RgbField x = field(p);
    EXPECT_TRUE((applied(*plain, x).array() == applied(*vis, x).array()).all()) << boxMethodName(m);
  }
}

// A wall wider than both plates between them hides every receiver box
// from every emitter box (all their segments are cut): those pairs are
// hidden, none partial, and the receiver gets exactly nothing from the
// emitter, as direct with visibility says. The wall faces the emitter
// and receives its light through the far field: there the fast method
// differs from direct by its expansions only, as without visibility.
TEST(FarFieldVisibility, AWallHidingOneBoxFromAnotherDropsThePair) {
  const Patches p = platesWithWall(8, true, -1.0, 3.0);
  const Index receivers = 2 * 8 * 8;
  RgbField x = RgbField::Zero(p.size(), 3);
  x.middleRows(receivers, receivers).setOnes();  // the emitter alone
  VisibilityDecision dd;
  auto direct = with(makeDirectOperator(p, Precision::Double), "direct", p, VisibilityMode::Rays, dd);
  const RgbField yd = applied(*direct, x);
  const RgbField ydNone = applied(*makeDirectOperator(p, Precision::Double), x);
  ASSERT_GT(ydNone.topRows(receivers).minCoeff(), 0.05);  // without the wall's shadow: lit
  for (BoxMethod m : {BoxMethod::PreFmmS, BoxMethod::PreFmmR, BoxMethod::Slfmm}) {
    VisibilityDecision d;
    auto vis = with(boxMethod(m, p, 6), boxMethodName(m), p, VisibilityMode::Rays, d);
    const auto& f = far(d);
    EXPECT_GE(f["hidden"].get<long long>(), 4) << boxMethodName(m);  // 2 x 2 receiver boxes at least
    EXPECT_EQ(f["partial"].get<long long>(), 0);
    EXPECT_EQ(classSum(f), f["interactions"].get<long long>());
    const RgbField y = applied(*vis, x);
    // Dropped: a sum of zeros, not an expansion's near-cancellation
    EXPECT_EQ(y.topRows(receivers).cwiseAbs().maxCoeff(), 0.0) << boxMethodName(m);
    // The wall: expansions of visible pairs, against the same method without visibility
    const RgbField yNone = applied(*boxMethod(m, p, 6), x);
    const double errVis = (y - yd).bottomRows(p.size() - 2 * receivers).cwiseAbs().maxCoeff();
    const double errNone = (yNone - ydNone).bottomRows(p.size() - 2 * receivers).cwiseAbs().maxCoeff();
    std::printf("%s: wall error with visibility %.3e, without %.3e\n", boxMethodName(m), errVis,
                errNone);
    // The wall's far field is the same expansions either way (the wall
    // sees the emitter unoccluded): equal up to rounding
    EXPECT_LE(errVis, errNone * (1 + 1e-9) + 1e-15) << boxMethodName(m);
  }
}

// The same wall under the polygon rule (the default), the plates 0.8
// apart: the emitter's patches are 4.5-7 sizes from the receiver's, inside
// the default band (7.4 sizes), so a receiver's exchange with the nearer
// half of the emitter runs through band terms, which the near field adds
// whatever the box lists hold. Such pairs are summed pair by pair (here
// all in the box methods' near field: no far pair is hidden or partial),
// and the correction removes the band rule's own factor (methods/near_rule;
// before it, 2.0e-5 was left): what reaches a receiver is rounding only. Bound
// 1e-13 against factors of about 0.1: double throughout, the band and the
// correction summing the same terms in different orders.
TEST(FarFieldVisibility, AWallHidesTheEmitterUnderThePolygonRuleToo) {
  const Patches p = platesWithWall(8, true, -1.0, 3.0, 0.8);
  const Index receivers = 2 * 8 * 8;
  RgbField x = RgbField::Zero(p.size(), 3);
  x.middleRows(receivers, receivers).setOnes();  // the emitter alone
  const FormFactorOptions polygon = parseFormFactorOptions("polygon", 0.0);
  const RgbField lit = applied(
      *withNearField(makeDirectOperator(p, Precision::Double), p, polygon, Precision::Double), x);
  ASSERT_GT(lit.topRows(receivers).minCoeff(), 0.05);  // without the wall's shadow: lit
  VisibilityDecision dd;
  auto direct = with(makeDirectOperator(p, Precision::Double), "direct", p, VisibilityMode::Rays,
                     dd, polygon);
  EXPECT_LT(applied(*direct, x).topRows(receivers).cwiseAbs().maxCoeff(), 1e-13);
  for (BoxMethod m : {BoxMethod::PreFmmS, BoxMethod::PreFmmR, BoxMethod::Slfmm}) {
    VisibilityDecision d;
    auto vis = with(boxMethod(m, p, 6), boxMethodName(m), p, VisibilityMode::Rays, d, polygon);
    const auto& f = far(d);
    EXPECT_EQ(classSum(f), f["interactions"].get<long long>());
    const RgbField y = applied(*vis, x);
    std::printf("%s polygon: hidden %lld, partial %lld of %lld; largest receiver value %.3e\n",
                boxMethodName(m), f["hidden"].get<long long>(), f["partial"].get<long long>(),
                f["interactions"].get<long long>(), y.topRows(receivers).cwiseAbs().maxCoeff());
    EXPECT_LT(y.topRows(receivers).cwiseAbs().maxCoeff(), 1e-13) << boxMethodName(m);
  }
}

// A small wall: receiver boxes under its middle are hidden from emitter
// boxes over it, others partial or culled. The fast method with
// visibility against direct with visibility has errors of the order of
// the same method's without visibility (its expansions), since the partial
// pairs are exact (P2P times the same V as direct's) and the hidden ones
// exactly zero; only a pair the rays call hidden while some of its
// segments are free adds error. Bound: 3x the error without visibility
// (here both are rounding, 1.1e-16: the boxes hold fewer patches than
// proxies, so the expansions are exact; printed).
TEST(FarFieldVisibility, PartialPairsAreRefinedAndMatchDirect) {
  const Patches p = platesWithWall(12, true, 0.25, 0.5);
  const RgbField x = field(p);
  VisibilityDecision dd;
  auto direct = with(makeDirectOperator(p, Precision::Double), "direct", p, VisibilityMode::Rays, dd);
  const RgbField yd = applied(*direct, x);
  const RgbField ydNone = applied(*makeDirectOperator(p, Precision::Double), x);
  ASSERT_GT((yd - ydNone).cwiseAbs().maxCoeff(), 0.01);  // the wall casts a real shadow
  for (BoxMethod m : {BoxMethod::PreFmmS, BoxMethod::PreFmmR, BoxMethod::Slfmm}) {
    VisibilityDecision d;
    auto vis = with(boxMethod(m, p, 8), boxMethodName(m), p, VisibilityMode::Rays, d);
    const auto& f = far(d);
    EXPECT_GT(f["partial"].get<long long>(), 0) << boxMethodName(m);
    EXPECT_EQ(classSum(f), f["interactions"].get<long long>());
    const double errVis = (applied(*vis, x) - yd).cwiseAbs().maxCoeff();
    const double errNone = (applied(*boxMethod(m, p, 8), x) - ydNone).cwiseAbs().maxCoeff();
    std::printf("%s: hidden %lld, partial %lld, visible %lld of %lld; max error with visibility "
                "%.3e, without %.3e\n",
                boxMethodName(m), f["hidden"].get<long long>(), f["partial"].get<long long>(),
                f["culled"].get<long long>() + f["visible_by_rays"].get<long long>(),
                f["interactions"].get<long long>(), errVis, errNone);
    EXPECT_LT(errVis, 3.0 * errNone) << boxMethodName(m);
  }
}

// The audit lists every shape that may cut a pair: the wall, for the
// receiver and the emitter; nothing for the wall and either plate.
TEST(FarFieldVisibility, AuditListsTheCuttersOfEachShapePair) {
  const Patches p = platesWithWall(4, true, 0.25, 0.5);
  const OcclusionAudit a = auditOcclusion(p, kNames);
  const std::vector<int> wall = {2};
  EXPECT_EQ(a.cuttersOf(0, 1), wall);
  EXPECT_EQ(a.cuttersOf(1, 0), wall);
  EXPECT_TRUE(a.cuttersOf(0, 2).empty());
  EXPECT_TRUE(a.cuttersOf(1, 2).empty());
}

// The stored V values beyond the budget: the setup stops, naming the option.
TEST(FarFieldVisibility, MemoryGuardNamesTheOption) {
  const Patches p = platesWithWall(6, true, 0.25, 0.5);
  try {
    makeVisibilityCorrection(p, pointRule(), 4, nullptr, nullptr, 100.0);  // 100 bytes
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("--visibility-memory"), std::string::npos) << e.what();
  }
  // A budget that holds them: no error (the same pairs, 1 GiB)
  EXPECT_GT(makeVisibilityCorrection(p, pointRule(), 4, nullptr, nullptr, 1 << 30).c.nonZeros(), 0);
}

// mlfmm has no far-field seam yet: rays are refused, naming the option.
TEST(FarFieldVisibility, MethodsWithoutTheSeamRefuseRays) {
  EXPECT_TRUE(methodModelsVisibility("slfmm"));
  EXPECT_FALSE(methodModelsVisibility("mlfmm"));
  try {
    checkVisibilityMethod(VisibilityMode::Rays, "mlfmm");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("--visibility rays"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace radfmm
