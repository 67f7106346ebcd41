// Apply time per iteration of each box method on scenes A and B at a few N,
// default parameters (K from the cost model), with the error of that apply
// against the direct sum as a counter: a change that makes a method faster
// but less accurate shows both.

#include <benchmark/benchmark.h>
#include <omp.h>

#include <map>

#include "methods/make_operator.hpp"
#include "scene/generate.hpp"
#include "scene/scene_file.hpp"

namespace {

struct Case {
  radfmm::Patches patches;
  radfmm::RgbField x;       // the emission: one apply is the direct light
  radfmm::RgbField direct;  // F x by the direct sum, double
};

const Case& sceneCase(const std::string& scene, radfmm::Index n) {
  static std::map<std::pair<std::string, radfmm::Index>, Case> cache;
  const auto key = std::make_pair(scene, n);
  auto it = cache.find(key);
  if (it == cache.end()) {
    Case c;
    c.patches = radfmm::generateScene(
                    radfmm::loadScene(std::string(RADFMM_SOURCE_DIR) + "/scenes/" + scene + ".json"), n)
                    .patches;
    c.x = c.patches.emission;
    radfmm::makeDirectOperator(c.patches, radfmm::Precision::Double)->apply(c.x, c.direct);
    it = cache.emplace(key, std::move(c)).first;
  }
  return it->second;
}

void boxMethodApply(benchmark::State& state, std::string scene, std::string method) {
  // All cores: bench_direct.cpp sets the thread count per benchmark.
  omp_set_num_threads(omp_get_num_procs());
  const Case& c = sceneCase(scene, state.range(0));
  radfmm::MethodOptions options;
  options.method = method;
  // The point rule, as the direct reference: these track the methods' own
  // approximations (bench_form_factor.cpp measures the exact near field).
  options.formFactor.rule = radfmm::FormFactorRule::Point;
  auto op = radfmm::makeOperator(options, c.patches);
  radfmm::RgbField y;
  for (auto _ : state) {
    op->apply(c.x, y);
    benchmark::DoNotOptimize(y.data());
  }
  state.counters["max_abs_error"] = (y - c.direct).cwiseAbs().maxCoeff();
  state.counters["rel_l2_error"] = (y - c.direct).norm() / c.direct.norm();
  state.counters["K"] = op->parameters().value("boxes", 0);
  state.counters["N"] = static_cast<double>(c.patches.size());
}

void sizes(benchmark::internal::Benchmark* b) {
  b->Arg(5000)->Arg(20000)->Unit(benchmark::kMillisecond)->UseRealTime();
}

}  // namespace

#define RADFMM_BOX_BENCH(scene, method, id)                                        \
  void id(benchmark::State& state) { boxMethodApply(state, scene, method); }      \
  BENCHMARK(id)->Apply(sizes)

RADFMM_BOX_BENCH("a", "direct", directA);
RADFMM_BOX_BENCH("a", "pre-fmm-s", preFmmSA);
RADFMM_BOX_BENCH("a", "pre-fmm-r", preFmmRA);
RADFMM_BOX_BENCH("a", "slfmm", slfmmA);
RADFMM_BOX_BENCH("b", "direct", directB);
RADFMM_BOX_BENCH("b", "pre-fmm-s", preFmmSB);
RADFMM_BOX_BENCH("b", "pre-fmm-r", preFmmRB);
RADFMM_BOX_BENCH("b", "slfmm", slfmmB);
