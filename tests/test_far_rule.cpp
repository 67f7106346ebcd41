// --far-rule moment (methods/form_factor_rule.hpp, FarRule::Moment): the
// moment rule for every pair beyond the moment radius, no band edge. The
// ladder: the Chebyshev weights' derivatives that mlfmm's moment P2M needs;
// the pair loops against the scalar moment rule; direct (moment base, band
// to the moment radius, C) against the scalar rule pair by pair; mlfmm
// (moment P2P and P2M) against direct with the same rule.

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <span>
#include <vector>

#include "kernel/p2p.hpp"
#include "kernel/polygon_form_factor.hpp"
#include "kernel/triangle_quadrature.hpp"
#include "methods/chebyshev.hpp"
#include "methods/direct.hpp"
#include "methods/make_operator.hpp"
#include "methods/mlfmm.hpp"
#include "methods/near_field_correction.hpp"
#include "methods/near_rule.hpp"
#include "scene/random_patches.hpp"
#include "scene/generate.hpp"
#include "scene/scene_file.hpp"
#include "scene_fields.hpp"
#include "small_tree_options.hpp"

namespace radfmm {
namespace {

using testing::applyOnce;
using testing::testField;

double maxAbs(const RgbField& a, const RgbField& b) { return (a - b).cwiseAbs().maxCoeff(); }

FormFactorOptions momentRule(double nearTol = kDefaultNearTol) {
  FormFactorOptions o;
  o.nearTol = nearTol;
  o.farRule = FarRule::Moment;
  return o;
}

// Patch j's triangle in the kernel frame (9 numbers)
void frameTriangle(const Patches& p, const KernelFrame& frame, Index j, double v[9]) {
  for (int k = 0; k < 3; ++k) {
    const Vec3 q = frame.fromWorld(Vec3(p.vertices(j, 3 * k), p.vertices(j, 3 * k + 1), p.vertices(j, 3 * k + 2)));
    for (int d = 0; d < 3; ++d) v[3 * k + d] = q[d];
  }
}

TEST(Chebyshev, DerivativesOfTheWeightsAreThoseOfTheInterpolant) {
  // sum_m S'(x_m, x) f(x_m) = f'(x) and the same for f'' whenever deg f < p
  // (the interpolant is f itself): exact up to rounding, 1e-11 (the
  // second derivatives of degree-9 monomials reach 72, rounding 1e-14 of that).
  for (int p : {1, 3, 5, 8, 10}) {
    const ChebyshevBasis basis(p);
    std::vector<double> w(static_cast<size_t>(p)), d(w.size()), dd(w.size()), plain(w.size());
    for (double x : {-1.0, -0.37, 0.0, 0.81, 1.0}) {
      basis.weightsAndDerivatives(x, w.data(), d.data(), dd.data());
      basis.weights(x, plain.data());
      for (int degree = 0; degree < p; ++degree) {
        double f = 0, df = 0, ddf = 0;
        for (int m = 0; m < p; ++m) {
          const double xm = std::pow(basis.nodes()[static_cast<size_t>(m)], degree);
          f += w[static_cast<size_t>(m)] * xm;
          df += d[static_cast<size_t>(m)] * xm;
          ddf += dd[static_cast<size_t>(m)] * xm;
          EXPECT_EQ(w[static_cast<size_t>(m)], plain[static_cast<size_t>(m)]) << "the same weights as weights()";
        }
        EXPECT_NEAR(f, std::pow(x, degree), 1e-12) << "p " << p << " degree " << degree;
        const double exactD = degree >= 1 ? degree * std::pow(x, degree - 1) : 0.0;
        const double exactDD = degree >= 2 ? degree * (degree - 1) * std::pow(x, degree - 2) : 0.0;
        EXPECT_NEAR(df, exactD, 1e-11) << "p " << p << " degree " << degree;
        EXPECT_NEAR(ddf, exactDD, 1e-11) << "p " << p << " degree " << degree;
      }
    }
  }
}

// The cube's weights with a moment applied to a cubic reproduce f + m : Hess f
// at the point (interpolation is exact for degree < p, so to rounding:
// 1e-12 on values of order 1), in float to float rounding (1e-5).
TEST(Chebyshev, CubeWeightsWithAMomentApplyTheHessian) {
  const auto f = [](const double* x) { return x[0] * x[0] * x[1] + x[1] * x[2] * x[2] + x[0] * x[2] + 0.5 * x[1] * x[1] * x[2] + 3.0; };
  const auto rule = [&](const double* x, const double* m) {
    const double fxx = 2 * x[1], fyy = x[2], fzz = 2 * x[1], fxy = 2 * x[0], fxz = 1, fyz = 2 * x[2] + x[1];
    return f(x) + m[0] * fxx + m[3] * fyy + m[5] * fzz + 2 * (m[1] * fxy + m[2] * fxz + m[4] * fyz);
  };
  for (int p : {4, 5, 7}) {
    const ChebyshevBasis basis(p);
    const double xi[3] = {0.31, -0.72, 0.05}, m[6] = {0.02, -0.011, 0.004, 0.03, 0.007, -0.015};
    const float xif[3] = {0.31f, -0.72f, 0.05f}, mf[6] = {0.02f, -0.011f, 0.004f, 0.03f, 0.007f, -0.015f};
    std::vector<double> w(static_cast<size_t>(basis.points()));
    std::vector<float> wf(w.size());
    basis.cubeWeights(xi, m, w.data());
    basis.cubeWeights(xif, mf, wf.data());
    double sum = 0, sumf = 0, plain = 0;
    std::vector<double> wp(w.size());
    basis.cubeWeights(xi, static_cast<const double*>(nullptr), wp.data());
    for (int a = 0; a < basis.points(); ++a) {
      const double x[3] = {basis.unit(a, 0), basis.unit(a, 1), basis.unit(a, 2)};
      sum += w[static_cast<size_t>(a)] * f(x);
      sumf += static_cast<double>(wf[static_cast<size_t>(a)]) * f(x);
      plain += wp[static_cast<size_t>(a)] * f(x);
    }
    EXPECT_NEAR(sum, rule(xi, m), 1e-12) << "p " << p;
    EXPECT_NEAR(sumf, rule(xi, m), 1e-5) << "p " << p;
    EXPECT_NEAR(plain, f(xi), 1e-12) << "p " << p << ": no moment, the interpolant";
  }
}

TEST(FarRule, PairLoopsTakeTheMomentRuleWhereTheSourcesHaveMoments) {
  // p2pGather and p2pGather4 over a cloud with second moments against the
  // scalar moment rule (momentFormFactor) of every pair, in double: the
  // same sum to 1e-12 of the row (order of summation only). 300 random
  // triangles of size 0.05 in a unit box: many pairs within a few sizes,
  // where the moment term is a large share.
  const Patches p = randomPatches(300, 11, 0.05);
  const KernelFrame frame = kernelFrame(p);
  PointCloud<double> cloud = makePointCloud<double>(p, frame);
  setSecondMoments(cloud, p, frame);
  const RgbField x = testField(p.size());
  SourceWeights<double> w;
  setWeights(cloud, x, w);
  double largestShare = 0.0;  // of the moment term in a row
  for (Index i0 = 0; i0 + 4 <= p.size(); i0 += 37) {
    const Index rows[4] = {i0, i0 + 1, i0 + 2, i0 + 3};
    double four[4][3];
    p2pGather4(cloud, rows, cloud, w, 0, cloud.size(), four);
    for (int k = 0; k < 4; ++k) {
      const auto i = static_cast<size_t>(rows[k]);
      const double ci[3] = {cloud.x[i], cloud.y[i], cloud.z[i]}, ni[3] = {cloud.nx[i], cloud.ny[i], cloud.nz[i]};
      double reference[3] = {0, 0, 0}, point[3] = {0, 0, 0};
      for (Index j = 0; j < p.size(); ++j) {
        if (j == rows[k]) continue;  // coincident: 0 in the loops
        double v[9];
        frameTriangle(p, frame, j, v);
        const auto u = static_cast<size_t>(j);
        const double nj[3] = {cloud.nx[u], cloud.ny[u], cloud.nz[u]}, cj[3] = {cloud.x[u], cloud.y[u], cloud.z[u]};
        const double area = frame.areaFromWorld(p.area(j));
        const double f = momentFormFactor(ci, ni, v, nj, area), f0 = pointFormFactor(ci, ni, cj, nj, area);
        for (int c = 0; c < 3; ++c) reference[c] += f * x(j, c), point[c] += f0 * x(j, c);
      }
      double one[3];
      p2pGather(ci[0], ci[1], ci[2], ni[0], ni[1], ni[2], cloud, w, 0, cloud.size(), one);
      for (int c = 0; c < 3; ++c) {
        EXPECT_NEAR(four[k][c], reference[c], 1e-12 * std::abs(reference[c]) + 1e-15) << "row " << rows[k];
        EXPECT_NEAR(one[c], reference[c], 1e-12 * std::abs(reference[c]) + 1e-15) << "row " << rows[k];
        if (reference[c] > 0) largestShare = std::max(largestShare, std::abs(reference[c] - point[c]) / reference[c]);
      }
    }
  }
  // The moment term is not negligible here, so the comparison can fail
  EXPECT_GT(largestShare, 1e-3);
}

TEST(FarRule, PairLoopsRampTheMomentTermBySize) {
  // With setMomentRamp the loops weight each pair's moment term by
  // momentRamp(r^2 / size_j^2) (0 inside half a size, 1 beyond one): the
  // scalar point + ramp * moment term of every pair to 1e-12 of the row, in
  // double, on the same random triangles as above (some pairs within a
  // size), through p2pGather and p2pGather4. Without the ramp in the
  // reference the rows differ by more than 1e-6 of the row somewhere
  // (asserted), so the test sees the ramp.
  const Patches p = randomPatches(300, 11, 0.05);
  const KernelFrame frame = kernelFrame(p);
  PointCloud<double> cloud = makePointCloud<double>(p, frame);
  setSecondMoments(cloud, p, frame);
  const Eigen::VectorXd sizes = triangleSizes(p) / frame.scale;
  setMomentRamp(cloud, std::span<const double>(sizes.data(), static_cast<size_t>(sizes.size())));
  const RgbField x = testField(p.size());
  SourceWeights<double> w;
  setWeights(cloud, x, w);
  double largestRampEffect = 0.0;
  for (Index i = 0; i + 3 < p.size(); i += 7) {
    const auto u = static_cast<size_t>(i);
    const double ci[3] = {cloud.x[u], cloud.y[u], cloud.z[u]}, ni[3] = {cloud.nx[u], cloud.ny[u], cloud.nz[u]};
    double ramped[3] = {0, 0, 0}, unramped[3] = {0, 0, 0};
    for (Index j = 0; j < p.size(); ++j) {
      if (j == i) continue;
      double v[9];
      frameTriangle(p, frame, j, v);
      const auto k = static_cast<size_t>(j);
      const double nj[3] = {cloud.nx[k], cloud.ny[k], cloud.nz[k]}, cj[3] = {cloud.x[k], cloud.y[k], cloud.z[k]};
      const double area = frame.areaFromWorld(p.area(j));
      const double f0 = pointFormFactor(ci, ni, cj, nj, area), fm = momentFormFactor(ci, ni, v, nj, area);
      const double r2 = (cj[0] - ci[0]) * (cj[0] - ci[0]) + (cj[1] - ci[1]) * (cj[1] - ci[1]) + (cj[2] - ci[2]) * (cj[2] - ci[2]);
      const double ramp = momentRamp(r2 / (sizes(j) * sizes(j)));
      for (int c = 0; c < 3; ++c) ramped[c] += (f0 + ramp * (fm - f0)) * x(j, c), unramped[c] += fm * x(j, c);
    }
    double out[3], four[4][3];
    p2pGather(ci[0], ci[1], ci[2], ni[0], ni[1], ni[2], cloud, w, 0, cloud.size(), out);
    // The four-row loop (mlfmm's and direct's gathers), row i first
    const Index rows4[4] = {i, i + 1, i + 2, i + 3};
    p2pGather4(cloud, rows4, cloud, w, 0, cloud.size(), four);
    for (int c = 0; c < 3; ++c) {
      EXPECT_NEAR(out[c], ramped[c], 1e-12 * std::abs(ramped[c]) + 1e-15) << "row " << i;
      EXPECT_NEAR(four[0][c], ramped[c], 1e-12 * std::abs(ramped[c]) + 1e-15) << "row " << i << ", four rows";
      if (ramped[c] > 0) largestRampEffect = std::max(largestRampEffect, std::abs(unramped[c] - ramped[c]) / ramped[c]);
    }
  }
  EXPECT_GT(largestRampEffect, 1e-6);
}

TEST(FarRule, TheRampEndsInsideTheExactRadius) {
  // Every pair whose moment term is ramped (closer than kMomentRampOuter
  // sizes) must be one C replaces by the exact rule (closer than the exact
  // radius, at least kMinExactRadius sizes), so that the ramp changes the
  // base and never the rule.
  EXPECT_LT(kMomentRampOuter, kMinExactRadius);
  EXPECT_LT(kMomentRampInner, kMomentRampOuter);
  for (double eps : {1e-1, 1e-2, 1e-3, 1e-5}) {
    FormFactorOptions o;
    o.nearTol = eps;
    EXPECT_GE(nearRadii(o).exact, kMinExactRadius) << "near-tol " << eps;
  }
}

TEST(FarRule, StackedSurfacesKeepFloatPrecision) {
  // Two facing unit plates 1e-3 apart (centres far closer than the
  // triangles' size, about 0.064 at this N): the moment term of their
  // pairs would be about (size / gap)^2 = 4,000 times the pair's factor,
  // all lost in float. With
  // the ramp, mlfmm's carried band and direct under --far-rule moment in
  // float are within the point base's float error of the double
  // reference. Measured at N = 2,000 (max abs over 200 sampled receivers,
  // x in [0.2, 1]): carried band 1.0e-4, direct moment 8.3e-5, --band sum
  // 9.0e-5; without the ramp (momentRamp 1 everywhere) 1.2e-2 for both.
  // Asserted: at most 3x sum's and 2e-4.
  const Patches p = generateScene(parseScene(R"({"format": "radfmm-scene", "version": 1, "shapes": [
      {"type": "quad", "reflectance": [0.5, 0.5, 0.5], "emission": [1, 1, 1],
       "corners": [[0,0,0], [1,0,0], [1,1,0], [0,1,0]]},
      {"type": "quad", "reflectance": [0.5, 0.5, 0.5],
       "corners": [[0,0,0.001], [0,1,0.001], [1,1,0.001], [1,0,0.001]]}]})",
                                              "stacked", "."),
                                   2000)
                          .patches;
  const RgbField x = testField(p.size());
  std::vector<Index> rows;
  for (Index i = 0; i < p.size(); i += 10) rows.push_back(i);
  const auto worst = [&](const MethodOptions& o) {
    const RgbField y = applyOnce(*makeOperator(o, p), x);
    const RgbField reference = directGatherRows(p, rows, x, o.formFactor);
    double e = 0.0;
    for (size_t k = 0; k < rows.size(); ++k) {
      e = std::max(e, (y.row(rows[k]) - reference.row(static_cast<Index>(k))).cwiseAbs().maxCoeff());
    }
    return e;
  };
  MethodOptions o;
  o.method = "mlfmm";
  o.mlfmm.band = BandModel::Sum;
  const double sum = worst(o);
  o.mlfmm.band = BandModel::Carry;
  const double carried = worst(o);
  o.method = "direct";
  o.formFactor.farRule = FarRule::Moment;
  const double direct = worst(o);
  std::cout << "max abs: sum " << sum << ", carried " << carried << ", direct moment " << direct << "\n";
  EXPECT_LT(carried, std::max(3.0 * sum, 1e-6));
  EXPECT_LT(direct, std::max(3.0 * sum, 1e-6));
  EXPECT_LT(carried, 2e-4);
  EXPECT_LT(direct, 2e-4);
}

TEST(FarRule, DirectIsTheRulePairByPair) {
  // The direct operator under --far-rule moment (moment rule for every pair,
  // the band's 6- and 4-point rules minus it inside the moment radius, C
  // exact minus the 6-point rule inside the exact radius) against
  // NearRule::formFactor summed pair by pair in double, at sampled receivers
  // of a closed cube with a sphere inside (planar and curved blocks): the
  // same sum to 1e-11 of the row (double; the pairs' rules are the same, so
  // only rounding differs), at the default tolerance and at 1e-3 (where
  // each rule's radius moves out). directGatherRows, the sampled errors'
  // reference, must agree too. A pair's exact side is decided as C's search
  // does, |c_i - c_j| < exact * size_j in world units.
  const Patches p = testing::cubeWithSphere(3000);
  const RgbField x = testField(p.size());
  const KernelFrame frame = kernelFrame(p);
  const Eigen::VectorXd size = triangleSizes(p);
  std::vector<Index> rows;
  for (Index i = 0; i < p.size(); i += 61) rows.push_back(i);
  for (double eps : {kDefaultNearTol, 1e-3}) {
    SCOPED_TRACE(::testing::Message() << "near-tol " << eps);
    MethodOptions o;
    o.precision = Precision::Double;
    o.formFactor = momentRule(eps);
    const RgbField y = applyOnce(*makeOperator(o, p), x);
    const RgbField sampled = directGatherRows(p, rows, x, o.formFactor);
    const NearRule rule(o.formFactor);
    ASSERT_TRUE(rule.momentFar);
    for (size_t k = 0; k < rows.size(); ++k) {
      const Index i = rows[k];
      const Vec3 ci = frame.fromWorld(p.centre.row(i).transpose());
      const double xi[3] = {ci[0], ci[1], ci[2]}, ni[3] = {p.normal(i, 0), p.normal(i, 1), p.normal(i, 2)};
      Eigen::RowVector3d reference = Eigen::RowVector3d::Zero();
      for (Index j = 0; j < p.size(); ++j) {
        if (j == i) continue;
        double v[9];
        frameTriangle(p, frame, j, v);
        const Vec3 cj = frame.fromWorld(p.centre.row(j).transpose());
        const double c[3] = {cj[0], cj[1], cj[2]}, nj[3] = {p.normal(j, 0), p.normal(j, 1), p.normal(j, 2)};
        const double reach = rule.radii.exact * size(j);
        const bool exactPair = (p.centre.row(j) - p.centre.row(i)).squaredNorm() < reach * reach;
        reference += rule.formFactor(xi, ni, v, c, nj, frame.areaFromWorld(p.area(j)),
                                     size(j) / frame.scale, exactPair) *
                     x.row(j);
      }
      const double scale = reference.cwiseAbs().maxCoeff();
      EXPECT_LT((y.row(i) - reference).cwiseAbs().maxCoeff(), 1e-11 * scale) << "row " << i;
      EXPECT_LT((sampled.row(static_cast<Index>(k)) - reference).cwiseAbs().maxCoeff(), 1e-11 * scale)
          << "row " << i;
    }
  }
}

TEST(FarRule, MomentRuleDiffersFromTheEdgeByLittle) {
  // The two far rules differ only beyond the band's edge (where one takes
  // Eq. (2), the other the moment rule; DirectIsTheRulePairByPair checks
  // each pair's rule): on scene B at N = 3,000 the rows move by a measured
  // 3.0e-4 of the largest row at most (asserted: between 1e-5 and 1e-3, so
  // both that the rules differ and that the difference is of the size of
  // the point rule's error beyond the edge).
  const Patches& p = testing::cachedScene("b.json", 3000).patches;
  const RgbField x = testField(p.size());
  MethodOptions o;
  o.precision = Precision::Double;
  const RgbField edge = applyOnce(*makeOperator(o, p), x);
  o.formFactor = momentRule();
  const RgbField moment = applyOnce(*makeOperator(o, p), x);
  const double rel = maxAbs(moment, edge) / edge.cwiseAbs().maxCoeff();
  RecordProperty("max_rel", std::to_string(rel));
  std::cout << "max rel " << rel << "\n";
  EXPECT_GT(rel, 1e-5);
  EXPECT_LT(rel, 1e-3);
}

struct SceneCase {
  const char* file;
  double minFarShare, maxRel;
};

TEST(FarRule, MlfmmCarriesTheMomentRuleInItsFarField) {
  // mlfmm with source moments (moment P2P, moment P2M, no P2L) against
  // direct with the moment rule for every pair, both without the near
  // field, in double, order 5, leaf size 16, every facing separated pair
  // through the far field. Measured max |y - direct| / max |y|: B 1.2e-5,
  // A 8.0e-6 (the point rule's far field against direct: 1.1e-5 and 9.0e-6,
  // test_mlfmm.cpp); with P2M's moment term left out, 8.4e-4 (B) and 1.2e-4
  // (A), so the bounds (2.5e-5 and 2e-5, test_mlfmm's) fail when the far
  // field drops it.
  const SceneCase cases[] = {{"b.json", 0.5, 2.5e-5}, {"a.json", 0.02, 2e-5}};
  for (const SceneCase& c : cases) {
    SCOPED_TRACE(c.file);
    const Patches& p = testing::cachedScene(c.file, 3000).patches;
    const RgbField x = testField(p.size());
    const RgbField direct = applyOnce(*makeDirectOperator(p, Precision::Double, {}, /*moments=*/true), x);
    MlfmmOptions o = testing::smallTree(16);
    o.order = 5;
    o.sourceMoments = true;
    auto op = makeMlfmm(p, o, Precision::Double);
    const RgbField y = applyOnce(*op, x);
    const auto params = op->parameters();
    EXPECT_GT(params["pair_shares"]["facing_far_field"].get<double>(), c.minFarShare);
    EXPECT_GT(params["lists"]["far_m2l_entries"].get<Index>(), 0);
    EXPECT_EQ(params["lists"]["far_p2l_entries"].get<Index>(), 0) << "no P2L with source moments";
    const double rel = maxAbs(y, direct) / direct.cwiseAbs().maxCoeff();
    RecordProperty(std::string("max_rel_") + c.file, std::to_string(rel));
    std::cout << c.file << ": max rel " << rel << "\n";
    EXPECT_LT(rel, c.maxRel);
  }
}

TEST(FarRule, MlfmmWithTheNearFieldMatchesTheSampledReference) {
  // The whole operator as the CLI makes it (mlfmm, float, its defaults,
  // --far-rule moment) against directGatherRows at sampled receivers, scene
  // B at N = 5,000: measured max abs 1.0e-6 for x in [0.2, 1] (float, order
  // 5, the defaults of bf83230: leaves of 256, M2L per offset; 3.7e-6 at
  // the first defaults); asserted 2e-5. It checks the wiring (makeOperator gives mlfmm its
  // moments, the band ends at the moment radius): at this N and leaf size
  // the far field is too small a share for it to see P2M's term (1.2e-5
  // without it), which MlfmmCarriesTheMomentRuleInItsFarField checks.
  const Patches& p = testing::cachedScene("b.json", 5000).patches;
  const RgbField x = testField(p.size());
  MethodOptions o;
  o.method = "mlfmm";
  o.formFactor = momentRule();
  const RgbField y = applyOnce(*makeOperator(o, p), x);
  std::vector<Index> rows;
  for (Index i = 0; i < p.size(); i += 23) rows.push_back(i);
  const RgbField reference = directGatherRows(p, rows, x, o.formFactor);
  double worst = 0.0;
  for (size_t k = 0; k < rows.size(); ++k) {
    worst = std::max(worst, (y.row(rows[k]) - reference.row(static_cast<Index>(k))).cwiseAbs().maxCoeff());
  }
  RecordProperty("max_abs", std::to_string(worst));
  std::cout << "max abs " << worst << "\n";
  EXPECT_LT(worst, 2e-5);
}

}  // namespace
}  // namespace radfmm
