// gatherRanges (methods/fmm_passes.hpp): a list of several ranges, packed
// into one run, gives the sums of its ranges one by one to float's
// rounding, with and without source moments and in mlfmm's order (a cloud
// with moments, then one without, on the same thread); and the packed
// run's sums do not depend on where its arrays lie in memory, so that
// each thread's packed buffer gives the same bits.

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <utility>
#include <vector>

#include "methods/fmm_passes.hpp"

namespace radfmm {
namespace {

// n patches in the kernel frame: centres with x in [x0, x0 + 1] and y, z
// in [-1, 1], random unit normals, areas about 1e-3 (A_j / pi); with
// moments, a diagonal second moment of a triangle of size 0.01 and its
// ramp (kernel/triangle_quadrature.hpp, momentRamp).
template <typename Real>
PointCloud<Real> randomCloud(Index n, unsigned seed, bool moments, double x0) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0), area(0.5e-3, 1.5e-3), m(0.5e-5, 1e-5);
  PointCloud<Real> c;
  for (Index j = 0; j < n; ++j) {
    double nx = u(rng), ny = u(rng), nz = u(rng);
    const double norm = std::sqrt(nx * nx + ny * ny + nz * nz) + 1e-12;
    c.x.push_back(static_cast<Real>(x0 + 0.5 * (u(rng) + 1.0))), c.y.push_back(static_cast<Real>(u(rng)));
    c.z.push_back(static_cast<Real>(u(rng)));
    c.nx.push_back(static_cast<Real>(nx / norm)), c.ny.push_back(static_cast<Real>(ny / norm));
    c.nz.push_back(static_cast<Real>(nz / norm));
    c.areaOverPi.push_back(static_cast<Real>(area(rng)));
    if (moments) {
      const double diag[3] = {m(rng), m(rng), m(rng)};
      const double packed[6] = {diag[0], 0.0, 0.0, diag[1], 0.0, diag[2]};
      for (int k = 0; k < 6; ++k) c.moment[static_cast<size_t>(k)].push_back(static_cast<Real>(packed[k]));
      c.momentInvSize2.push_back(static_cast<Real>(1.0 / (0.01 * 0.01)));
    }
  }
  return c;
}

template <typename To, typename From>
PointCloud<To> castCloud(const PointCloud<From>& s) {
  PointCloud<To> c;
  const auto cast = [](const std::vector<From>& a) { return std::vector<To>(a.begin(), a.end()); };
  c.x = cast(s.x), c.y = cast(s.y), c.z = cast(s.z), c.nx = cast(s.nx), c.ny = cast(s.ny), c.nz = cast(s.nz);
  c.areaOverPi = cast(s.areaOverPi);
  for (size_t k = 0; k < 6; ++k) c.moment[k] = cast(s.moment[k]);
  c.momentInvSize2 = cast(s.momentInvSize2);
  return c;
}

// x_j in [0.25, 0.75] per channel, from the file's own seeded generator
RgbField randomValues(Index n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.25, 0.75);
  RgbField x(n, 3);
  for (Index j = 0; j < n; ++j) x(j, 0) = u(rng), x(j, 1) = u(rng), x(j, 2) = u(rng);
  return x;
}

// Row r's sum over the ranges one by one, in double
RgbField rangeByRange(const PointCloud<double>& targets, Index r0, Index r1, const PointCloud<double>& sources,
                      const SourceWeights<double>& w, const Ranges& ranges) {
  RgbField y = RgbField::Zero(targets.size(), 3);
  for (Index r = r0; r < r1; ++r) {
    const auto i = static_cast<size_t>(r);
    for (const auto& [first, last] : ranges) {
      double part[3];
      p2pGather(targets.x[i], targets.y[i], targets.z[i], targets.nx[i], targets.ny[i], targets.nz[i], sources, w,
                first, last, part);
      for (int c = 0; c < 3; ++c) y(r, c) += part[c];
    }
  }
  return y;
}

// Lists over 4,000 sources: five ranges of 2,749 sources (longer than
// kSourceBlock in all, with gaps and one range of a single source), and
// one range of 2,500 (three blocks, not packed)
const Ranges kRanges = {{0, 700}, {900, 1800}, {1801, 1802}, {2500, 3000}, {3052, 3700}};
const Ranges kOneRange = {{100, 2600}};
constexpr Index kSources = 4000;

TEST(GatherRanges, PackedListMatchesItsRangesOneByOneWithAndWithoutMoments) {
  // Every term is summed once either way, in float partial sums of at most
  // kSourceBlock terms against double. Targets at x in [-1, 0] and sources
  // at x in [1, 2] are at least a distance 1 apart, where the moment terms
  // are below 1e-3 of their pairs' kernel: the terms are of one sign to
  // within that, so a row's relative rounding is at most about 1024 float
  // epsilons, 6e-5, and the bound is 1e-4 of each row (plus 1e-9 of the
  // largest, for rows that see nothing). A range lost or counted twice
  // moves a row by that range's share of its sum, far more.
  const PointCloud<float> targets = randomCloud<float>(301, 11, false, -1.0);
  const PointCloud<double> targetsD = castCloud<double>(targets);
  for (const bool moments : {true, false}) {  // mlfmm's order: the cloud with moments first
    const PointCloud<float> sources = randomCloud<float>(kSources, 12, moments, 1.0);
    const RgbField x = randomValues(kSources, 13);
    SourceWeights<float> w;
    setWeights(sources, x, w);
    const PointCloud<double> sourcesD = castCloud<double>(sources);
    SourceWeights<double> wD;
    setWeights(sourcesD, x, wD);
    for (const Ranges* list : {&kRanges, &kOneRange}) {
      // A tile of 256 rows, one of 45 (11 groups of four and one row alone),
      // and a node too small to pack
      for (const auto& [r0, r1] : std::vector<std::pair<Index, Index>>{{0, 256}, {256, 301}, {10, 15}}) {
        RgbField y = RgbField::Zero(targets.size(), 3);
        gatherRanges(targets, r0, r1, sources, w, *list, y);
        const RgbField expected = rangeByRange(targetsD, r0, r1, sourcesD, wD, *list);
        const double scale = expected.cwiseAbs().maxCoeff();
        ASSERT_GT(scale, 0.0);
        ASSERT_TRUE(y.allFinite());
        const double worst =
            ((y - expected).array().abs() - 1e-4 * expected.array().abs()).maxCoeff();
        EXPECT_LE(worst, 1e-9 * scale) << "moments " << moments << ", ranges " << list->size() << ", rows ["
                                       << r0 << ", " << r1 << ")";
        EXPECT_EQ(y.topRows(r0).cwiseAbs().sum() + y.bottomRows(targets.size() - r1).cwiseAbs().sum(), 0.0)
            << "rows outside [r0, r1) untouched";
      }
    }
  }
}

TEST(GatherRanges, PackedRunSumsDoNotDependOnTheArraysAlignment) {
  // The packed buffer is each thread's own, so its arrays' addresses differ
  // from thread to thread: a loop that peeled iterations to align its loads
  // would sum each row in another order on another thread, and mlfmm's 1
  // and 2 threads would no longer agree bit for bit. The same run at 16
  // offsets (every float alignment in a 64-byte line) must give the same
  // bits, through p2pGather4 (64 rows) and p2pGather (the 65th to 67th),
  // with and without moments.
  const PointCloud<float> targets = randomCloud<float>(67, 21, false, -1.0);
  for (const bool moments : {true, false}) {
    const PointCloud<float> sources = randomCloud<float>(kSources, 22, moments, -0.5);
    const RgbField x = randomValues(kSources, 23);
    SourceWeights<float> w;
    setWeights(sources, x, w);
    PackedSources<float> packed;
    packRanges(sources, w, kRanges, packed);
    const Index n = packed.cloud.size();
    RgbField first;
    for (Index offset = 0; offset < 16; ++offset) {
      // The packed run behind `offset` leading sources (copies of its
      // first ones), which the run [offset, offset + n) does not read:
      // packRanges itself lays them out
      PackedSources<float> shifted;
      packRanges(packed.cloud, packed.w, Ranges{{0, offset}, {0, n}}, shifted);
      RgbField y = RgbField::Zero(targets.size(), 3);
      gatherRun(targets, 0, targets.size(), shifted.cloud, shifted.w, offset, offset + n, y);
      ASSERT_TRUE(y.allFinite());
      if (offset == 0) {
        first = y;
        ASSERT_GT(first.cwiseAbs().maxCoeff(), 0.0);
      } else {
        EXPECT_TRUE((y.array() == first.array()).all()) << "moments " << moments << ", offset " << offset
                                                        << " floats";
      }
    }
  }
}

}  // namespace
}  // namespace radfmm
