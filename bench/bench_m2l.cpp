// One M2L entry of mlfmm (order 5, P = 125 points, float), three ways
// (issue 11, part 5; methods/m2l_kernel.hpp):
//
//   OnTheFly  what mlfmm's apply does under --m2l on-the-fly: the tensor kernel between the two
//             nodes' points evaluated for every entry (P^2 evaluations)
//   Dense     one 3P x 3P operator per offset, applied to a batch of
//             entries sharing it (the anchors' precomputation): the batch's
//             multipoles gathered into one block, one matrix product, the
//             locals scattered back
//   LowRank   that operator truncated by SVD at a relative tolerance 10^-k
//             (sigma_i > 10^-k sigma_1), applied as (U S) (V^T M)
//   SharedBasis  the black-box FMM's: one basis for all offsets, an r x r
//             operator per offset between compressed expansions
//
// per entry (the "per_entry" counter, seconds), at two offsets of equal
// nodes (h = 1) that a shared lattice allows at theta = 0.5 (|dc| >= 4
// sqrt(3) h): the nearest on an axis, (8, 0, 0), and (6, 4, 2). LowRank's
// counters: the rank kept, the largest relative error of the batch's locals
// against the exact operator's (in double), and the bytes of one key.
// M2lKeySetup: what a key costs once (build, and SVD). Run with
// RADFMM_BENCH_M2L_EXPERIMENT=1 build/radfmm_bench --benchmark_filter=M2l. What any of these
// saves in mlfmm depends on how many entries share a key: the metrics'
// parameters.m2l_offsets count them.

#include <benchmark/benchmark.h>

#include <Eigen/Eigenvalues>
#include <Eigen/SVD>

#include <array>
#include <cmath>
#include <cstdlib>
#include <random>
#include <vector>

#include "methods/chebyshev.hpp"
#include "methods/m2l_kernel.hpp"

namespace {

using radfmm::Vec3;
constexpr int kOrder = 5;

const Vec3 kOffsets[] = {Vec3(8, 0, 0), Vec3(6, 4, 2)};

struct Fixture {
  radfmm::ChebyshevBasis basis{kOrder};
  int p = basis.points();
  radfmm::UnitAxes<float> axesF{basis};
  radfmm::UnitAxes<double> axesD{basis};
  std::vector<std::vector<float>> multipoles, locals;  // per entry: 9 P
  explicit Fixture(int batch) {
    std::mt19937 rng(5);
    std::uniform_real_distribution<float> u(-1.0f, 1.0f);
    multipoles.assign(static_cast<size_t>(batch), std::vector<float>(static_cast<size_t>(9 * p)));
    for (auto& m : multipoles) {
      for (float& v : m) v = u(rng);
    }
    locals.assign(static_cast<size_t>(batch), std::vector<float>(static_cast<size_t>(9 * p), 0.0f));
  }
  radfmm::UnitGrid<float> gridF() const { return axesF.view(); }
  radfmm::UnitGrid<double> gridD() const { return axesD.view(); }
};

void perEntry(benchmark::State& state, int batch) {
  state.counters["per_entry"] =
      benchmark::Counter(static_cast<double>(batch), benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

// range(0): offset index; range(1): entries per batch
void M2lOnTheFly(benchmark::State& state) {
  const int batch = static_cast<int>(state.range(1));
  Fixture f(batch);
  const Vec3 dc = kOffsets[state.range(0)];
  const auto grid = f.gridF();
  for (auto _ : state) {
    for (int e = 0; e < batch; ++e) {
      radfmm::m2lOnTheFly(grid, dc, 1.0f, 1.0f, f.multipoles[static_cast<size_t>(e)].data(), f.locals[static_cast<size_t>(e)].data());
    }
    benchmark::ClobberMemory();
  }
  perEntry(state, batch);
}

// A batch through one operator given as a product of factors (dense: one)
template <class Apply>
void batched(benchmark::State& state, Fixture& f, int batch, Apply apply) {
  const int rows = 3 * f.p;
  Eigen::MatrixXf m(rows, 3 * batch), l(rows, 3 * batch);
  for (auto _ : state) {
    for (int e = 0; e < batch; ++e) m.middleCols(3 * e, 3) = Eigen::Map<const Eigen::MatrixXf>(f.multipoles[static_cast<size_t>(e)].data(), rows, 3);
    apply(m, l);
    for (int e = 0; e < batch; ++e) Eigen::Map<Eigen::MatrixXf>(f.locals[static_cast<size_t>(e)].data(), rows, 3) += l.middleCols(3 * e, 3);
    benchmark::ClobberMemory();
  }
  perEntry(state, batch);
}

void M2lDense(benchmark::State& state) {
  const int batch = static_cast<int>(state.range(1));
  Fixture f(batch);
  const Eigen::MatrixXf k = radfmm::m2lMatrix(f.gridD(), kOffsets[state.range(0)], 1.0, 1.0).cast<float>();
  batched(state, f, batch, [&](const Eigen::MatrixXf& m, Eigen::MatrixXf& l) { l.noalias() = k * m; });
  state.counters["bytes_per_key"] = static_cast<double>(k.size() * sizeof(float));
}

// range(2): k of the tolerance 10^-k
void M2lLowRank(benchmark::State& state) {
  const int batch = static_cast<int>(state.range(1));
  Fixture f(batch);
  const Eigen::MatrixXd k = radfmm::m2lMatrix(f.gridD(), kOffsets[state.range(0)], 1.0, 1.0);
  const Eigen::BDCSVD<Eigen::MatrixXd> svd(k, Eigen::ComputeThinU | Eigen::ComputeThinV);
  const Eigen::VectorXd& sigma = svd.singularValues();
  const double tol = std::pow(10.0, -static_cast<double>(state.range(2)));
  Eigen::Index rank = 0;
  while (rank < sigma.size() && sigma[rank] > tol * sigma[0]) ++rank;
  const Eigen::MatrixXf us = (svd.matrixU().leftCols(rank) * sigma.head(rank).asDiagonal()).cast<float>();
  const Eigen::MatrixXf vt = svd.matrixV().leftCols(rank).transpose().cast<float>();
  Eigen::MatrixXf mid(rank, 3 * batch);
  batched(state, f, batch, [&](const Eigen::MatrixXf& m, Eigen::MatrixXf& l) {
    mid.noalias() = vt * m;
    l.noalias() = us * mid;
  });
  // The truncation's error on the batch's multipoles, row by row against
  // the largest local of the batch (double, exact operator)
  double worst = 0.0;
  for (int e = 0; e < batch; ++e) {
    const Eigen::MatrixXd m = Eigen::Map<const Eigen::MatrixXf>(f.multipoles[static_cast<size_t>(e)].data(), 3 * f.p, 3).cast<double>();
    const Eigen::MatrixXd exact = k * m;
    const Eigen::MatrixXd approx = us.cast<double>() * (vt.cast<double>() * m);
    worst = std::max(worst, (approx - exact).cwiseAbs().maxCoeff() / exact.cwiseAbs().maxCoeff());
  }
  state.counters["rank"] = static_cast<double>(rank);
  state.counters["max_rel_error"] = worst;
  state.counters["bytes_per_key"] = static_cast<double>((us.size() + vt.size()) * sizeof(float));
}

// The black-box FMM's compression (Fong and Darve 2009, section 3.3): one
// basis U for every offset of a level, the leading eigenvectors of
// G = sum_k K_k K_k^T over the lattice offsets dc = 2k h of equal nodes
// that theta = 0.5 admits, |k| in [2 sqrt(3), 5] (K(dc)^T = K(-dc) for
// equal nodes and the set is symmetric, so one basis serves both sides),
// kept while sqrt(lambda_i) > 10^-k sqrt(lambda_1). Per key C = U^T K U
// (r x r); per entry L' += C M' with M' = U^T M and L = U L' made once per
// node (not timed here: 2 x 3P r values per node and apply). Counters: the
// rank, the error of U C U^T M against K M, the bytes of one key's C.
// G's eigenvectors, made once per process (349 offsets: seconds)
const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>& sharedBasis() {
  static const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig = [] {
    const Fixture f(1);
    const int rows = 3 * f.p;
    Eigen::MatrixXd g = Eigen::MatrixXd::Zero(rows, rows);
    for (int x = -5; x <= 5; ++x) {
      for (int y = -5; y <= 5; ++y) {
        for (int z = -5; z <= 5; ++z) {
          const int len2 = x * x + y * y + z * z;
          if (len2 < 12 || len2 > 25) continue;
          const Eigen::MatrixXd k = radfmm::m2lMatrix(f.gridD(), Vec3(2.0 * x, 2.0 * y, 2.0 * z), 1.0, 1.0);
          g.noalias() += k * k.transpose();
        }
      }
    }
    return Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(g);  // ascending eigenvalues
  }();
  return eig;
}

void M2lSharedBasis(benchmark::State& state) {
  const int batch = static_cast<int>(state.range(1));
  Fixture f(batch);
  const int rows = 3 * f.p;
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>& eig = sharedBasis();
  const Eigen::VectorXd& lambda = eig.eigenvalues();
  const double tol = std::pow(10.0, -static_cast<double>(state.range(2)));
  Eigen::Index rank = 0;
  while (rank < rows && lambda[rows - 1 - rank] > tol * tol * lambda[rows - 1]) ++rank;
  const Eigen::MatrixXd u = eig.eigenvectors().rightCols(rank);
  const Eigen::MatrixXd k = radfmm::m2lMatrix(f.gridD(), kOffsets[state.range(0)], 1.0, 1.0);
  const Eigen::MatrixXf c = (u.transpose() * k * u).cast<float>();
  // The batch's compressed multipoles, as each node's would be made once
  Eigen::MatrixXf mc(rank, 3 * batch), lc(rank, 3 * batch);
  for (int e = 0; e < batch; ++e) {
    mc.middleCols(3 * e, 3) = u.transpose().cast<float>() *
                              Eigen::Map<const Eigen::MatrixXf>(f.multipoles[static_cast<size_t>(e)].data(), rows, 3);
  }
  for (auto _ : state) {
    lc.noalias() += c * mc;
    benchmark::ClobberMemory();
  }
  perEntry(state, batch);
  double worst = 0.0;
  for (int e = 0; e < batch; ++e) {
    const Eigen::MatrixXd m = Eigen::Map<const Eigen::MatrixXf>(f.multipoles[static_cast<size_t>(e)].data(), rows, 3).cast<double>();
    const Eigen::MatrixXd exact = k * m;
    const Eigen::MatrixXd approx = u * (c.cast<double>() * (u.transpose() * m));
    worst = std::max(worst, (approx - exact).cwiseAbs().maxCoeff() / exact.cwiseAbs().maxCoeff());
  }
  state.counters["rank"] = static_cast<double>(rank);
  state.counters["max_rel_error"] = worst;
  state.counters["bytes_per_key"] = static_cast<double>(c.size() * sizeof(float));
}

// What one key costs setup: the dense operator built (in double, stored
// in float), and (range(1) = 1) its SVD as M2lLowRank takes it
void M2lKeySetup(benchmark::State& state) {
  Fixture f(1);
  const Vec3 dc = kOffsets[state.range(0)];
  for (auto _ : state) {
    const Eigen::MatrixXd k = radfmm::m2lMatrix(f.gridD(), dc, 1.0, 1.0);
    if (state.range(1) == 0) {
      Eigen::MatrixXf kf = k.cast<float>();
      benchmark::DoNotOptimize(kf.data());
    } else {
      const Eigen::BDCSVD<Eigen::MatrixXd> svd(k, Eigen::ComputeThinU | Eigen::ComputeThinV);
      benchmark::DoNotOptimize(svd.singularValues().data());
    }
  }
}

}  // namespace

// Not in make bench (micro-benchmarks of an experiment, noisy on a shared
// machine): registered when RADFMM_BENCH_M2L_EXPERIMENT is set.
const bool kM2lKernels = [] {
  if (std::getenv("RADFMM_BENCH_M2L_EXPERIMENT") == nullptr) return false;
  benchmark::RegisterBenchmark("M2lKeySetup", M2lKeySetup)->ArgsProduct({{0}, {0, 1}})->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark("M2lOnTheFly", M2lOnTheFly)->ArgsProduct({{0, 1}, {32}});
  benchmark::RegisterBenchmark("M2lDense", M2lDense)->ArgsProduct({{0, 1}, {1, 32}});
  benchmark::RegisterBenchmark("M2lLowRank", M2lLowRank)->ArgsProduct({{0, 1}, {32}, {4, 5, 6, 7}});
  benchmark::RegisterBenchmark("M2lSharedBasis", M2lSharedBasis)->ArgsProduct({{0, 1}, {32}, {4, 5, 6, 7}});
  return true;
}();
