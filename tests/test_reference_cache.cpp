// The runner's cache of the scene and direct references
// (experiments/reference_cache.hpp): prepare() gets the references of the
// configuration it is given, also right after one of the same scene at
// another N (it took the previous N's from memory, so that the reference
// was computed later inside the run's timer, and a shard waited for it
// instead of deferring).

#include <gtest/gtest.h>

#include <filesystem>

#include "experiments/reference_cache.hpp"
#include "temp_dir.hpp"

namespace radfmm {
namespace {

namespace fs = std::filesystem;

TEST(ReferenceCache, PrepareGetsEachSizesOwnReference) {
  const fs::path dir = testing::freshTestDir("radfmm-reference-cache");
  const ExperimentSpec spec = parseExperiment(
      R"({"format": "radfmm-experiment", "version": 1, "name": "t", "scenes": ["a"],
          "n": [300, 400], "methods": ["direct"], "iterations": 2, "converged_max_n": 0})",
      "t.json");
  ASSERT_EQ(spec.configs.size(), 2u);
  ReferenceCache cache(fs::path(RADFMM_SOURCE_DIR) / "scenes", dir / "references");
  for (const RunConfig& c : spec.configs) {
    ASSERT_TRUE(cache.prepare(c, spec, true));
  }
  // One reference per size, both computed by prepare()
  EXPECT_EQ(cache.store().computed(), 2);
  // ... and each of its own size: asked again (read back from the store
  // when the scene changes), each has its size's rows, none computed again
  for (const RunConfig& c : spec.configs) {
    const RgbField& r = cache.reference(c.scene, c.n, c.iterations, c.method.formFactor);
    EXPECT_EQ(r.rows(), static_cast<Index>(cache.scene(c.scene, c.n).patches.size()));
  }
  EXPECT_EQ(cache.store().computed(), 2);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace radfmm
