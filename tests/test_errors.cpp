// The error metrics of analysis/errors.hpp on known differences, and the
// sampled one-apply error against the full direct result it stands in for.

#include <gtest/gtest.h>

#include "analysis/errors.hpp"
#include "analysis/sampled_error.hpp"
#include "methods/make_operator.hpp"
#include "scene/random_patches.hpp"

namespace radfmm {
namespace {

TEST(ErrorMetrics, KnownDifference) {
  // Reference: R*_ic = 1 + i, every channel. Result: patch 1 off by +0.3 in
  // r and -0.1 in g, patch 3 off by +0.2 in b. By errors.hpp's definition
  // (no area weights, means over 3N entries for "all"): exact up to the
  // rounding of a few additions, 1e-15 relative.
  const Index n = 4;
  RgbField reference(n, 3);
  for (Index i = 0; i < n; ++i) reference.row(i).setConstant(1.0 + static_cast<double>(i));
  RgbField result = reference;
  result(1, 0) += 0.3;
  result(1, 1) -= 0.1;
  result(3, 2) += 0.2;
  const ErrorReport e = compareRadiosity(result, reference);
  constexpr double kTol = 1e-15;
  EXPECT_EQ(e.patches, n);
  EXPECT_NEAR(e.all.maxAbs, 0.3, kTol);
  EXPECT_NEAR(e.all.meanAbs, (0.3 + 0.1 + 0.2) / 12.0, kTol);
  // |R*|^2 = 3 (1 + 4 + 9 + 16) = 90; |R - R*|^2 = 0.09 + 0.01 + 0.04
  EXPECT_NEAR(e.all.relL2, std::sqrt(0.14 / 90.0), kTol);
  EXPECT_NEAR(e.channel[0].maxAbs, 0.3, kTol);
  EXPECT_NEAR(e.channel[0].meanAbs, 0.3 / 4.0, kTol);
  EXPECT_NEAR(e.channel[1].meanAbs, 0.1 / 4.0, kTol);
  EXPECT_NEAR(e.channel[2].maxAbs, 0.2, kTol);
  // |R*_b|^2 = 30
  EXPECT_NEAR(e.channel[2].relL2, 0.2 / std::sqrt(30.0), kTol);
  // The sign of a difference does not matter; the reference's norm does.
  const ErrorReport swapped = compareRadiosity(reference, result);
  EXPECT_NEAR(swapped.all.maxAbs, 0.3, kTol);
  EXPECT_NEAR(swapped.all.meanAbs, e.all.meanAbs, kTol);
  EXPECT_NE(swapped.all.relL2, e.all.relL2);
}

TEST(ErrorMetrics, ZeroReference) {
  const RgbField zero = RgbField::Zero(3, 3);
  EXPECT_EQ(compareRadiosity(zero, zero).all.relL2, 0.0);
  RgbField one = zero;
  one(0, 0) = 1.0;
  EXPECT_TRUE(std::isinf(compareRadiosity(one, zero).all.relL2));
}

// The sampled apply error is the full error at a subset of receivers: with
// every receiver sampled it is the error of the whole apply against the
// direct sum; with half, its largest error is at most the full largest and
// the count is right. SLFMM, K = 4, P = 8, point rule, double: boxes of
// ~47 patches, more than M = 32, so the fits are not exact and the error is
// real (asserted non-zero) and the comparison means something.
TEST(SampledApplyError, AgreesWithTheFullDirectResult) {
  const Patches p = randomPatches(3000, 7, 0.02);
  RgbField x = RgbField::Ones(p.size(), 3);
  x.col(1) *= 0.5;
  MethodOptions fast;
  fast.method = "slfmm";
  fast.precision = Precision::Double;
  fast.box.boxes = 4;
  fast.box.surfaces.proxies = 8;
  fast.box.surfaces.checks = 32;
  fast.formFactor = {FormFactorRule::Point, 0.0};
  MethodOptions direct = fast;
  direct.method = "direct";
  auto op = makeOperator(fast, p);
  auto reference = makeOperator(direct, p);
  RgbField y, yRef;
  op->apply(x, y);
  reference->apply(x, yRef);
  const ErrorReport full = compareRadiosity(y, yRef);
  ASSERT_GT(full.all.maxAbs, 1e-8 * yRef.cwiseAbs().maxCoeff()) << "no error to compare";

  const ErrorReport all = sampledApplyError(*op, p, x, p.size(), fast.formFactor);
  EXPECT_EQ(all.patches, p.size());
  // The same sums in a different order: 1e-12 of the values
  const double tol = 1e-12 * yRef.cwiseAbs().maxCoeff();
  EXPECT_NEAR(all.all.maxAbs, full.all.maxAbs, tol);
  EXPECT_NEAR(all.all.meanAbs, full.all.meanAbs, tol);
  EXPECT_NEAR(all.all.relL2, full.all.relL2, 1e-9 * full.all.relL2);

  const ErrorReport half = sampledApplyError(*op, p, x, p.size() / 2, fast.formFactor);
  EXPECT_EQ(half.patches, p.size() / 2);
  EXPECT_LE(half.all.maxAbs, full.all.maxAbs + tol);
  EXPECT_GT(half.all.maxAbs, 0.0);
}

}  // namespace
}  // namespace radfmm
