// Occlusion rays per second per core (issue 12, part 1): segments between
// random pairs of patch centroids of scene C (the Cornell box with its
// blocks, a fixed seed), traced one thread at a time by each way of
// handing a batch to Embree: one ray (rtcOccluded1), packets of 8 and 16,
// and a stream (rtcOccluded1M). Also the rays the direct method's setup
// casts per second (PairVisibility's queries of whole rows, k = 1 and 4,
// single rays and a stream). Rates are per real second: on a loaded machine
// compare them within one run, and read CPU time beside them.

#include <benchmark/benchmark.h>
#include <omp.h>

#include <map>
#include <memory>
#include <random>
#include <vector>

#include "scene/generate.hpp"
#include "scene/scene_file.hpp"
#include "visibility/occlusion_scene.hpp"
#include "visibility/pair_visibility.hpp"

namespace {

// A batch as long as one receiver's row at N ~ 4,000.
constexpr std::size_t kBatch = 4096;

struct Fixture {
  radfmm::GeneratedScene scene;
  std::unique_ptr<radfmm::OcclusionScene> occlusion;
  std::vector<radfmm::SegmentQuery> queries;
};

const Fixture& sceneC(long n) {
  static std::map<long, std::unique_ptr<Fixture>> cache;
  auto& f = cache[n];
  if (!f) {
    f = std::make_unique<Fixture>();
    f->scene = radfmm::generateScene(
        radfmm::loadScene(std::string(RADFMM_SOURCE_DIR) + "/scenes/c.json"), n);
    const radfmm::Patches& p = f->scene.patches;
    f->occlusion = std::make_unique<radfmm::OcclusionScene>(p);
    std::mt19937_64 rng(20261215);
    std::uniform_int_distribution<radfmm::Index> pick(0, p.size() - 1);
    while (f->queries.size() < kBatch) {
      const radfmm::Index i = pick(rng), j = pick(rng);
      if (i == j) continue;
      f->queries.push_back(f->occlusion->query(i, p.centre.row(i).transpose(), j,
                                               p.centre.row(j).transpose()));
    }
  }
  return *f;
}

void occlusionRays(benchmark::State& state, radfmm::RayBatch batch) {
  omp_set_num_threads(1);
  const Fixture& f = sceneC(state.range(0));
  std::vector<std::uint8_t> out(f.queries.size());
  long long hidden = 0;
  for (auto _ : state) {
    f.occlusion->occluded(f.queries, out, batch);
    benchmark::DoNotOptimize(out.data());
  }
  for (auto o : out) hidden += o;
  state.counters["rays_per_s_per_core"] = benchmark::Counter(
      static_cast<double>(f.queries.size()), benchmark::Counter::kIsIterationInvariantRate);
  state.counters["occluded_share"] = static_cast<double>(hidden) / static_cast<double>(out.size());
  state.counters["N"] = static_cast<double>(f.scene.patches.size());
}

void raysSingle(benchmark::State& s) { occlusionRays(s, radfmm::RayBatch::Single); }
void raysPacket8(benchmark::State& s) { occlusionRays(s, radfmm::RayBatch::Packet8); }
void raysPacket16(benchmark::State& s) { occlusionRays(s, radfmm::RayBatch::Packet16); }
void raysStream(benchmark::State& s) { occlusionRays(s, radfmm::RayBatch::Stream); }

// The setup's pattern: receiver i against every j > i, k segments each.
void pairRows(benchmark::State& state) {
  omp_set_num_threads(1);
  const Fixture& f = sceneC(state.range(0));
  const radfmm::PairVisibility v(f.scene.patches, *f.occlusion, static_cast<int>(state.range(1)));
  std::vector<radfmm::SegmentQuery> q;
  std::vector<std::uint8_t> out;
  radfmm::Index i = 0;
  long long rays = 0;
  for (auto _ : state) {
    q.clear();
    for (radfmm::Index j = i + 1; j < f.scene.patches.size(); ++j) v.appendQueries(i, j, q);
    out.resize(q.size());
    f.occlusion->occluded(q, out, static_cast<radfmm::RayBatch>(state.range(2)));
    rays += static_cast<long long>(q.size());
    i = (i + 97) % (f.scene.patches.size() / 2);
  }
  state.counters["rays_per_s_per_core"] =
      benchmark::Counter(static_cast<double>(rays), benchmark::Counter::kIsRate);
}

void sizes(benchmark::internal::Benchmark* b) {
  for (long n : {5000L, 100000L}) b->Args({n});
  b->Unit(benchmark::kMicrosecond)->UseRealTime();
}

}  // namespace

BENCHMARK(raysSingle)->Apply(sizes);
BENCHMARK(raysPacket8)->Apply(sizes);
BENCHMARK(raysPacket16)->Apply(sizes);
BENCHMARK(raysStream)->Apply(sizes);
// Third argument: the RayBatch (0 single, 3 stream).
BENCHMARK(pairRows)
    ->Args({5000, 1, 0})
    ->Args({5000, 1, 3})
    ->Args({5000, 4, 0})
    ->Args({5000, 4, 3})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
