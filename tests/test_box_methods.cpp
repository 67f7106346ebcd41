// The box methods against the direct method (the correctness ladder: every
// fast path against direct, direct against closed forms elsewhere).

#include <gtest/gtest.h>
#include <omp.h>

#include <fmt/format.h>

#include <algorithm>
#include <map>

#include "boxes/box_grid.hpp"
#include "methods/make_operator.hpp"
#include "scene/generate.hpp"
#include "scene/random_patches.hpp"
#include "scene/scene_file.hpp"

namespace radfmm {
namespace {

const BoxMethod kMethods[] = {BoxMethod::PreFmmS, BoxMethod::PreFmmR, BoxMethod::Slfmm};

RgbField applyOnce(GatherOperator& op, const RgbField& x) {
  RgbField y;
  op.apply(x, y);
  return y;
}

RgbField unitField(Index n) { return RgbField::Constant(n, 3, 1.0); }

double maxRelative(const RgbField& a, const RgbField& reference) {
  return (a - reference).cwiseAbs().maxCoeff() / reference.cwiseAbs().maxCoeff();
}

const Patches& sceneB(Index n) {
  static std::map<Index, Patches> cache;
  auto it = cache.find(n);
  if (it == cache.end()) {
    it = cache
             .emplace(n, generateScene(loadScene(std::string(RADFMM_SOURCE_DIR) + "/scenes/b.json"), n)
                             .patches)
             .first;
  }
  return it->second;
}

TEST(BoxMethods, OneBoxIsTheDirectMethod) {
  // K = 1: every pair is near, so each method is the direct sum in another
  // order: equal to double rounding.
  const Patches p = randomPatches(700, 31, 0.03);
  const RgbField x = unitField(p.size());
  const RgbField direct = applyOnce(*makeDirectOperator(p, Precision::Double), x);
  for (BoxMethod m : kMethods) {
    BoxMethodOptions o;
    o.boxes = 1;
    const RgbField y = applyOnce(*makeBoxMethod(m, p, o, Precision::Double), x);
    EXPECT_LT(maxRelative(y, direct), 1e-12) << boxMethodName(m);
  }
}

TEST(BoxMethods, BoxesWithFewerPatchesThanProxiesAreExact) {
  // P and M above every box's patch count: S-expansions are the patches
  // themselves, R-checks are the patches and take the far field directly.
  const Patches& p = sceneB(3000);
  const RgbField x = unitField(p.size());
  const RgbField direct = applyOnce(*makeDirectOperator(p, Precision::Double), x);
  for (BoxMethod m : kMethods) {
    BoxMethodOptions o;
    o.boxes = 6;
    o.surfaces.proxies = 100000;
    o.surfaces.checks = 100000;
    auto op = makeBoxMethod(m, p, o, Precision::Double);
    EXPECT_LT(maxRelative(applyOnce(*op, x), direct), 1e-12) << boxMethodName(m);
    const auto params = op->parameters();
    for (const char* fits : {"s_fits", "r_fits"}) {
      if (params.contains(fits)) {
        EXPECT_EQ(params[fits]["fitted_boxes"], 0) << fits;
      }
    }
  }
}

TEST(BoxMethods, ResultsDoNotDependOnTheThreadCount) {
  // Each box's sums are made by one thread in a fixed order: bit-identical.
  const Patches& p = sceneB(3000);
  const RgbField x = unitField(p.size());
  // Restored afterwards, whatever it was (OMP_NUM_THREADS, another test):
  // later tests in this process must run with the count they expect
  const int saved = omp_get_max_threads();
  for (BoxMethod m : kMethods) {
    BoxMethodOptions o;
    o.boxes = 5;
    omp_set_num_threads(1);
    const RgbField one = applyOnce(*makeBoxMethod(m, p, o, Precision::Float), x);
    omp_set_num_threads(2);
    const RgbField two = applyOnce(*makeBoxMethod(m, p, o, Precision::Float), x);
    EXPECT_EQ((one - two).cwiseAbs().maxCoeff(), 0.0) << boxMethodName(m);
  }
  omp_set_num_threads(saved);
  EXPECT_EQ(omp_get_max_threads(), saved);
}

}  // namespace
}  // namespace radfmm

namespace radfmm {
namespace {

struct StrategyCase {
  const char* scene;
  BoxMethod method;
  SProxyStrategy sProxy;
  SCheckStrategy sCheck;
  RCheckStrategy rCheck;
  double maxAbsBound;
};

// Three Jacobi steps on scene A or B at N ~ 3,000 against the direct method,
// with K = 3, P = 20, M = 80 so that most boxes are fitted (at the default
// P = 80, M = 320 boxes of so small a scene are exact). Bounds: the max abs
// error measured on this build, times 1.5 for other compilers' rounding of
// the fits. The icosa strategies' errors are the seed's artifacts (a plane
// lighting itself for S-proxy icosa; wrong check normals near box edges for
// R-check icosa): 3x to 300x those of the subset strategies.
// What gtest prints for a case (the listing, failures): its settings, not
// a hex dump of the struct.
void PrintTo(const StrategyCase& c, std::ostream* os) {
  *os << c.scene << " " << boxMethodName(c.method) << " s-proxy " << strategyName(c.sProxy)
      << ", s-check " << strategyName(c.sCheck) << ", r-check " << strategyName(c.rCheck)
      << ", max abs < " << c.maxAbsBound;
}

class StrategyAccuracy : public ::testing::TestWithParam<StrategyCase> {};

RgbField solveThree(const Patches& p, GatherOperator& op) {
  RgbField r = p.emission, y;
  for (int k = 0; k < 3; ++k) {
    op.apply(r, y);
    r = p.emission + p.rho.cwiseProduct(y);
  }
  return r;
}

TEST_P(StrategyAccuracy, ErrorAgainstDirectIsUnderItsMeasuredBound) {
  const StrategyCase& c = GetParam();
  static std::map<std::string, std::pair<Patches, RgbField>> reference;
  auto it = reference.find(c.scene);
  if (it == reference.end()) {
    Patches p = generateScene(
                    loadScene(std::string(RADFMM_SOURCE_DIR) + "/scenes/" + c.scene + ".json"),
                    3000)
                    .patches;
    RgbField r = solveThree(p, *makeDirectOperator(p, Precision::Float));
    it = reference.emplace(c.scene, std::make_pair(std::move(p), std::move(r))).first;
  }
  const auto& [patches, direct] = it->second;
  BoxMethodOptions o;
  o.boxes = 3;
  o.surfaces.proxies = 20;
  o.surfaces.checks = 80;
  o.surfaces.sProxy = c.sProxy;
  o.surfaces.sCheck = c.sCheck;
  o.surfaces.rCheck = c.rCheck;
  auto op = makeBoxMethod(c.method, patches, o, Precision::Float);
  const double maxAbs = (solveThree(patches, *op) - direct).cwiseAbs().maxCoeff();
  RecordProperty("max_abs", fmt::format("{:.3e}", maxAbs));
  EXPECT_LT(maxAbs, c.maxAbsBound);
}

using S = SProxyStrategy;
using C = SCheckStrategy;
using R = RCheckStrategy;
constexpr auto kS = BoxMethod::PreFmmS;
constexpr auto kR = BoxMethod::PreFmmR;
constexpr auto kSl = BoxMethod::Slfmm;

// Measured max abs (this build): in the comment after each bound.
INSTANTIATE_TEST_SUITE_P(
    Combinations, StrategyAccuracy,
    ::testing::Values(
        StrategyCase{"a", kS, S::Subset, C::IcosaXyz, R::Subset, 2.0e-2},   // 1.34e-2
        StrategyCase{"a", kS, S::Subset, C::Icosa, R::Subset, 2.0e-2},      // 1.34e-2
        StrategyCase{"a", kS, S::Icosa, C::IcosaXyz, R::Subset, 4.2e-2},    // 2.81e-2
        StrategyCase{"a", kS, S::Icosa, C::Icosa, R::Subset, 4.4e-2},       // 2.95e-2
        StrategyCase{"a", kR, S::Subset, C::IcosaXyz, R::Subset, 2.8e-2},   // 1.89e-2
        StrategyCase{"a", kR, S::Subset, C::IcosaXyz, R::Icosa, 7.2e-2},    // 4.78e-2
        StrategyCase{"a", kSl, S::Subset, C::IcosaXyz, R::Subset, 3.8e-2},  // 2.54e-2
        StrategyCase{"a", kSl, S::Subset, C::IcosaXyz, R::Icosa, 7.6e-2},   // 5.05e-2
        StrategyCase{"a", kSl, S::Subset, C::Icosa, R::Subset, 3.8e-2},     // 2.55e-2
        StrategyCase{"a", kSl, S::Subset, C::Icosa, R::Icosa, 7.6e-2},      // 5.04e-2
        StrategyCase{"a", kSl, S::Icosa, C::IcosaXyz, R::Subset, 6.5e-2},   // 4.36e-2
        StrategyCase{"a", kSl, S::Icosa, C::IcosaXyz, R::Icosa, 7.9e-2},    // 5.28e-2
        StrategyCase{"a", kSl, S::Icosa, C::Icosa, R::Subset, 6.8e-2},      // 4.55e-2
        StrategyCase{"a", kSl, S::Icosa, C::Icosa, R::Icosa, 8.2e-2},       // 5.44e-2
        StrategyCase{"b", kS, S::Subset, C::IcosaXyz, R::Subset, 3.5e-4},   // 2.33e-4
        StrategyCase{"b", kS, S::Subset, C::Icosa, R::Subset, 3.3e-4},      // 2.18e-4
        StrategyCase{"b", kS, S::Icosa, C::IcosaXyz, R::Subset, 9.8e-2},    // 6.56e-2
        StrategyCase{"b", kS, S::Icosa, C::Icosa, R::Subset, 1.0e-1},       // 6.69e-2
        StrategyCase{"b", kR, S::Subset, C::IcosaXyz, R::Subset, 9.3e-3},   // 6.22e-3
        StrategyCase{"b", kR, S::Subset, C::IcosaXyz, R::Icosa, 9.6e-2},    // 6.38e-2
        StrategyCase{"b", kSl, S::Subset, C::IcosaXyz, R::Subset, 9.3e-3},  // 6.17e-3
        StrategyCase{"b", kSl, S::Subset, C::IcosaXyz, R::Icosa, 9.6e-2},   // 6.38e-2
        StrategyCase{"b", kSl, S::Subset, C::Icosa, R::Subset, 9.3e-3},     // 6.18e-3
        StrategyCase{"b", kSl, S::Subset, C::Icosa, R::Icosa, 9.6e-2},      // 6.38e-2
        StrategyCase{"b", kSl, S::Icosa, C::IcosaXyz, R::Subset, 9.4e-2},   // 6.26e-2
        StrategyCase{"b", kSl, S::Icosa, C::IcosaXyz, R::Icosa, 2.0e-1},    // 1.31e-1
        StrategyCase{"b", kSl, S::Icosa, C::Icosa, R::Subset, 9.5e-2},      // 6.31e-2
        StrategyCase{"b", kSl, S::Icosa, C::Icosa, R::Icosa, 1.9e-1}),      // 1.24e-1
    [](const auto& info) {
      const StrategyCase& c = info.param;
      std::string name = fmt::format("{}_{}_{}_{}_{}", c.scene, boxMethodName(c.method),
                                     strategyName(c.sProxy), strategyName(c.sCheck),
                                     strategyName(c.rCheck));
      for (char& ch : name) {
        if (ch == '-') ch = '_';
      }
      return name;
    });

TEST(SeedArtifacts, IcosaSProxyLetsAPlaneLightItself) {
  // Scene B's floor alone, uniformly bright: every receiver is coplanar with
  // every source, so the exact gather is 0 everywhere. Subset proxies are
  // floor patches, so the far field stays exactly 0; icosahedral proxies
  // around a floor box face other parts of the floor and light them (the
  // seed's Figure 8(b), a line around the plane's edge).
  const std::string floor = R"({"format": "radfmm-scene", "version": 1, "shapes": [
      {"type": "quad", "name": "floor", "reflectance": [0.725, 0.71, 0.68],
       "corners": [[552.8, 0, 0], [0, 0, 0], [0, 0, 559.2], [549.6, 0, 559.2]]}]})";
  const Patches p = generateScene(parseScene(floor, "floor", "."), 20000).patches;
  const RgbField x = unitField(p.size());
  const auto selfLight = [&](SProxyStrategy strategy) {
    BoxMethodOptions o;
    o.boxes = 7;  // the seed's K
    o.surfaces.sProxy = strategy;
    return applyOnce(*makeBoxMethod(BoxMethod::PreFmmS, p, o, Precision::Double), x)
        .cwiseAbs()
        .maxCoeff();
  };
  EXPECT_EQ(selfLight(SProxyStrategy::Subset), 0.0);
  const double icosa = selfLight(SProxyStrategy::Icosa);
  RecordProperty("floor_self_light_icosa", fmt::format("{:.3e}", icosa));
  // Any light at all is the artifact; measured 6.3e-2, which rho = 0.7
  // and the light's E = 52.5 make visible.
  EXPECT_GT(icosa, 1e-4);
}

TEST(SeedArtifacts, IcosaRCheckGoesWrongNearBoxEdges) {
  // Scene A lit by its emitter only (one apply to x = E), SLFMM with the
  // seed's K = 7. With R-check icosa the check triangles near a box's faces
  // point elsewhere than the patches there (the seed's Figure 8(a)): the
  // error concentrates on patches near box faces. Subset checks are the
  // patches themselves.
  const Patches p =
      generateScene(loadScene(std::string(RADFMM_SOURCE_DIR) + "/scenes/a.json"), 20000).patches;
  const RgbField direct = applyOnce(*makeDirectOperator(p, Precision::Double), p.emission);
  const BoxGrid grid = makeBoxGrid(p.centre, 7);
  const auto meanErrors = [&](RCheckStrategy strategy) {
    BoxMethodOptions o;
    o.boxes = 7;
    o.surfaces.rCheck = strategy;
    const RgbField y =
        applyOnce(*makeBoxMethod(BoxMethod::Slfmm, p, o, Precision::Double), p.emission);
    // Edge patches: centre within 0.25 h of a face of its box.
    double edge = 0.0, inner = 0.0;
    Index edges = 0, inners = 0;
    for (Index i = 0; i < p.size(); ++i) {
      const int b = grid.boxOfPatch[static_cast<size_t>(i)];
      const Vec3 offset = (p.centre.row(i).transpose() - grid.centre(b)).cwiseAbs();
      const double e = (y.row(i) - direct.row(i)).cwiseAbs().maxCoeff();
      if (offset.maxCoeff() > 0.75 * grid.halfWidth) {
        edge += e;
        ++edges;
      } else {
        inner += e;
        ++inners;
      }
    }
    return std::make_pair(edge / edges, inner / inners);
  };
  const auto [icosaEdge, icosaInner] = meanErrors(RCheckStrategy::Icosa);
  const auto [subsetEdge, subsetInner] = meanErrors(RCheckStrategy::Subset);
  RecordProperty("icosa_edge_inner", fmt::format("{:.3e} {:.3e}", icosaEdge, icosaInner));
  RecordProperty("subset_edge_inner", fmt::format("{:.3e} {:.3e}", subsetEdge, subsetInner));
  // Measured mean abs error, edge / inner patches: icosa 2.6e-2 / 2.2e-2,
  // subset 7.9e-5 / 7.0e-5. The icosa checks are wrong everywhere (330x the
  // subset error), and most wrong near the faces (1.2x); asserted with margin.
  EXPECT_GT(icosaEdge, 1.1 * icosaInner);
  EXPECT_GT(icosaEdge, 100.0 * subsetEdge);
  EXPECT_GT(icosaInner, 100.0 * subsetInner);
}

}  // namespace
}  // namespace radfmm
