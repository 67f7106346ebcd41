// Visibility in the far field of the single-level box methods (issue 12,
// part 4): each far box pair classified once (culled, visible, hidden,
// partial), hidden pairs dropped, partial ones summed pair by pair with V,
// checked against the direct method with the same visibility.

#include <gtest/gtest.h>

#include <cstdio>
#include <tuple>

#include "core/error.hpp"
#include "methods/box_methods.hpp"
#include "methods/direct.hpp"
#include "methods/near_field_correction.hpp"
#include "methods/visibility_correction.hpp"
#include "visibility/far_field_classifier.hpp"
#include "visibility/occlusion_audit.hpp"
#include "scene_fields.hpp"
#include "square_plates.hpp"
#include "visibility/pair_visibility.hpp"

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

// Culling is a proof: a facing pair of patches it clears has V = 1 under
// the per-pair rule's own segments. Groups of one patch each on scenes C and
// D, every 25th receiver against every patch. On D a ceiling triangle
// reaching over the hanging lamp sees the lamp's side through the lamp
// (its sample points behind the side's plane: V = 0.75), which the
// audit's proof for the convex lamp (facing points only) left out: such
// pairs were culled, 1.5e-2 of error in slfmm with 10 boxes at N = 1,500.
TEST(FarFieldVisibility, CullingNeverContradictsThePerPairRays) {
  for (const char* file : {"c.json", "d.json"}) {
    const GeneratedScene& s = testing::cachedScene(file, 1500);
    const Patches& p = s.patches;
    const OcclusionScene scene(p);
    const OcclusionAudit audit = auditOcclusion(p, s.shapeNames);
    std::vector<Index> ids, begin{0};
    for (Index i = 0; i < p.size(); ++i) {
      ids.push_back(i);
      begin.push_back(i + 1);
    }
    const PairVisibility visibility(p, scene, 4);
    const FarFieldClassifier c(p, scene, audit, ids, begin, &visibility);
    // Pairs that can exchange light (each centre in front of the other's
    // plane, the point rule's test, beyond rounding: coplanar triangles'
    // normals differ by 1e-15, F = 0): the audit's cutters are for those
    const auto facing = [&](Index i, Index j) {
      const Vec3 d = p.centre.row(j) - p.centre.row(i);
      const double tol = 1e-9 * d.norm();
      return p.normal.row(i).dot(d) > tol && p.normal.row(j).dot(d) < -tol;
    };
    long long culled = 0, wrong = 0;
    for (Index i = 0; i < p.size(); i += 25) {
      for (Index j = 0; j < p.size(); ++j) {
        if (j == i || !facing(i, j) || !c.culled(static_cast<int>(i), static_cast<int>(j))) continue;
        ++culled;
        if (visibility(i, j) < 1.0) ++wrong;
      }
    }
    EXPECT_GT(culled, 0) << file;
    EXPECT_EQ(wrong, 0) << file << ": culled pairs the rays see occluded";
  }
}

// An m x m grid of triangle pairs on the parallelogram p0 + s e1 + t e2,
// s, t in [0, 1], facing e1 x e2, as shape `shape`.
void addQuad(std::vector<std::array<double, 9>>& out, std::vector<int>& shapes, int shape, int m,
             const Vec3& p0, const Vec3& e1, const Vec3& e2) {
  testing::addBilinear(out, shapes, shape, m, p0, p0 + e1, p0 + e1 + e2, p0 + e2);
}

// A box standing open-bottomed on a floor (top and four sides, each a
// convex quad) and a tall emitting wall beside it: the floor under the
// box is enclosed, and every segment from it to the wall leaves through
// the top or the side (the bundle straddles their edge, so no one shape
// covers it). provedHidden says so with no ray, and the per-pair rays
// agree (every V is 0); a group of floor patches reaching out from under
// the box is not proved.
TEST(FarFieldVisibility, AFloorUnderABoxIsProvedHidden) {
  std::vector<std::array<double, 9>> t;
  std::vector<int> shape;
  addQuad(t, shape, 0, 16, Vec3(0, 0, 0), Vec3(4, 0, 0), Vec3(0, 4, 0));             // floor, up
  addQuad(t, shape, 1, 4, Vec3(1.5, 1.5, 1), Vec3(1, 0, 0), Vec3(0, 1, 0));          // top, up
  addQuad(t, shape, 2, 4, Vec3(2.5, 1.5, 0), Vec3(0, 1, 0), Vec3(0, 0, 1));          // +x side
  addQuad(t, shape, 3, 4, Vec3(1.5, 1.5, 0), Vec3(0, 0, 1), Vec3(0, 1, 0));          // -x side
  addQuad(t, shape, 4, 4, Vec3(1.5, 2.5, 0), Vec3(0, 0, 1), Vec3(1, 0, 0));          // +y side
  addQuad(t, shape, 5, 4, Vec3(1.5, 1.5, 0), Vec3(1, 0, 0), Vec3(0, 0, 1));          // -y side
  addQuad(t, shape, 6, 8, Vec3(3.5, 0, 0), Vec3(0, 0, 3), Vec3(0, 4, 0));            // emitter, -x
  const std::vector<std::string> names = {"floor", "top", "side +x", "side -x", "side +y", "side -y", "emitter"};
  const Patches p = platePatches(t, shape, 6, names);
  const OcclusionScene scene(p);
  const OcclusionAudit audit = auditOcclusion(p, names);
  const PairVisibility visibility(p, scene, 4);
  // Groups: floor patches wholly within [x0, x1] x [1.75, 2.25]; the emitter
  const auto floorIn = [&](double x0, double x1) {
    std::vector<Index> g;
    for (Index i = 0; i < p.size(); ++i) {
      if (p.shape[static_cast<std::size_t>(i)] != 0) continue;
      bool in = true;
      for (int c = 0; c < 3; ++c) {
        in = in && p.vertices(i, 3 * c) >= x0 - 1e-12 && p.vertices(i, 3 * c) <= x1 + 1e-12 &&
             p.vertices(i, 3 * c + 1) >= 1.75 - 1e-12 && p.vertices(i, 3 * c + 1) <= 2.25 + 1e-12;
      }
      if (in) g.push_back(i);
    }
    return g;
  };
  std::vector<Index> emitter;
  for (Index i = 0; i < p.size(); ++i) {
    if (p.shape[static_cast<std::size_t>(i)] == 6) emitter.push_back(i);
  }
  for (const auto& [x0, x1, proved] : {std::tuple{1.75, 2.25, true}, std::tuple{2.25, 2.75, false}}) {
    const std::vector<Index> under = floorIn(x0, x1);
    ASSERT_GT(under.size(), 0u);
    std::vector<Index> ids = under;
    ids.insert(ids.end(), emitter.begin(), emitter.end());
    const std::vector<Index> begin = {0, static_cast<Index>(under.size()), static_cast<Index>(ids.size())};
    const FarFieldClassifier c(p, scene, audit, ids, begin, &visibility);
    EXPECT_EQ(c.provedHidden(0, 1), proved) << x0;
    EXPECT_EQ(c.provedHidden(1, 0), proved) << x0;
    if (!proved) continue;
    for (Index i : under) {
      for (Index j : emitter) ASSERT_EQ(visibility(i, j), 0.0) << i << " " << j;
    }
  }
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

// Every method models visibility now; a method name whose operator has
// no far-field seam (here direct's operator under slfmm's name) is
// refused under rays, naming the option, and so is an unknown name.
TEST(FarFieldVisibility, MethodsWithoutTheSeamRefuseRays) {
  for (const char* m : {"direct", "pre-fmm-s", "pre-fmm-r", "slfmm", "mlfmm"}) {
    EXPECT_TRUE(methodModelsVisibility(m)) << m;
  }
  EXPECT_FALSE(methodModelsVisibility("no-such-method"));
  const Patches p = platesWithWall(4, true, 0.25, 0.5);
  VisibilityDecision d;
  try {
    with(makeDirectOperator(p, Precision::Double), "slfmm", p, VisibilityMode::Rays, d);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("--visibility rays"), std::string::npos) << e.what();
  }
  try {
    checkVisibilityMethod(VisibilityMode::Rays, "no-such-method");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("--visibility rays"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace radfmm
