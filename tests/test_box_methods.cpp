// The box methods against the direct method (the correctness ladder: every
// fast path against direct, direct against closed forms elsewhere).

#include <gtest/gtest.h>
#include <omp.h>

#include <fmt/format.h>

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
  for (BoxMethod m : kMethods) {
    BoxMethodOptions o;
    o.boxes = 5;
    omp_set_num_threads(1);
    const RgbField one = applyOnce(*makeBoxMethod(m, p, o, Precision::Float), x);
    omp_set_num_threads(2);
    const RgbField two = applyOnce(*makeBoxMethod(m, p, o, Precision::Float), x);
    EXPECT_EQ((one - two).cwiseAbs().maxCoeff(), 0.0) << boxMethodName(m);
  }
  omp_set_num_threads(omp_get_num_procs());
}

}  // namespace
}  // namespace radfmm
