// One Google Benchmark binary for every bench/*.cpp.
#include <benchmark/benchmark.h>

BENCHMARK_MAIN();
