// Visibility in mlfmm's far field (issue 12, part 4): each far node pair
// classified once, hidden ones dropped, partial ones refined into their
// children's pairs and summed pair by pair with V at the leaves, checked
// against the direct method with the same visibility.

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>

#include "analysis/sampled_error.hpp"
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
                                     const Patches& p, VisibilityMode mode, VisibilityDecision& d,
                                     const std::vector<std::string>& names) {
  VisibilityOptions v;
  v.mode = mode;
  v.samples = 4;
  v.shapeNames = names;
  return withVisibility(std::move(op), method, p, pointRule(), v, d);
}

double maxAbs(const RgbField& a, const RgbField& b) { return (a - b).cwiseAbs().maxCoeff(); }

long long at(const nlohmann::json& j, const char* key) { return j.at(key).get<long long>(); }

const std::vector<std::string> kNames = {"receiver", "emitter", "wall"};

// Receiver [0, 1]^2 at z = 0 facing up, emitter [0, 1]^2 at z = 2 facing
// down; with a wall, the square [x0, x0 + side]^2 at z = 1 facing up.
Patches platesWithWall(int m, bool wall, double x0, double side) {
  std::vector<std::array<double, 9>> t;
  std::vector<int> shape;
  addSquare(t, shape, 0, m, 0.0, 1.0, 0.0, true);
  addSquare(t, shape, 1, m, 0.0, 1.0, 2.0, false);
  if (wall) addSquare(t, shape, 2, m, x0, side, 1.0, true);
  return platePatches(t, shape, 1, wall ? kNames : std::vector<std::string>{"receiver", "emitter"});
}

// Nothing between the plates: culling proves every far node pair visible
// with no ray, the lists come out as they went in, and the result is
// mlfmm's without visibility bit for bit. --visibility none returns the
// operator itself.
TEST(MlfmmVisibility, UnoccludedSceneAndNoneAreUnchanged) {
  const Patches p = platesWithWall(8, false, 0, 0);
  const RgbField x = testField(p.size());
  const RgbField plain = applyOnce(*makeMlfmm(p, smallTree(4), Precision::Double), x);
  VisibilityDecision d;
  auto vis = with(makeMlfmm(p, smallTree(4), Precision::Double), "mlfmm", p, VisibilityMode::Rays, d,
                  {"receiver", "emitter"});
  const auto& f = d.json.at("far_field");
  EXPECT_GT(at(f, "interactions"), 0);
  EXPECT_EQ(at(f, "culled"), at(f, "interactions"));
  EXPECT_EQ(at(d.json, "rays"), 0);  // the P2P pairs culled too
  EXPECT_TRUE((applyOnce(*vis, x).array() == plain.array()).all());
  VisibilityDecision none;
  auto inner = makeMlfmm(p, smallTree(4), Precision::Double);
  GatherOperator* raw = inner.get();
  auto same = with(std::move(inner), "mlfmm", p, VisibilityMode::None, none, {"receiver", "emitter"});
  EXPECT_EQ(same.get(), raw);
  EXPECT_TRUE((applyOnce(*same, x).array() == plain.array()).all());
}

// An m x m grid of triangle pairs on [x0, x1] x [y0, y1] at height z,
// facing up, as shape `shape`.
void addRect(std::vector<std::array<double, 9>>& out, std::vector<int>& shapes, int shape, int m,
             double x0, double x1, double y0, double y1, double z) {
  for (int a = 0; a < m; ++a) {
    for (int b = 0; b < m; ++b) {
      const double xa = x0 + (x1 - x0) * a / m, xb = x0 + (x1 - x0) * (a + 1) / m;
      const double ya = y0 + (y1 - y0) * b / m, yb = y0 + (y1 - y0) * (b + 1) / m;
      out.push_back({xa, ya, z, xb, ya, z, xb, yb, z});
      out.push_back({xa, ya, z, xb, yb, z, xa, yb, z});
      shapes.insert(shapes.end(), 2, shape);
    }
  }
}

// The receiver gets exactly nothing from the emitter under mlfmm with
// rays, as under direct with rays (to its rounding), where the wall
// without visibility lets it be lit. Far node pairs only (the plates are
// 2 apart, the leaves 1/4 wide); dropped, so a sum of zeros, not an
// expansion's near-cancellation.
void expectDark(const Patches& p, Index receivers, const std::vector<std::string>& names,
                VisibilityDecision& d) {
  RgbField x = RgbField::Zero(p.size(), 3);
  x.middleRows(receivers, receivers).setOnes();  // the emitter alone
  const RgbField lit = applyOnce(*makeMlfmm(p, smallTree(4), Precision::Double), x);
  ASSERT_GT(lit.topRows(receivers).minCoeff(), 0.05);  // without the wall's shadow: lit
  VisibilityDecision dd;
  auto direct = with(makeDirectOperator(p, Precision::Double), "direct", p, VisibilityMode::Rays, dd, names);
  EXPECT_LT(applyOnce(*direct, x).topRows(receivers).cwiseAbs().maxCoeff(), 1e-15);
  auto vis = with(makeMlfmm(p, smallTree(4), Precision::Double), "mlfmm", p, VisibilityMode::Rays, d, names);
  const auto& f = d.json.at("far_field");
  EXPECT_GT(at(f, "hidden"), 0);
  EXPECT_EQ(at(f, "culled") + at(f, "visible_by_rays") + at(f, "hidden") + at(f, "partial"),
            at(f, "interactions"));
  EXPECT_EQ(applyOnce(*vis, x).topRows(receivers).cwiseAbs().maxCoeff(), 0.0);
  const auto params = vis->parameters();
  const auto& pairs = params["patch_pairs"];
  EXPECT_EQ(pairs["zero"].get<Index>() + pairs["facing_far_field"].get<Index>() +
                pairs["mixed_dropped"].get<Index>() + pairs["mixed_far_field"].get<Index>() +
                pairs["direct"].get<Index>() + pairs["hidden"].get<Index>(),
            p.size() * p.size())
      << "every patch pair, i = j included, in one class";
  EXPECT_GT(pairs["hidden"].get<Index>(), 0);
}

// One wall wider than both plates between them: a convex planar shape
// that every segment between the two plates crosses inside, so the very
// first receiver-emitter node pairs are proved hidden, with no ray.
TEST(MlfmmVisibility, AWallBetweenEmitterAndReceiverIsProvedHidden) {
  const Patches p = platesWithWall(8, true, -1.0, 3.0);
  VisibilityDecision d;
  expectDark(p, 2 * 8 * 8, kNames, d);
  const auto& f = d.json.at("far_field");
  EXPECT_EQ(at(f, "hidden_proved"), at(f, "hidden"));
}

// The wall as two overlapping halves (two shapes, the second a little
// higher): no one shape covers the segments of the large node pairs, so
// they are partial and refined; lower down each half covers some pairs
// (proved), and the pairs whose segments pass the seam go down to leaf
// pairs whose every per-pair segment is traced and cut.
TEST(MlfmmVisibility, AWallOfTwoShapesIsRefinedIntoHiddenPairs) {
  std::vector<std::array<double, 9>> t;
  std::vector<int> shape;
  addSquare(t, shape, 0, 8, 0.0, 1.0, 0.0, true);
  addSquare(t, shape, 1, 8, 0.0, 1.0, 2.0, false);
  addRect(t, shape, 2, 6, -1.0, 0.55, -1.0, 2.0, 1.0);
  addRect(t, shape, 3, 6, 0.45, 2.0, -1.0, 2.0, 1.02);
  const std::vector<std::string> names = {"receiver", "emitter", "wall 1", "wall 2"};
  const Patches p = platePatches(t, shape, 1, names);
  VisibilityDecision d;
  expectDark(p, 2 * 8 * 8, names, d);
  const auto& f = d.json.at("far_field");
  EXPECT_GT(at(f, "partial"), 0);
  EXPECT_GT(at(f, "hidden_proved"), 0);
  EXPECT_GT(at(f, "hidden"), at(f, "hidden_proved"));  // some by their segments' rays
}

// Scenes C (the Cornell box's blocks) and D (a wall with a doorway) at
// small N: mlfmm with rays against direct with the same rays. Partial
// pairs are exact (P2P times the same V as direct's), hidden ones exactly
// zero (the per-pair rule's own segments all cut), visible ones proved so:
// what is left is the interpolation's error on the visible far field,
// which is at most what mlfmm has without visibility. Bound: the larger
// of 1.5 x the error without visibility and 1e-12 of the largest value
// (double rounding where the expansions carry nothing); measured at this
// commit and printed.
TEST(MlfmmVisibility, MatchesDirectWithRaysOnScenesCAndD) {
  for (const char* file : {"c.json", "d.json"}) {
    SCOPED_TRACE(file);
    const GeneratedScene& s = testing::cachedScene(file, 1500);
    const Patches& p = s.patches;
    const RgbField x = testField(p.size());
    VisibilityDecision dd;
    auto direct = with(makeDirectOperator(p, Precision::Double), "direct", p, VisibilityMode::Rays, dd,
                       s.shapeNames);
    const RgbField yd = applyOnce(*direct, x);
    const RgbField ydNone = applyOnce(*makeDirectOperator(p, Precision::Double), x);
    ASSERT_GT(maxAbs(yd, ydNone), 0.01);  // occlusion matters
    VisibilityDecision d;
    auto vis = with(makeMlfmm(p, smallTree(16), Precision::Double), "mlfmm", p, VisibilityMode::Rays, d,
                    s.shapeNames);
    const auto& f = d.json.at("far_field");
    EXPECT_GT(at(f, "partial"), 0);
    EXPECT_GT(at(f, "culled"), 0);
    const double errVis = maxAbs(applyOnce(*vis, x), yd);
    const double errNone = maxAbs(applyOnce(*makeMlfmm(p, smallTree(16), Precision::Double), x), ydNone);
    std::printf("%s N=%lld: far %lld node pairs: %lld culled, %lld hidden, %lld partial; %lld rays "
                "(%.1f per patch); max error with visibility %.3e, without %.3e (largest value %.3e)\n",
                file, static_cast<long long>(p.size()), at(f, "interactions"), at(f, "culled"),
                at(f, "hidden"), at(f, "partial"), at(d.json, "rays"),
                static_cast<double>(at(d.json, "rays")) / static_cast<double>(p.size()), errVis, errNone,
                yd.cwiseAbs().maxCoeff());
    EXPECT_LT(errVis, std::max(1.5 * errNone, 1e-12 * yd.cwiseAbs().maxCoeff()));
  }
}

// The sampled error's reference with visibility (--sample-error under
// rays): direct's rows plus correctionAtRows are direct with rays at those
// rows, so direct with rays against it errs by rounding alone (the same
// terms summed in another order, double: 1e-12 of the largest value),
// and without the correction by the occlusion itself.
TEST(MlfmmVisibility, SampledReferenceIsDirectWithTheSameRays) {
  const GeneratedScene& s = testing::cachedScene("d.json", 1500);
  const Patches& p = s.patches;
  const RgbField x = testField(p.size());
  VisibilityDecision d;
  auto direct = with(makeDirectOperator(p, Precision::Double), "direct", p, VisibilityMode::Rays, d, s.shapeNames);
  const ReferenceCorrection correction = [&](const std::vector<Index>& rows, const RgbField& v) {
    return correctionAtRows(p, pointRule(), 4, nullptr, rows, v);
  };
  const ErrorReport withRays = sampledApplyError(*direct, p, x, 200, pointRule(), correction);
  const ErrorReport withoutRays = sampledApplyError(*direct, p, x, 200, pointRule());
  std::printf("direct with rays on 200 sampled rows: max abs %.3e against the reference with rays, %.3e without\n",
              withRays.all.maxAbs, withoutRays.all.maxAbs);
  EXPECT_LT(withRays.all.maxAbs, 1e-12);
  EXPECT_GT(withoutRays.all.maxAbs, 1e-3);
}

}  // namespace
}  // namespace radfmm
