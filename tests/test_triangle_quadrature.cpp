// The middle band's rule (kernel/triangle_quadrature, issue 15): Dunavant's
// 6-point rule integrates polynomials of degree 4 exactly, and as a form
// factor its error against the exact point-to-triangle factor falls as
// (size / d)^5 under the constant the tolerance rule models
// (kBandErrorConstant), while the point rule's falls as (size / d)^2 under
// kPointErrorConstant.

#include <gtest/gtest.h>

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <random>

#include "kernel/form_factor.hpp"
#include "kernel/polygon_form_factor.hpp"
#include "kernel/triangle_quadrature.hpp"
#include "methods/form_factor_rule.hpp"
#include "methods/near_band.hpp"

namespace radfmm {
namespace {

TEST(TriangleQuadrature, IntegratesDegreeFourExactly) {
  // Over the unit right triangle, int x^a y^b = a! b! / (a + b + 2)!;
  // 1e-14: the rule's 15 digits. Degree 5 is not exact (the rule's degree
  // is 4, not more): x^5 is off by more than 1e-6 relative.
  const double v[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  const auto integrate = [&](int a, int b) {
    double s = 0.0;
    for (int k = 0; k < kBandPoints; ++k) {
      double q[3];
      bandPoint(v, k, q);
      s += kBandRule[static_cast<size_t>(k)].w * std::pow(q[0], a) * std::pow(q[1], b);
    }
    return 0.5 * s;  // area 1/2
  };
  const auto factorial = [](int m) { return std::tgamma(m + 1.0); };
  for (int a = 0; a <= 4; ++a) {
    for (int b = 0; a + b <= 4; ++b) {
      const double exact = factorial(a) * factorial(b) / factorial(a + b + 2);
      EXPECT_NEAR(integrate(a, b), exact, 1e-14 * exact) << a << " " << b;
    }
  }
  const double exact5 = factorial(5) / factorial(7);
  EXPECT_GT(std::abs(integrate(5, 0) - exact5), 1e-6 * exact5);
}

TEST(TriangleQuadrature, OuterRuleIntegratesDegreeThreeExactly) {
  // The outer rule (centroid -27/48, three points 25/48): exact to 1e-14
  // for degree <= 3, and not for x^4 (more than 1e-6 relative off).
  const double v[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  const auto integrate = [&](int a, int b) {
    double s = kOuterCentreWeight * std::pow(1.0 / 3, a) * std::pow(1.0 / 3, b);
    for (int k = 0; k < kOuterPoints; ++k) {
      double q[3];
      outerPoint(v, k, q);
      s += kOuterWeight * std::pow(q[0], a) * std::pow(q[1], b);
    }
    return 0.5 * s;
  };
  const auto factorial = [](int m) { return std::tgamma(m + 1.0); };
  for (int a = 0; a <= 3; ++a) {
    for (int b = 0; a + b <= 3; ++b) {
      const double exact = factorial(a) * factorial(b) / factorial(a + b + 2);
      EXPECT_NEAR(integrate(a, b), exact, 1e-14 * exact) << a << " " << b;
    }
  }
  const double exact4 = factorial(4) / factorial(6);
  EXPECT_GT(std::abs(integrate(4, 0) - exact4), 1e-6 * exact4);
}

TEST(TriangleQuadrature, MomentCorrectionIsHalfTheHessianContracted) {
  // 1/2 H : M with M = (1/12) sum_k w_k w_k^T (w_k = v_k - c) is
  // (1/24) sum_k w_k^T H w_k, and w^T H w is the second difference
  // (K(c + h w) - 2 K(c) + K(c - h w)) / h^2 to O(h^2): at h = 1e-3, 1e-5
  // relative (the difference's rounding, 1e-16 / h^2 = 1e-10, is far
  // below). A receiver at the origin facing +z, a tilted triangle at a few
  // sizes in front of it.
  const double v[9] = {0.3, -0.2, 2.0, 1.1, 0.4, 2.6, -0.1, 0.9, 2.3};
  const Eigen::Vector3d a(v[0], v[1], v[2]), b(v[3], v[4], v[5]), cc(v[6], v[7], v[8]);
  Eigen::Vector3d nj = (b - a).cross(cc - a).normalized();
  if (nj.z() > 0) nj = -nj;  // facing the receiver (the winding is not what is tested)
  const Eigen::Vector3d c = (a + b + cc) / 3;
  const auto kernel = [&](const Eigen::Vector3d& y) {
    return pointKernel(y.x(), y.y(), y.z(), 0.0, 0.0, 1.0, nj.x(), nj.y(), nj.z());
  };
  const double h = 1e-3;
  double second = 0.0;
  for (const Eigen::Vector3d& vk : {a, b, cc}) {
    const Eigen::Vector3d w = vk - c;
    second += (kernel(c + h * w) - 2 * kernel(c) + kernel(c - h * w)) / (h * h) / 24;
  }
  double m[6], trace;
  secondMoment(v, m, trace);
  const auto correction = [&](double z) {
    return momentCorrection(c.x(), c.y(), z, 0.0, 0.0, 1.0, nj.x(), nj.y(), nj.z(), m[0], m[1], m[2],
                            m[3], m[4], m[5], trace);
  };
  const double g = correction(c.z());
  ASSERT_GT(kernel(c), 0.0);
  EXPECT_NEAR(g, second, 1e-5 * std::abs(second));
  EXPECT_GT(std::abs(g), 1e-4 * kernel(c));  // not trivially 0 here (measured 4.0e-4)
  // Behind the receiver the point kernel is 0, and so is the correction
  EXPECT_EQ(correction(-c.z()), 0.0);
}

// Largest and mean relative error of the point rule and the 6-point rule
// against the exact factor, over random non-sliver triangles of size
// (longest edge) 1 at distance d from a receiver at the origin facing +z,
// both cosines >= 0.2 and the triangle wholly in front (fixed seed).
struct Errors {
  double pointMax = 0, pointMean = 0, bandMax = 0, bandMean = 0, outerMax = 0, outerMean = 0;
  double momentMax = 0, momentMean = 0;
};

Errors errorsAt(double d) {
  std::mt19937_64 rng(20261215);
  std::uniform_real_distribution<double> u(-1, 1);
  const double x[3] = {0, 0, 0}, n[3] = {0, 0, 1};
  Errors e;
  int count = 0;
  while (count < 500) {
    Eigen::Vector3d dir(u(rng), u(rng), u(rng)), m(u(rng), u(rng), u(rng));
    if (dir.norm() > 1 || dir.norm() < 0.1 || m.norm() > 1 || m.norm() < 0.1) continue;
    dir.normalize();
    m.normalize();
    if (dir.z() < 0.2 || -m.dot(dir) < 0.2) continue;
    const Eigen::Vector3d t1 = m.unitOrthogonal(), t2 = m.cross(t1);
    Eigen::Vector3d p[3];
    for (auto& pk : p) {
      const double a = u(rng) * 3.14159;
      pk = std::cos(a) * t1 + std::sin(a) * t2;
    }
    if ((p[1] - p[0]).cross(p[2] - p[0]).dot(m) < 0) std::swap(p[1], p[2]);
    const double size = std::max({(p[1] - p[0]).norm(), (p[2] - p[1]).norm(), (p[0] - p[2]).norm()});
    const double area = 0.5 * (p[1] - p[0]).cross(p[2] - p[0]).norm() / (size * size);
    if (area < 0.1) continue;  // no slivers
    const Eigen::Vector3d mid = (p[0] + p[1] + p[2]) / 3, c = d * dir;
    double v[9];
    bool front = true;
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d q = c + (p[k] - mid) / size;
      for (int a = 0; a < 3; ++a) v[3 * k + a] = q[a];
      front = front && q.z() > 0;
    }
    if (!front) continue;
    const double cc[3] = {c.x(), c.y(), c.z()}, mm[3] = {m.x(), m.y(), m.z()};
    const double exact = polygonFormFactor(x, n, v);
    const double point = std::abs(pointFormFactor(x, n, cc, mm, area) - exact) / exact;
    const double band = std::abs(quadratureFormFactor(x, n, v, mm, area) - exact) / exact;
    const double outer = std::abs(outerQuadratureFormFactor(x, n, v, mm, area) - exact) / exact;
    const double moment = std::abs(momentFormFactor(x, n, v, mm, area) - exact) / exact;
    e.momentMax = std::max(e.momentMax, moment);
    e.momentMean += moment / 500;
    e.outerMax = std::max(e.outerMax, outer);
    e.outerMean += outer / 500;
    e.pointMax = std::max(e.pointMax, point);
    e.bandMax = std::max(e.bandMax, band);
    e.pointMean += point / 500;
    e.bandMean += band / 500;
    ++count;
  }
  return e;
}

TEST(TriangleQuadrature, ErrorsFallAsModelled) {
  // The models' constants bound the measured largest errors at every d
  // (measured: point 0.39-0.53 d^-2, band 0.004-0.008 d^-5, outer 4-point
  // rule 0.061-0.070 d^-4, moment rule 0.098-0.127 d^-3); and the band's
  // mean error falls by at least 2^4.5 per doubling of d (order 5,
  // measured ratios about 32), the outer rule's by 2^3.5 (order 4,
  // measured 15.5-16), the moment rule's by 2^2.5 (order 3, measured
  // about 8: mean 0.021 d^-3 at every d), the point rule's by 4 within 10%
  // (order 2).
  Errors previous;
  for (double d : {2.0, 4.0, 8.0, 16.0}) {
    const Errors e = errorsAt(d);
    RecordProperty("point_C_d" + std::to_string(static_cast<int>(d)), std::to_string(e.pointMax * d * d));
    RecordProperty("band_C_d" + std::to_string(static_cast<int>(d)), std::to_string(e.bandMax * std::pow(d, 5)));
    EXPECT_LT(e.pointMax * d * d, kPointErrorConstant) << "d " << d;
    EXPECT_LT(e.bandMax * std::pow(d, 5), kBandErrorConstant) << "d " << d;
    RecordProperty("outer_C_d" + std::to_string(static_cast<int>(d)), std::to_string(e.outerMax * std::pow(d, 4)));
    EXPECT_LT(e.outerMax * std::pow(d, 4), kOuterErrorConstant) << "d " << d;
    RecordProperty("moment_C_d" + std::to_string(static_cast<int>(d)), std::to_string(e.momentMax * std::pow(d, 3)));
    std::cout << "d " << d << ": C point " << e.pointMax * d * d << " outer " << e.outerMax * std::pow(d, 4)
              << " moment " << e.momentMax * std::pow(d, 3) << " (mean " << e.momentMean * std::pow(d, 3) << ")\n";
    EXPECT_LT(e.momentMax * std::pow(d, 3), kMomentErrorConstant) << "d " << d;
    if (d > 2.0) {
      EXPECT_GT(previous.bandMean / e.bandMean, std::pow(2.0, 4.5)) << "d " << d;
      EXPECT_GT(previous.outerMean / e.outerMean, std::pow(2.0, 3.5)) << "d " << d;
      EXPECT_GT(previous.momentMean / e.momentMean, std::pow(2.0, 2.5)) << "d " << d;
      EXPECT_NEAR(previous.pointMean / e.pointMean, 4.0, 0.4) << "d " << d;
    }
    previous = e;
  }
}

TEST(TriangleQuadrature, RadiiFollowTheTolerance) {
  // Point rule beyond sqrt(C_point / eps) sizes, the band below, exact
  // below (C_band / eps)^(1/5) but never below kMinExactRadius; a
  // tolerance so loose that the point rule is good at kMinExactRadius
  // leaves no band.
  FormFactorOptions o;
  o.nearTol = 1e-3;
  NearRadii r = nearRadii(o);
  EXPECT_NEAR(r.band, std::sqrt(kPointErrorConstant / 1e-3), 1e-12);
  EXPECT_EQ(r.exact, std::max(kMinExactRadius, std::pow(kBandErrorConstant / 1e-3, 0.2)));
  o.nearTol = 1e-9;
  r = nearRadii(o);
  EXPECT_NEAR(r.exact, std::pow(kBandErrorConstant / 1e-9, 0.2), 1e-9);
  o.nearTol = 0.5;
  r = nearRadii(o);
  EXPECT_EQ(r.exact, r.band);
  o.threshold = 4.0;  // issue 4's rule: exact below 4 sizes, point beyond
  r = nearRadii(o);
  EXPECT_EQ(r.exact, 4.0);
  EXPECT_EQ(r.band, 4.0);
  EXPECT_EQ(r.bandAt(1e-3 * kBandGrowthLength), 4.0);  // no growth without a band
}

TEST(TriangleQuadrature, BandGrowsForSmallSources) {
  // The band's radius is `band` for sources of kBandGrowthLength or more
  // and grows as size^(-kBandGrowthExponent) below (issue 15, part 4): 8x
  // smaller sources, 8^exponent the radius in sizes (to rounding of pow:
  // 1e-12).
  const NearRadii r = nearRadii(FormFactorOptions{});
  EXPECT_EQ(r.bandAt(kBandGrowthLength), r.band);
  EXPECT_EQ(r.bandAt(10 * kBandGrowthLength), r.band);
  EXPECT_NEAR(r.bandAt(kBandGrowthLength / 8), std::pow(8.0, kBandGrowthExponent) * r.band, 1e-12);
  EXPECT_GT(r.bandAt(0.99 * kBandGrowthLength), r.band);
}

}  // namespace
}  // namespace radfmm
