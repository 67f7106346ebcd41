// The cost model that picks K (methods/box_count_rule.hpp): its count on
// grids where it can be done by hand, its choice on a uniform cloud against
// the closed-form optimum, and the direct sum where it predicts that every
// K > 1 loses.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <random>

#include "cli_fixture.hpp"
#include "core/timer.hpp"
#include "methods/box_count_rule.hpp"
#include "methods/box_methods.hpp"
#include "methods/direct.hpp"
#include "scene/generate.hpp"
#include "scene/scene_file.hpp"

namespace radfmm {
namespace {

Vec3Field uniformCube(Index n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Vec3Field c(n, 3);
  for (Index i = 0; i < n; ++i) c.row(i) << u(rng), u(rng), u(rng);
  return c;
}

TEST(BoxCountRule, OneBoxCostsTheDirectSum) {
  // K = 1: every pair near, no far field: exactly N^2 kernel evaluations.
  const Vec3Field c = uniformCube(500, 1);
  for (BoxMethod m : {BoxMethod::PreFmmS, BoxMethod::PreFmmR, BoxMethod::Slfmm}) {
    EXPECT_DOUBLE_EQ(applyCost(m, makeBoxGrid(c, 1), SurfaceOptions{}), 500.0 * 500.0)
        << boxMethodName(m);
  }
}

TEST(BoxCountRule, PreFmmSCountOnATwoByTwoGrid) {
  // K = 2 and 8 patches, one per box: every box is near every other, so the
  // count is the near field alone, 8 x 8 (P = 80 proxies change nothing).
  Vec3Field c(8, 3);
  for (int i = 0; i < 8; ++i) c.row(i) << 0.25 + 0.5 * (i & 1), 0.25 + 0.5 * ((i >> 1) & 1), 0.25 + 0.5 * (i >> 2);
  EXPECT_DOUBLE_EQ(applyCost(BoxMethod::PreFmmS, makeBoxGrid(c, 2), SurfaceOptions{}), 64.0);
  // K = 4 on 64 patches, one per box, P = 1: box b has |near(b)| near
  // patches and 64 - |near(b)| far boxes of one proxy each, 64 per box.
  Vec3Field d(64, 3);
  for (int i = 0; i < 64; ++i) d.row(i) << 0.125 + 0.25 * (i % 4), 0.125 + 0.25 * ((i / 4) % 4), 0.125 + 0.25 * (i / 16);
  SurfaceOptions one;
  one.proxies = 1;
  one.checks = 4;
  EXPECT_DOUBLE_EQ(applyCost(BoxMethod::PreFmmS, makeBoxGrid(d, 4), one), 64.0 * 64.0);
}

TEST(BoxCountRule, ChoosesNearTheClosedFormOptimumOnAUniformCloud) {
  // Uniform density, ignoring the faces: pre-FMM S costs about
  // 27 N^2 / K^3 (near) + N P K^3 (far), least at K^6 = 27 N / P; for
  // N = 64,000 and P = 80 that is K = 5.3. Boxes on the faces have fewer
  // neighbours, which favours a smaller K: 4 to 6 is the model doing its count.
  const Vec3Field c = uniformCube(64000, 2);
  const BoxCountChoice choice = chooseBoxCount(BoxMethod::PreFmmS, c, SurfaceOptions{});
  EXPECT_GE(choice.k, 4);
  EXPECT_LE(choice.k, 6);
  // It is the least of the counts it compares
  for (int k = 1; k <= 12; ++k) {
    EXPECT_LE(choice.cost, applyCost(BoxMethod::PreFmmS, makeBoxGrid(c, k), SurfaceOptions{}))
        << "K = " << k;
  }
}

TEST(BoxCountRule, WhereEveryKLosesTheMethodIsTheDirectSumAndSaysSo) {
  // 150 patches, fewer than 2 P: any K > 1 adds proxies to the near field's
  // cost, so the model picks K = 1, and the method runs the direct sum.
  const Patches p =
      generateScene(loadScene(std::string(RADFMM_SOURCE_DIR) + "/scenes/b.json"), 150).patches;
  RgbField x = RgbField::Constant(p.size(), 3, 1.0), y, reference;
  makeDirectOperator(p, Precision::Double)->apply(x, reference);
  for (BoxMethod m : {BoxMethod::PreFmmS, BoxMethod::PreFmmR, BoxMethod::Slfmm}) {
    auto op = makeBoxMethod(m, p, BoxMethodOptions{}, Precision::Double);
    const auto params = op->parameters();
    EXPECT_EQ(params["boxes"], 1) << boxMethodName(m);
    EXPECT_EQ(params["direct_sum"], true) << boxMethodName(m);
    EXPECT_FALSE(params.contains("s_fits") || params.contains("r_fits")) << boxMethodName(m);
    op->apply(x, y);
    // The same sum in another order: double rounding
    EXPECT_LT((y - reference).cwiseAbs().maxCoeff(), 1e-12 * reference.cwiseAbs().maxCoeff());
    // Only the near field ran
    ASSERT_EQ(op->lastApplyStages().size(), 1u);
    EXPECT_EQ(op->lastApplyStages()[0].name, "P2P");
  }
  // With K given, the box method is not the direct sum
  BoxMethodOptions seven;
  seven.boxes = 7;
  EXPECT_EQ(makeBoxMethod(BoxMethod::Slfmm, p, seven, Precision::Double)->parameters()["direct_sum"], false);
}

TEST(BoxCountRule, SetupStagesAreTimedByName) {
  // What a K rule minimising setup plus applies needs: each stage of a box
  // method's setup in its parameters, the stages the method has and no
  // other, none negative, together no longer than the whole setup (the
  // stages are laps of one timer inside it).
  const Patches p =
      generateScene(loadScene(std::string(RADFMM_SOURCE_DIR) + "/scenes/a.json"), 5000).patches;
  const std::map<BoxMethod, std::vector<std::string>> expected = {
      {BoxMethod::PreFmmS, {"K-rule", "layout", "S-expansions", "lists"}},
      {BoxMethod::PreFmmR, {"K-rule", "layout", "R-expansions", "lists"}},
      {BoxMethod::Slfmm, {"K-rule", "layout", "S-expansions", "R-expansions", "lists"}}};
  for (const auto& [m, names] : expected) {
    Timer timer;
    auto op = makeBoxMethod(m, p, BoxMethodOptions{}, Precision::Double);
    const double whole = timer.seconds();
    const auto params = op->parameters();
    ASSERT_EQ(params["direct_sum"], false) << boxMethodName(m);
    const auto& stages = params.at("setup_stages");
    double sum = 0.0;
    std::vector<std::string> got;
    for (const auto& [name, seconds] : stages.items()) {
      got.push_back(name);
      EXPECT_GE(seconds.get<double>(), 0.0) << name;
      sum += seconds.get<double>();
    }
    std::vector<std::string> want = names;
    std::sort(want.begin(), want.end());
    std::sort(got.begin(), got.end());  // a JSON object's keys come sorted
    EXPECT_EQ(got, want) << boxMethodName(m);
    EXPECT_LE(sum, whole) << boxMethodName(m);
  }
  // K given: no K-rule stage
  BoxMethodOptions seven;
  seven.boxes = 7;
  EXPECT_FALSE(makeBoxMethod(BoxMethod::Slfmm, p, seven, Precision::Double)
                   ->parameters()["setup_stages"]
                   .contains("K-rule"));
}

}  // namespace
}  // namespace radfmm

namespace radfmm::testing {
namespace {

TEST_F(Cli, SolveSaysWhenTheCostModelMadeItTheDirectSum) {
  // Even with -q: the method named is not what ran.
  const std::string out = (dir_ / "r.csv").string();
  const RunResult r = run("solve -q --scene " + std::string(RADFMM_SOURCE_DIR) +
                          "/scenes/b.json --n 150 --method slfmm --iterations 1 --out " + out);
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_NE(r.err.find("slfmm: K = 1"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("this is the direct sum"), std::string::npos) << r.err;
  // With K given it is not
  const RunResult seven = run("solve -q --scene " + std::string(RADFMM_SOURCE_DIR) +
                              "/scenes/b.json --n 150 --method slfmm --boxes 3 --iterations 1 --out " + out);
  ASSERT_EQ(seven.exitCode, 0) << seven.err;
  EXPECT_EQ(seven.err.find("direct sum"), std::string::npos) << seven.err;
}

}  // namespace
}  // namespace radfmm::testing
