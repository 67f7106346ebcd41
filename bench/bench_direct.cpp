// Throughput of the direct method's pair loop (issue 2, part 8): pair
// interactions per second per thread, three colour channels, at a few N.
// Patches are random triangles in the unit cube (fixed seed): the loop's
// cost does not depend on the geometry, only on N.

#include <benchmark/benchmark.h>
#include <omp.h>

#include "methods/direct.hpp"
#include "scene/random_patches.hpp"

namespace {

void directApply(benchmark::State& state, radfmm::Precision precision) {
  const radfmm::Index n = state.range(0);
  const int threads = static_cast<int>(state.range(1));
  omp_set_num_threads(threads);
  const radfmm::Patches patches = radfmm::randomPatches(n, 20261212);
  auto op = radfmm::makeDirectOperator(patches, precision);
  radfmm::RgbField x = radfmm::RgbField::Constant(n, 3, 1.0), y;
  for (auto _ : state) {
    op->apply(x, y);
    benchmark::DoNotOptimize(y.data());
  }
  const double pairs = static_cast<double>(n) * static_cast<double>(n);
  state.counters["pairs_per_s_per_thread"] =
      benchmark::Counter(pairs / threads, benchmark::Counter::kIsIterationInvariantRate);
  state.counters["N"] = static_cast<double>(n);
  state.counters["threads"] = threads;
}

void directFloat(benchmark::State& state) { directApply(state, radfmm::Precision::Float); }
void directDouble(benchmark::State& state) { directApply(state, radfmm::Precision::Double); }

void sizes(benchmark::internal::Benchmark* b) {
  for (long n : {2000L, 8000L, 32000L}) b->Args({n, 1});
  b->Args({32000L, 2});
  b->Unit(benchmark::kMillisecond)->UseRealTime();
}

}  // namespace

BENCHMARK(directFloat)->Apply(sizes);
BENCHMARK(directDouble)->Apply(sizes);

