// The in-plane P2P kernel (kernel/p2p_flat.hpp) against the general
// moment-rule kernel (p2pGather4Rule<true>) on sources in each coordinate
// plane with either normal, and mlfmm with and without it on scene B.

#include <fmt/core.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <string>

#include "kernel/p2p.hpp"
#include "kernel/p2p_flat.hpp"
#include "kernel/triangle_quadrature.hpp"
#include "methods/mlfmm.hpp"
#include "scene_fields.hpp"
#include "small_tree_options.hpp"

namespace radfmm {
namespace {

using testing::applyOnce;
using testing::cachedScene;
using testing::testField;

// Sources: small random triangles in the plane x_K = 0.3 with normal
// sign e_K, their centroids, second moments (in-plane: M n = 0) and ramps;
// receivers: random points and normals around the plane, on both sides,
// some near enough for the ramp to act. The two kernels make the same
// terms with fewer products, in another contraction: measured 1.3e-15
// (double) and 6.2e-7 (float) of the largest sum apart; bounds 1e-13 and
// 5e-6 (the float sums of 700 terms of either sign round at about 1e-6).
template <typename Real>
double worstInPlaneDifference() {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  constexpr Index kSources = 700,
                  kReceivers = 4;  // more sources than a vector's width many times over, odd
  double worst = 0.0;
  for (int axis = 0; axis < 3; ++axis) {
    for (const double sign : {1.0, -1.0}) {
      PointCloud<Real> s, t;
      for (auto& m : s.moment) m.resize(kSources);
      for (Index j = 0; j < kSources; ++j) {
        double v[9];
        const double c[3] = {unit(rng), unit(rng), unit(rng)};
        for (int k = 0; k < 3; ++k) {
          for (int d = 0; d < 3; ++d) v[3 * k + d] = d == axis ? 0.3 : c[d] + 0.02 * unit(rng);
        }
        double m[6], trace;
        secondMoment(v, m, trace);
        double centroid[3], normal[3] = {0.0, 0.0, 0.0};
        for (int d = 0; d < 3; ++d) centroid[d] = (v[d] + v[3 + d] + v[6 + d]) / 3.0;
        normal[axis] = sign;
        s.x.push_back(static_cast<Real>(centroid[0])),
            s.y.push_back(static_cast<Real>(centroid[1]));
        s.z.push_back(static_cast<Real>(centroid[2]));
        s.nx.push_back(static_cast<Real>(normal[0])), s.ny.push_back(static_cast<Real>(normal[1]));
        s.nz.push_back(static_cast<Real>(normal[2]));
        for (size_t e = 0; e < 6; ++e)
          s.moment[e][static_cast<size_t>(j)] = static_cast<Real>(m[e]);
        s.momentInvSize2.push_back(static_cast<Real>(1.0 / (0.05 * 0.05)));
      }
      SourceWeights<Real> w;
      for (Index j = 0; j < kSources; ++j) {
        w.r.push_back(static_cast<Real>(0.5 + 0.5 * unit(rng)));
        w.g.push_back(static_cast<Real>(0.5 + 0.5 * unit(rng)));
        w.b.push_back(static_cast<Real>(0.5 + 0.5 * unit(rng)));
      }
      for (Index i = 0; i < kReceivers; ++i) {
        double p[3] = {unit(rng), unit(rng), unit(rng)};
        p[axis] =
            0.3 + (i % 2 == 0 ? 1.0 : -1.0) * (i < 2 ? 0.03 : 0.6);  // near and far, both sides
        double n[3] = {unit(rng), unit(rng), unit(rng)};
        const double len = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
        t.x.push_back(static_cast<Real>(p[0])), t.y.push_back(static_cast<Real>(p[1]));
        t.z.push_back(static_cast<Real>(p[2]));
        t.nx.push_back(static_cast<Real>(n[0] / len)),
            t.ny.push_back(static_cast<Real>(n[1] / len));
        t.nz.push_back(static_cast<Real>(n[2] / len));
      }
      const Index rows[kGatherRows] = {0, 1, 2, 3};
      Real general[kGatherRows][3], inPlane[kGatherRows][3];
      p2pGather4Rule<true>(t, rows, s, w, 0, kSources, general);
      p2pGather4Of(SourcePlane{axis, sign}, t, rows, s, w, 0, kSources, inPlane);
      double scale = 0.0, diff = 0.0;
      for (int k = 0; k < kGatherRows; ++k) {
        for (int c = 0; c < 3; ++c) {
          scale = std::max(scale, std::abs(static_cast<double>(general[k][c])));
          diff = std::max(diff, std::abs(static_cast<double>(general[k][c]) -
                                         static_cast<double>(inPlane[k][c])));
        }
      }
      EXPECT_GT(scale, 0.0) << "axis " << axis << ": no receiver faces the sources";
      worst = std::max(worst, diff / scale);
    }
  }
  return worst;
}

TEST(InPlaneP2p, MatchesTheGeneralMomentKernelInEachPlane) {
  const double d = worstInPlaneDifference<double>(), f = worstInPlaneDifference<float>();
  RecordProperty("worst_double", fmt::format("{:.3g}", d));
  RecordProperty("worst_float", fmt::format("{:.3g}", f));
  EXPECT_LT(d, 1e-13);
  EXPECT_LT(f, 5e-6);
}

TEST(InPlaneP2p, MlfmmWithAndWithoutOnSceneB) {
  // Scene B at 3000, every pair under the moment rule, leaves of 64: the
  // walls but the bilinear one are flat leaves. The in-plane kernel drops
  // the walls' normals' and moments' rounding noise (about 1e-16 of the
  // coordinates) and sums in another order: measured 2.0e-15 (double) and
  // 1.9e-7 (float) relative apart; bounds 1e-12 and 2e-6.
  const Patches& p = cachedScene("b.json", 3000).patches;
  const RgbField x = testField(p.size());
  for (const Precision precision : {Precision::Double, Precision::Float}) {
    const bool isDouble = precision == Precision::Double;
    SCOPED_TRACE(isDouble ? "double" : "float");
    MlfmmOptions o = testing::smallTree(64);
    o.sourceMoments = true;
    auto with = makeMlfmm(p, o, precision);
    o.inPlaneP2p = false;
    auto without = makeMlfmm(p, o, precision);
    EXPECT_GT(with->parameters()["lists"]["direct_p2p_entries_in_plane"].get<Index>(), 0);
    EXPECT_EQ(without->parameters()["lists"]["direct_p2p_entries_in_plane"].get<Index>(), 0);
    const RgbField y = applyOnce(*with, x), y0 = applyOnce(*without, x);
    const double rel = (y - y0).cwiseAbs().maxCoeff() / y0.cwiseAbs().maxCoeff();
    RecordProperty(isDouble ? "rel_double" : "rel_float", fmt::format("{:.3g}", rel));
    EXPECT_LT(rel, isDouble ? 1e-12 : 2e-6);
  }
}

}  // namespace
}  // namespace radfmm
