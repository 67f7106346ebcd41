// gatherRanges (methods/fmm_passes.hpp): a list of several ranges, packed
// into one run, gives the sums of its ranges one by one to float's
// rounding, with and without source moments and in mlfmm's order (a cloud
// with moments, then one without, on the same thread); and the packed
// run's sums do not depend on where its arrays lie in memory, so that
// each thread's packed buffer gives the same bits.

#include <gtest/gtest.h>

#include <random>
#include <vector>

#include "methods/fmm_passes.hpp"

namespace radfmm {
namespace {

// n patches in the kernel frame: centres in [-1, 1]^3, random unit
// normals, areas about 1e-3 (A_j / pi); with moments, a small diagonal
// second moment (size 0.01) and no ramp.
template <typename Real>
PointCloud<Real> randomCloud(Index n, unsigned seed, bool moments) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0), area(0.5e-3, 1.5e-3), m(0.5e-4, 1e-4);
  PointCloud<Real> c;
  for (Index j = 0; j < n; ++j) {
    double nx = u(rng), ny = u(rng), nz = u(rng);
    const double norm = std::sqrt(nx * nx + ny * ny + nz * nz) + 1e-12;
    c.x.push_back(static_cast<Real>(u(rng))), c.y.push_back(static_cast<Real>(u(rng)));
    c.z.push_back(static_cast<Real>(u(rng)));
    c.nx.push_back(static_cast<Real>(nx / norm)), c.ny.push_back(static_cast<Real>(ny / norm));
    c.nz.push_back(static_cast<Real>(nz / norm));
    c.areaOverPi.push_back(static_cast<Real>(area(rng)));
    if (moments) {
      const double diag[3] = {m(rng), m(rng), m(rng)};
      const double packed[6] = {diag[0], 0.0, 0.0, diag[1], 0.0, diag[2]};
      for (int k = 0; k < 6; ++k) c.moment[static_cast<size_t>(k)].push_back(static_cast<Real>(packed[k]));
      c.momentInvSize2.push_back(static_cast<Real>(kNoMomentRamp));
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

// Ranges over 4,000 sources, 2,750 of them, longer than kSourceBlock in
// all, with gaps and one range of a single source
const Ranges kRanges = {{0, 700}, {900, 1800}, {1801, 1802}, {2500, 3000}, {3052, 3700}};
constexpr Index kSources = 4000;

TEST(GatherRanges, PackedListMatchesItsRangesOneByOneWithAndWithoutMoments) {
  // Every term is summed once either way, in float partial sums of at most
  // kSourceBlock terms against double: with terms of one sign (the clamped
  // kernel, weights >= 0) a row's relative rounding is at most about 1024
  // float epsilons, 6e-5; a range lost or counted twice moves a row by its
  // share of the list, a fraction of it. Bound: 1e-4 of the largest row.
  const PointCloud<float> targets = randomCloud<float>(300, 11, false);
  const PointCloud<double> targetsD = castCloud<double>(targets);
  for (const bool moments : {true, false}) {  // mlfmm's order: the cloud with moments first
    const PointCloud<float> sources = randomCloud<float>(kSources, 12, moments);
    const RgbField x = (RgbField::Random(kSources, 3).array() * 0.5 + 0.5).matrix();
    SourceWeights<float> w;
    setWeights(sources, x, w);
    const PointCloud<double> sourcesD = castCloud<double>(sources);
    SourceWeights<double> wD;
    setWeights(sourcesD, x, wD);
    // 300 rows: a tile of 256, one of 44, and a node too small to pack
    for (const auto& [r0, r1] : std::vector<std::pair<Index, Index>>{{0, 256}, {256, 300}, {10, 15}}) {
      RgbField y = RgbField::Zero(targets.size(), 3);
      gatherRanges(targets, r0, r1, sources, w, kRanges, y);
      const RgbField expected = rangeByRange(targetsD, r0, r1, sourcesD, wD, kRanges);
      const double scale = expected.cwiseAbs().maxCoeff();
      ASSERT_GT(scale, 0.0);
      EXPECT_LE((y - expected).cwiseAbs().maxCoeff(), 1e-4 * scale)
          << "moments " << moments << ", rows [" << r0 << ", " << r1 << ")";
      EXPECT_EQ(y.topRows(r0).cwiseAbs().sum() + y.bottomRows(targets.size() - r1).cwiseAbs().sum(), 0.0)
          << "rows outside [r0, r1) untouched";
    }
  }
}

TEST(GatherRanges, PackedRunSumsDoNotDependOnTheArraysAlignment) {
  // The packed buffer is each thread's own, so its arrays' addresses differ
  // from thread to thread: a loop that peeled iterations to align its loads
  // would sum each row in another order on another thread, and mlfmm's 1
  // and 2 threads would no longer agree bit for bit. The same run at 16
  // offsets (every float alignment in a 64-byte line) must give the same bits.
  const PointCloud<float> targets = randomCloud<float>(64, 21, false);
  const PointCloud<float> sources = randomCloud<float>(kSources, 22, true);
  const RgbField x = (RgbField::Random(kSources, 3).array() * 0.5 + 0.5).matrix();
  SourceWeights<float> w;
  setWeights(sources, x, w);
  PackedSources<float> packed;
  packRanges(sources, w, kRanges, packed);
  const Index n = packed.cloud.size();
  RgbField first;
  for (Index offset = 0; offset < 16; ++offset) {
    // The packed run behind `offset` leading sources whose weights are 0
    const auto shift = [&](const std::vector<float>& a) {
      std::vector<float> b(static_cast<size_t>(offset), 0.5f);
      b.insert(b.end(), a.begin(), a.end());
      return b;
    };
    PointCloud<float> c;
    c.x = shift(packed.cloud.x), c.y = shift(packed.cloud.y), c.z = shift(packed.cloud.z);
    c.nx = shift(packed.cloud.nx), c.ny = shift(packed.cloud.ny), c.nz = shift(packed.cloud.nz);
    for (size_t k = 0; k < 6; ++k) c.moment[k] = shift(packed.cloud.moment[k]);
    c.momentInvSize2 = shift(packed.cloud.momentInvSize2);
    SourceWeights<float> cw;
    cw.r = shift(packed.w.r), cw.g = shift(packed.w.g), cw.b = shift(packed.w.b);
    RgbField y = RgbField::Zero(targets.size(), 3);
    gatherRun(targets, 0, targets.size(), c, cw, offset, offset + n, y);
    if (offset == 0) {
      first = y;
      ASSERT_GT(first.cwiseAbs().maxCoeff(), 0.0);
    } else {
      EXPECT_EQ((y - first).cwiseAbs().maxCoeff(), 0.0) << "offset " << offset << " floats";
    }
  }
}

}  // namespace
}  // namespace radfmm
