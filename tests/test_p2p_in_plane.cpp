// The in-plane P2P kernel (kernel/p2p_in_plane.hpp) against the general
// moment-rule kernel (p2pGather4Rule<true>) on sources in each coordinate
// plane with either normal, and mlfmm with and without it on scene B.

#include <fmt/core.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <string>

#include "kernel/p2p.hpp"
#include "kernel/p2p_in_plane.hpp"
#include "kernel/triangle_quadrature.hpp"
#include "methods/in_plane_lists.hpp"
#include "methods/make_operator.hpp"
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

TEST(InPlaneP2p, SplitByPlaneRoutesOnlyAxisNormalFlatLeavesAndKeepsEveryEntryOnce) {
  // Five nodes: flat on z with +z, flat on x with -x, flat on y by its
  // coordinates but tilted 1e-3 (a leaf of one tilted patch), not flat,
  // flat on z with -z; each of three targets lists some of them.
  FlatLeaves flat;
  flat.axis = {2, 0, 1, -1, 2};
  flat.xi = {0.1, -0.2, 0.3, 0.0, 0.4};
  PlanarNodes planar;
  planar.planar = {1, 1, 1, 0, 1};
  planar.normal = {Vec3(0, 0, 1), Vec3(-1, 0, 0), Vec3(1e-3, std::sqrt(1.0 - 1e-6), 0),
                   Vec3(0, 0, 0), Vec3(0, 0, -1)};
  InteractionList list;
  list.source = {4, 0, 2, 1, 3, 0, 4, 3, 2, 1};
  list.begin = {0, 5, 5, 10};  // targets 0 and 2 list five each, target 1 none
  const InPlaneLists split = splitByPlane(list, flat, planar);
  ASSERT_EQ(split.planes.size(), 3u);
  // Kinds in order: (x, -), (z, +), (z, -)
  EXPECT_EQ(split.planes[0].plane.axis, 0);
  EXPECT_EQ(split.planes[0].plane.sign, -1.0);
  EXPECT_EQ(split.planes[1].plane.axis, 2);
  EXPECT_EQ(split.planes[1].plane.sign, 1.0);
  EXPECT_EQ(split.planes[2].plane.axis, 2);
  EXPECT_EQ(split.planes[2].plane.sign, -1.0);
  EXPECT_EQ(std::vector<int>(split.general.of(0).begin(), split.general.of(0).end()),
            (std::vector<int>{2, 3}));
  EXPECT_EQ(std::vector<int>(split.general.of(2).begin(), split.general.of(2).end()),
            (std::vector<int>{3, 2}));
  for (int t = 0; t < 3; ++t) {
    std::vector<int> all(split.general.of(t).begin(), split.general.of(t).end());
    for (const InPlaneList& l : split.planes)
      all.insert(all.end(), l.list.of(t).begin(), l.list.of(t).end());
    std::vector<int> original(list.of(t).begin(), list.of(t).end());
    std::sort(all.begin(), all.end());
    std::sort(original.begin(), original.end());
    EXPECT_EQ(all, original) << "target " << t;
  }
  EXPECT_EQ(std::vector<int>(split.planes[2].list.of(2).begin(), split.planes[2].list.of(2).end()),
            (std::vector<int>{4}));
}

TEST(InPlaneP2p, AndZeroChunksOnTheBandCarriedPath) {
  // mlfmm as makeOperator makes it under the default rule (the band
  // carried: moment P2P inside every source's band edge, Eq. (2) beyond),
  // with and without the in-plane kernel on B and the zero chunks on A, at
  // 3000 with leaves of 64. The sums' order and the normals' tolerance
  // only: measured at most 2.6e-15 (double) and 2.2e-7 (float) relative
  // apart; bounds 1e-12 and 2e-6.
  for (const char* file : {"b.json", "a.json"}) {
    const bool b = std::string(file) == "b.json";
    const Patches& p = cachedScene(file, 3000).patches;
    const RgbField x = testField(p.size());
    for (const Precision precision : {Precision::Double, Precision::Float}) {
      const bool isDouble = precision == Precision::Double;
      SCOPED_TRACE(std::string(file) + (isDouble ? ", double" : ", float"));
      MethodOptions o;
      o.method = "mlfmm";
      o.precision = precision;
      o.mlfmm = testing::smallTree(64);
      auto with = makeOperator(o, p);
      (b ? o.mlfmm.inPlaneP2p : o.mlfmm.zeroChunks) = false;
      auto without = makeOperator(o, p);
      const auto pw = with->parameters();
      ASSERT_TRUE(pw["band_carried"].get<bool>());
      EXPECT_GT(pw["lists"]["direct_p2p_entries_point"].get<Index>(), 0);
      EXPECT_GT(b ? pw["lists"]["direct_p2p_entries_in_plane"].get<Index>()
                  : pw["zero_chunks"]["patch_pairs"].get<Index>(),
                0);
      const RgbField y = applyOnce(*with, x), y0 = applyOnce(*without, x);
      const double rel = (y - y0).cwiseAbs().maxCoeff() / y0.cwiseAbs().maxCoeff();
      RecordProperty(std::string(b ? "b" : "a") + (isDouble ? "_rel_double" : "_rel_float"),
                     fmt::format("{:.3g}", rel));
      EXPECT_LT(rel, isDouble ? 1e-12 : 2e-6);
    }
  }
}

}  // namespace
}  // namespace radfmm
