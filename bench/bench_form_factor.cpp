// The exact near field's cost (issue 4): the closed-form point-to-triangle
// factor's pair throughput beside the point rule's (both scalar, double,
// on the same close pairs) beside the band's rules (6-point, 4-point,
// moment), building and applying the near-field correction of scene B
// (the closed form's pairs across the walls' edges), and a direct apply of
// scene B with each rule (issue 15's cost target: directApplyRatioB).

#include <benchmark/benchmark.h>
#include <omp.h>

#include <array>
#include <chrono>
#include <map>
#include <cmath>
#include <random>
#include <vector>

#include "kernel/form_factor.hpp"
#include "kernel/polygon_form_factor.hpp"
#include "kernel/triangle_quadrature.hpp"
#include "methods/make_operator.hpp"
#include "methods/near_field_correction.hpp"
#include "scene/generate.hpp"
#include "scene/scene_file.hpp"

namespace {

// A receiver at the origin facing +z and triangles of size ~1 with centres
// in the upper half-ball of radius 4 (the default threshold), each turned
// to face the receiver within 60 degrees: close pairs where the closed form
// does its full work (some are clipped by the receiver's tangent plane).
struct ClosePairs {
  std::vector<std::array<double, 9>> triangle;
  std::vector<std::array<double, 3>> centre, normal;
  std::vector<double> area;
};

const ClosePairs& closePairs() {
  static const ClosePairs pairs = [] {
    ClosePairs p;
    std::mt19937_64 rng(20261212);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    while (p.area.size() < 4096) {
      const Eigen::Vector3d c(4 * u(rng), 4 * u(rng), 4 * std::abs(u(rng)));
      if (c.norm() > 4.0 || c.norm() < 0.5) continue;
      // Normal: towards the receiver, tilted at random
      Eigen::Vector3d n = (-c.normalized() + 0.5 * Eigen::Vector3d(u(rng), u(rng), u(rng)));
      n.normalize();
      const Eigen::Vector3d t1 = n.unitOrthogonal(), t2 = n.cross(t1);
      // Counter-clockwise seen from the front (n side)
      const Eigen::Vector3d v0 = c + 0.6 * t1, v1 = c - 0.3 * t1 + 0.5 * t2,
                            v2 = c - 0.3 * t1 - 0.5 * t2;
      p.triangle.push_back({v0.x(), v0.y(), v0.z(), v1.x(), v1.y(), v1.z(), v2.x(), v2.y(), v2.z()});
      p.centre.push_back({c.x(), c.y(), c.z()});
      p.normal.push_back({n.x(), n.y(), n.z()});
      p.area.push_back(0.5 * (v1 - v0).cross(v2 - v0).norm());
    }
    return p;
  }();
  return pairs;
}

const double kReceiver[3] = {0, 0, 0};
const double kUp[3] = {0, 0, 1};

void polygonPairs(benchmark::State& state) {
  const ClosePairs& p = closePairs();
  for (auto _ : state) {
    double sum = 0.0;
    for (const auto& t : p.triangle) sum += radfmm::polygonFormFactor(kReceiver, kUp, t.data());
    benchmark::DoNotOptimize(sum);
  }
  state.counters["pairs_per_s"] = benchmark::Counter(static_cast<double>(p.area.size()),
                                                     benchmark::Counter::kIsIterationInvariantRate);
}

void pointPairs(benchmark::State& state) {
  const ClosePairs& p = closePairs();
  for (auto _ : state) {
    double sum = 0.0;
    for (size_t j = 0; j < p.area.size(); ++j) {
      sum += radfmm::pointFormFactor(kReceiver, kUp, p.centre[j].data(), p.normal[j].data(),
                                     p.area[j]);
    }
    benchmark::DoNotOptimize(sum);
  }
  state.counters["pairs_per_s"] = benchmark::Counter(static_cast<double>(p.area.size()),
                                                     benchmark::Counter::kIsIterationInvariantRate);
}

void bandPairs(benchmark::State& state) {
  const ClosePairs& p = closePairs();
  for (auto _ : state) {
    double sum = 0.0;
    for (size_t j = 0; j < p.area.size(); ++j) {
      sum += radfmm::quadratureFormFactor(kReceiver, kUp, p.triangle[j].data(), p.normal[j].data(),
                                          p.area[j]);
    }
    benchmark::DoNotOptimize(sum);
  }
  state.counters["pairs_per_s"] = benchmark::Counter(static_cast<double>(p.area.size()),
                                                     benchmark::Counter::kIsIterationInvariantRate);
}

// The outer 4-point rule on the same pairs (kernel/triangle_quadrature).
void outerBandPairs(benchmark::State& state) {
  const ClosePairs& p = closePairs();
  for (auto _ : state) {
    double sum = 0.0;
    for (size_t j = 0; j < p.area.size(); ++j) {
      sum += radfmm::outerQuadratureFormFactor(kReceiver, kUp, p.triangle[j].data(),
                                               p.normal[j].data(), p.area[j]);
    }
    benchmark::DoNotOptimize(sum);
  }
  state.counters["pairs_per_s"] = benchmark::Counter(static_cast<double>(p.area.size()),
                                                     benchmark::Counter::kIsIterationInvariantRate);
}

// The moment rule on the same pairs (kernel/triangle_quadrature).
void momentBandPairs(benchmark::State& state) {
  const ClosePairs& p = closePairs();
  for (auto _ : state) {
    double sum = 0.0;
    for (size_t j = 0; j < p.area.size(); ++j) {
      sum += radfmm::momentFormFactor(kReceiver, kUp, p.triangle[j].data(), p.normal[j].data(),
                                      p.area[j]);
    }
    benchmark::DoNotOptimize(sum);
  }
  state.counters["pairs_per_s"] = benchmark::Counter(static_cast<double>(p.area.size()),
                                                     benchmark::Counter::kIsIterationInvariantRate);
}

const radfmm::Patches& sceneB(radfmm::Index n) {
  static std::map<radfmm::Index, radfmm::Patches> cache;
  auto it = cache.find(n);
  if (it == cache.end()) {
    it = cache.emplace(n, radfmm::generateScene(radfmm::loadScene(std::string(RADFMM_SOURCE_DIR) +
                                                                  "/scenes/b.json"),
                                                n)
                              .patches)
             .first;
  }
  return it->second;
}

void nearFieldSetupB(benchmark::State& state) {
  omp_set_num_threads(omp_get_num_procs());
  const radfmm::Patches& p = sceneB(state.range(0));
  radfmm::NearFieldCorrection c;
  for (auto _ : state) {
    c = radfmm::makeNearFieldCorrection(p, radfmm::kDefaultPolygonThreshold);
    benchmark::DoNotOptimize(c.c.valuePtr());
  }
  state.counters["candidate_pairs"] = static_cast<double>(c.candidatePairs);
  state.counters["stored_pairs"] = static_cast<double>(c.pairs());
  state.counters["MB"] = static_cast<double>(c.bytes()) / 1e6;
}

void nearFieldApplyB(benchmark::State& state) {
  omp_set_num_threads(omp_get_num_procs());
  const radfmm::Patches& p = sceneB(state.range(0));
  const radfmm::NearFieldCorrection c =
      radfmm::makeNearFieldCorrection(p, radfmm::kDefaultPolygonThreshold);
  const radfmm::RgbField x = radfmm::RgbField::Ones(p.size(), 3);
  radfmm::RgbField y = radfmm::RgbField::Zero(p.size(), 3);
  for (auto _ : state) {
    y.noalias() += c.c * x;
    benchmark::DoNotOptimize(y.data());
  }
  state.counters["stored_pairs"] = static_cast<double>(c.pairs());
}

// The setup (C and the band) of the default tolerance rule on scene B.
void nearTolSetupB(benchmark::State& state) {
  omp_set_num_threads(omp_get_num_procs());
  const radfmm::Patches& p = sceneB(state.range(0));
  radfmm::MethodOptions o;
  for (auto _ : state) {
    auto op = radfmm::makeOperator(o, p);
    benchmark::DoNotOptimize(op.get());
  }
}

// One direct apply (float) of scene B with each rule: arg 1 is 0 for the
// point rule, 1 for issue 4's threshold 4, 2 for the default tolerance rule.
// The ratio of 2 to 0 is issue 15's cost target (<= 1.5).
void directApplyB(benchmark::State& state) {
  omp_set_num_threads(omp_get_num_procs());
  const radfmm::Patches& p = sceneB(state.range(0));
  radfmm::MethodOptions o;
  if (state.range(1) == 0) o.formFactor.rule = radfmm::FormFactorRule::Point;
  if (state.range(1) == 1) o.formFactor.threshold = radfmm::kDefaultPolygonThreshold;
  auto op = radfmm::makeOperator(o, p);
  const radfmm::RgbField x = radfmm::RgbField::Ones(p.size(), 3);
  radfmm::RgbField y;
  for (auto _ : state) {
    op->apply(x, y);
    benchmark::DoNotOptimize(y.data());
  }
  const auto params = op->parameters();
  if (params.contains("near_band_pairs")) {
    state.counters["band_pairs"] = params["near_band_pairs"].get<double>();
  }
}

// Issue 15's cost target as one figure: each iteration applies the point
// rule's operator and the default's, one after the other, on scene B
// (direct, float), so that load on a shared machine falls on both alike;
// the time reported is the default's, and the counters each rule's mean
// and their ratio (the target: <= 1.5).
void directApplyRatioB(benchmark::State& state) {
  omp_set_num_threads(omp_get_num_procs());
  const radfmm::Patches& p = sceneB(state.range(0));
  radfmm::MethodOptions point, standard;
  point.formFactor.rule = radfmm::FormFactorRule::Point;
  auto pointOp = radfmm::makeOperator(point, p), defaultOp = radfmm::makeOperator(standard, p);
  const radfmm::RgbField x = radfmm::RgbField::Ones(p.size(), 3);
  radfmm::RgbField y;
  double pointSeconds = 0.0, defaultSeconds = 0.0;
  for (auto _ : state) {
    auto t0 = std::chrono::steady_clock::now();
    pointOp->apply(x, y);
    benchmark::DoNotOptimize(y.data());
    auto t1 = std::chrono::steady_clock::now();
    defaultOp->apply(x, y);
    benchmark::DoNotOptimize(y.data());
    auto t2 = std::chrono::steady_clock::now();
    pointSeconds += std::chrono::duration<double>(t1 - t0).count();
    defaultSeconds += std::chrono::duration<double>(t2 - t1).count();
    state.SetIterationTime(std::chrono::duration<double>(t2 - t1).count());
  }
  const auto iterations = static_cast<double>(state.iterations());
  state.counters["point_ms"] = 1e3 * pointSeconds / iterations;
  state.counters["default_ms"] = 1e3 * defaultSeconds / iterations;
  state.counters["default_to_point"] = defaultSeconds / pointSeconds;
}

}  // namespace

BENCHMARK(bandPairs);
BENCHMARK(outerBandPairs);
BENCHMARK(momentBandPairs);
BENCHMARK(nearTolSetupB)->Arg(20000)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(directApplyB)
    ->Args({20000, 0})
    ->Args({20000, 1})
    ->Args({20000, 2})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(directApplyRatioB)->Arg(20000)->Unit(benchmark::kMillisecond)->UseManualTime();
BENCHMARK(polygonPairs);
BENCHMARK(pointPairs);
BENCHMARK(nearFieldSetupB)->Arg(20000)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(nearFieldApplyB)->Arg(20000)->Unit(benchmark::kMillisecond)->UseRealTime();
