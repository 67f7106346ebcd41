// mlfmm's setup (the operator built: normal-split tree, node boxes, the
// dual-tree traversal with the mixed pairs' budget, the lists) at N = 2e4
// and 1e5, and its apply at 2e4, 1e5 and 1e6 (issue 11's targets are at
// 1e6), on scenes A and B, default options with the point rule (as bench_box_methods.cpp: these track mlfmm's own work;
// bench_form_factor.cpp times the near field every method adds). Counters:
// the error of one apply of the emission on 1,000 sampled receivers against
// the direct sum (analysis/sampled_error.hpp), the bound the mixed pairs'
// budget reports for it, and the traversal's size, so that a faster setup
// that refines less, or admits more, shows it.

#include <benchmark/benchmark.h>
#include <omp.h>

#include <algorithm>
#include <cstdlib>
#include <map>
#include <memory>
#include <string>

#include "analysis/sampled_error.hpp"
#include "core/timer.hpp"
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
  // How often M2L entries share an operator (methods/m2l_offsets.hpp)
  const auto& m2l = p["m2l_offsets"];
  state.counters["m2l_entries"] = m2l["entries"].get<double>();
  state.counters["m2l_same_class_entries"] = m2l["same_class_entries"].get<double>();
  state.counters["m2l_scale_free_keys"] = m2l["scale_free_keys"].get<double>();
  state.counters["m2l_symmetric_keys"] = m2l["symmetric_keys"].get<double>();
  const auto& per = p["m2l_per_offset"];
  if (per["operators"].get<double>() > 0) {
    state.counters["m2l_operators"] = per["operators"].get<double>();
    state.counters["m2l_covered_entries"] = per["covered_entries"].get<double>();
    state.counters["m2l_operator_bytes"] = per["bytes"].get<double>();
    state.counters["m2l_operator_setup_seconds"] = per["setup_seconds"].get<double>();
    state.counters["m2l_mean_rank"] = per["mean_rank"].get<double>();
  }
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

// An operator, its setup time and its sampled error, built once per
// benchmark and size and kept for the benchmark's repetitions: at N = 1e6
// scene A's setup (46 s on the quiet 2-core machine) would otherwise be
// paid again by each of make bench's 5 repetitions.
struct BuiltOperator {
  std::unique_ptr<radfmm::GatherOperator> op;
  double setupSeconds = 0.0;
  radfmm::ErrorReport error;
};

// The last operator built, released when another is asked for, so that at
// most one (about 2 GB for scene A at N = 1e6) is alive at a time.
BuiltOperator& builtOperator(const std::string& key, const radfmm::Patches& patches,
                             const radfmm::MethodOptions& options) {
  static std::string builtKey;
  static BuiltOperator built;
  if (builtKey != key || !built.op) {
    built = BuiltOperator{};
    radfmm::Timer setup;
    built.op = radfmm::makeOperator(options, patches);
    built.setupSeconds = setup.seconds();
    // One apply of the emission is the direct light
    built.error = radfmm::sampledApplyError(*built.op, patches, patches.emission, kSampledReceivers,
                                            options.formFactor);
    builtKey = key;
  }
  return built;
}

// threads: 0 for all cores; variant: names the options (the operator's key
// with the scene, N and the threads: setup_seconds is its own run's)
void mlfmmApply(benchmark::State& state, const std::string& scene,
                const radfmm::MethodOptions& options = mlfmmOptions(), int threads = 0,
                const std::string& variant = "default") {
  omp_set_num_threads(threads > 0 ? threads : omp_get_num_procs());
  const radfmm::Patches& patches = scenePatches(scene, state.range(0));
  const std::string key = scene + "/" + std::to_string(state.range(0)) + "/" + std::to_string(threads) + "/" + variant;
  BuiltOperator& built = builtOperator(key, patches, options);
  const radfmm::RgbField& x = patches.emission;
  radfmm::RgbField y;
  for (auto _ : state) {
    built.op->apply(x, y);
    benchmark::DoNotOptimize(y.data());
  }
  state.counters["setup_seconds"] = built.setupSeconds;
  for (const radfmm::StageTime& st : built.op->lastApplyStages()) {
    if (st.name == "M2L") state.counters["m2l_seconds"] = st.seconds;  // of the last apply
    if (st.name == "P2P") state.counters["p2p_seconds"] = st.seconds;
  }
  const nlohmann::json p = built.op->parameters();
  state.counters["sampled_max_abs_error"] = built.error.all.maxAbs;
  state.counters["sampled_mean_abs_error"] = built.error.all.meanAbs;
  state.counters["sampled_rel_l2_error"] = built.error.all.relL2;
  state.counters["error_bound"] = p["mixed_criterion"]["last_apply_error_bound"].get<double>();
  traversalCounters(state, p, patches.size());
}

void sizes(benchmark::internal::Benchmark* b) {
  b->Arg(20000)->Arg(100000)->Unit(benchmark::kMillisecond)->UseRealTime();
}

void applySizes(benchmark::internal::Benchmark* b) {
  b->Arg(20000)->Arg(100000)->Arg(1000000)->Unit(benchmark::kMillisecond)->UseRealTime();
}

}  // namespace

#define RADFMM_MLFMM_BENCH(scene, id)                                            \
  void id##Setup(benchmark::State& state) { mlfmmSetup(state, scene); }          \
  BENCHMARK(id##Setup)->Apply(sizes);                                            \
  void id##Apply(benchmark::State& state) { mlfmmApply(state, scene); }          \
  BENCHMARK(id##Apply)->Apply(applySizes)

RADFMM_MLFMM_BENCH("a", mlfmmA);
RADFMM_MLFMM_BENCH("b", mlfmmB);

// Issue 11's M2L per offset, an experiment (not in make bench: set
// RADFMM_BENCH_M2L_EXPERIMENT): at N = 1e5 on A and B, each class's own
// cube (--m2l on-the-fly's tree) and the shared cube (MlfmmOptions::sharedCube) with M2L on the fly, and
// the shared cube with per-offset operators (methods/m2l_per_offset.hpp)
// for keys of >= 2 entries (or the variable's value), dense and truncated
// at 1e-6, and per key up to the cube symmetries, dense and truncated at
// 1e-7, and as the CLI's --m2l per-offset (PerOffsetCli). Args: N and the
// threads (1, 2).
const bool kM2lExperiment = [] {
  const char* env = std::getenv("RADFMM_BENCH_M2L_EXPERIMENT");
  if (env == nullptr) return false;
  // Its value: the least entries of a key given an operator (at least 2)
  const int least = std::max(2, std::atoi(env));
  struct Variant {
    const char* name;
    int minEntries;
    double tolerance;
    bool bySymmetry = false;
  };
  for (const char* scene : {"a", "b"}) {
    for (const Variant v : {Variant{"OwnCubesOnTheFly", -1, 0.0}, Variant{"SharedCubeOnTheFly", 0, 0.0},
                            Variant{"SharedCubeDense", least, 0.0}, Variant{"SharedCubeRank1e-6", least, 1e-6},
                            Variant{"SharedCubeSymmetricDense", least, 0.0, true},
                            Variant{"SharedCubeSymmetricRank1e-7", least, 1e-7, true},
                            Variant{"PerOffsetCli", -2, 0.0}}) {
      radfmm::MethodOptions o = mlfmmOptions();
      if (v.minEntries == -2) {  // the CLI's --m2l per-offset
        radfmm::setM2lMode(o.mlfmm, "per-offset", radfmm::kDefaultM2lRankTolerance);
        const std::string name = std::string("m2lExperiment_") + scene + "_" + v.name;
        benchmark::RegisterBenchmark(name.c_str(), [scene = std::string(scene), o](benchmark::State& state) {
          mlfmmApply(state, scene, o, static_cast<int>(state.range(1)));
        })->Args({100000, 1})->Args({100000, 2})->Unit(benchmark::kMillisecond)->UseRealTime();
        continue;
      }
      // These variants keep the cost model's share at 1, so that all of
      // them have the shared cube's on-the-fly lists and differ only in
      // the operators; PerOffsetCli above has the CLI's share and lists
      radfmm::setM2lMode(o.mlfmm, "on-the-fly", radfmm::kDefaultM2lRankTolerance);
      o.mlfmm.sharedCube = v.minEntries >= 0;
      o.mlfmm.m2lPerOffsetMinEntries = std::max(0, v.minEntries);
      o.mlfmm.m2lRankTolerance = v.tolerance;
      o.mlfmm.m2lBySymmetry = v.bySymmetry;
      const std::string name = std::string("m2lExperiment_") + scene + "_" + v.name;
      benchmark::RegisterBenchmark(name.c_str(), [scene = std::string(scene), o, name](benchmark::State& state) {
        mlfmmApply(state, scene, o, static_cast<int>(state.range(1)), name);
      })->Args({100000, 1})->Args({100000, 2})->Unit(benchmark::kMillisecond)->UseRealTime();
    }
  }
  return true;
}();
