// mlfmm's setup (the operator built: normal-split tree, node boxes, the
// dual-tree traversal with the mixed pairs' budget, the lists) and its
// apply, on scenes A and B at N = 2e4 and 1e5, default options with the
// point rule (as bench_box_methods.cpp: these track mlfmm's own work;
// bench_form_factor.cpp times the near field every method adds). Counters:
// the error of one apply of the emission on 1,000 sampled receivers against
// the direct sum (analysis/sampled_error.hpp), the bound the mixed pairs'
// budget reports for it, and the traversal's size, so that a faster setup
// that refines less, or admits more, shows it.

#include <benchmark/benchmark.h>
#include <omp.h>

#include <map>

#include "analysis/sampled_error.hpp"
#include "methods/make_operator.hpp"
#include "scene/generate.hpp"
#include "scene/scene_file.hpp"

namespace {

// Receivers of the sampled error: as the CLI's --sample-error 1000
constexpr long kSampledReceivers = 1000;

const radfmm::Patches& scenePatches(const std::string& scene, radfmm::Index n) {
  static std::map<std::pair<std::string, radfmm::Index>, radfmm::Patches> cache;
  const auto key = std::make_pair(scene, n);
  auto it = cache.find(key);
  if (it == cache.end()) {
    radfmm::Patches p = radfmm::generateScene(
                            radfmm::loadScene(std::string(RADFMM_SOURCE_DIR) + "/scenes/" + scene + ".json"), n)
                            .patches;
    it = cache.emplace(key, std::move(p)).first;
  }
  return it->second;
}

radfmm::MethodOptions mlfmmOptions() {
  radfmm::MethodOptions options;
  options.method = "mlfmm";
  options.formFactor.rule = radfmm::FormFactorRule::Point;
  return options;
}

void traversalCounters(benchmark::State& state, const nlohmann::json& p, radfmm::Index n) {
  const double perPatch = 1.0 / static_cast<double>(n);
  state.counters["N"] = static_cast<double>(n);
  state.counters["node_pairs_visited"] = p["lists"]["node_pairs_visited"].get<double>();
  state.counters["direct_pairs_per_patch"] = p["patch_pairs"]["direct"].get<double>() * perPatch;
  state.counters["screened_node_pairs"] = p["mixed_criterion"]["screened_node_pairs"].get<double>();
}

void mlfmmSetup(benchmark::State& state, const std::string& scene) {
  // All cores: bench_direct.cpp sets the thread count per benchmark.
  omp_set_num_threads(omp_get_num_procs());
  const radfmm::Patches& patches = scenePatches(scene, state.range(0));
  const radfmm::MethodOptions options = mlfmmOptions();
  nlohmann::json p;
  for (auto _ : state) {
    auto op = radfmm::makeOperator(options, patches);
    benchmark::DoNotOptimize(op.get());
    state.PauseTiming();  // not the teardown
    p = op->parameters();
    op.reset();
    state.ResumeTiming();
  }
  traversalCounters(state, p, patches.size());
}

void mlfmmApply(benchmark::State& state, const std::string& scene) {
  omp_set_num_threads(omp_get_num_procs());
  const radfmm::Patches& patches = scenePatches(scene, state.range(0));
  const radfmm::MethodOptions options = mlfmmOptions();
  auto op = radfmm::makeOperator(options, patches);
  const radfmm::RgbField& x = patches.emission;  // one apply is the direct light
  radfmm::RgbField y;
  for (auto _ : state) {
    op->apply(x, y);
    benchmark::DoNotOptimize(y.data());
  }
  const radfmm::ErrorReport e = radfmm::sampledApplyError(*op, patches, x, kSampledReceivers, options.formFactor);
  const nlohmann::json p = op->parameters();
  state.counters["sampled_max_abs_error"] = e.all.maxAbs;
  state.counters["sampled_rel_l2_error"] = e.all.relL2;
  state.counters["error_bound"] = p["mixed_criterion"]["last_apply_error_bound"].get<double>();
  traversalCounters(state, p, patches.size());
}

void sizes(benchmark::internal::Benchmark* b) {
  b->Arg(20000)->Arg(100000)->Unit(benchmark::kMillisecond)->UseRealTime();
}

}  // namespace

#define RADFMM_MLFMM_BENCH(scene, id)                                            \
  void id##Setup(benchmark::State& state) { mlfmmSetup(state, scene); }          \
  BENCHMARK(id##Setup)->Apply(sizes);                                            \
  void id##Apply(benchmark::State& state) { mlfmmApply(state, scene); }          \
  BENCHMARK(id##Apply)->Apply(sizes)

RADFMM_MLFMM_BENCH("a", mlfmmA);
RADFMM_MLFMM_BENCH("b", mlfmmB);
