// Scenes A and B solved with the direct method: their emission is scaled so
// that every non-emitter's radiosity lies in [0, 1] (the seed's 1/255
// threshold of visible error assumes 8-bit channels of that range), and the
// solution is physically sane: R >= E, finite, and the light the brightest.

#include <gtest/gtest.h>

#include "methods/direct.hpp"
#include "scene/generate.hpp"
#include "scene/scene_file.hpp"
#include "solver/jacobi.hpp"

namespace radfmm {
namespace {

class SceneRadiosity : public ::testing::TestWithParam<const char*> {};

TEST_P(SceneRadiosity, NonEmittersLieInTheUnitInterval) {
  const GeneratedScene scene =
      generateScene(loadScene(std::string(RADFMM_SOURCE_DIR) + "/scenes/" + GetParam()), 5000);
  const Patches& p = scene.patches;
  auto op = makeDirectOperator(p, Precision::Float);
  const JacobiResult r = solveJacobi(*op, p, {.tolerance = 1e-7});
  ASSERT_TRUE(r.converged);
  double maxReflector = 0.0, maxEmitter = 0.0;
  for (Index i = 0; i < p.size(); ++i) {
    const bool emitter = p.emission.row(i).maxCoeff() > 0.0;
    const double m = r.radiosity.row(i).maxCoeff();
    (emitter ? maxEmitter : maxReflector) = std::max(emitter ? maxEmitter : maxReflector, m);
    // Reflection only adds light.
    EXPECT_GE(r.radiosity.row(i).minCoeff(), 0.0);
    EXPECT_TRUE(((r.radiosity - p.emission).row(i).array() >= -1e-12).all()) << "patch " << i;
  }
  // Measured max 0.89 (A) and 0.89 (B) at N = 5,000 to 100,000; the bound
  // leaves room for the point rule's drift with N but not for a 10% change of
  // emission.
  EXPECT_LE(maxReflector, 1.0);
  EXPECT_GT(maxReflector, 0.8);
  EXPECT_GT(maxEmitter, maxReflector);
}

INSTANTIATE_TEST_SUITE_P(Scenes, SceneRadiosity, ::testing::Values("a.json", "b.json"),
                         [](const auto& info) { return std::string(1, info.param[0]); });

}  // namespace
}  // namespace radfmm
