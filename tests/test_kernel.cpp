// The pair kernel, Eq. (2) of method.md, and the direct method's vectorised
// loop: reciprocity, clamps, invariances, and agreement with a plain scalar
// double reference.

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <numbers>
#include <utility>

#include "kernel/form_factor.hpp"
#include "kernel/p2p.hpp"
#include "kernel/point_cloud.hpp"
#include "methods/direct.hpp"
#include "scene/random_patches.hpp"

namespace radfmm {

// What gtest prints for a Precision parameter (found by argument-dependent
// lookup, so in Precision's namespace): its name, not a byte dump.
void PrintTo(Precision p, std::ostream* os) { *os << precisionName(p); }

namespace {

// Eq. (2) of method.md written out here, independently of
// kernel/form_factor.hpp (whose pointKernel the loop under test calls, so a
// fault there must not cancel out): d = c_j - c_i,
// F_ij = A_j max(0, n_i.d) max(0, -n_j.d) / (pi |d|^4), in plain double.
double eq2FormFactor(const Vec3& ci, const Vec3& ni, const Vec3& cj, const Vec3& nj, double aj) {
  const Vec3 d = cj - ci;
  const double r2 = d.squaredNorm();
  return aj * std::max(0.0, ni.dot(d)) * std::max(0.0, -nj.dot(d)) /
         (std::numbers::pi * r2 * r2);
}

// Plain double loop over all pairs j != i with eq2FormFactor.
RgbField referenceGather(const Patches& p, const RgbField& x) {
  RgbField y = RgbField::Zero(p.size(), 3);
  for (Index i = 0; i < p.size(); ++i) {
    const Vec3 ci = p.centre.row(i).transpose(), ni = p.normal.row(i).transpose();
    for (Index j = 0; j < p.size(); ++j) {
      if (j == i) continue;
      const Vec3 cj = p.centre.row(j).transpose(), nj = p.normal.row(j).transpose();
      y.row(i) += eq2FormFactor(ci, ni, cj, nj, p.area(j)) * x.row(j);
    }
  }
  return y;
}

RgbField randomField(Index n, unsigned seed) {
  std::srand(seed);
  return (RgbField::Random(n, 3).array() * 0.5 + 0.5).matrix();
}

// Largest per-receiver relative difference, scaled by the receiver's |y|
// (rows near zero would otherwise dominate).
double relativeDifference(const RgbField& a, const RgbField& b) {
  return (a - b).cwiseAbs().maxCoeff() / b.cwiseAbs().maxCoeff();
}

Patches transformed(const Patches& p, const Eigen::Affine3d& t) {
  Eigen::Matrix<double, Eigen::Dynamic, 9> v = p.vertices;
  for (Index i = 0; i < v.rows(); ++i) {
    for (int k = 0; k < 3; ++k) {
      v.row(i).segment<3>(3 * k) = (t * Vec3(v.row(i).segment<3>(3 * k).transpose())).transpose();
    }
  }
  return makePatches(v, p.rho, p.emission, p.shape, {"random"});
}

TEST(PointKernel, ReciprocityHoldsToRounding) {
  const Patches p = randomPatches(200, 1, 0.05);
  double worst = 0.0;
  for (Index i = 0; i < p.size(); ++i) {
    for (Index j = 0; j < p.size(); ++j) {
      if (i == j) continue;
      const Vec3 ci = p.centre.row(i), ni = p.normal.row(i);
      const Vec3 cj = p.centre.row(j), nj = p.normal.row(j);
      const double aij = p.area(i) * pointFormFactor(ci.data(), ni.data(), cj.data(), nj.data(), p.area(j));
      const double aji = p.area(j) * pointFormFactor(cj.data(), nj.data(), ci.data(), ni.data(), p.area(i));
      if (aij > 0) worst = std::max(worst, std::abs(aij - aji) / aij);
      else EXPECT_EQ(aji, 0.0);  // the clamps are symmetric: both zero or neither
    }
  }
  // Same products in another order: a few ulps.
  EXPECT_LT(worst, 1e-14);
}

TEST(PointKernel, BackFacingPairsGiveExactlyZero) {
  const double ci[3] = {0, 0, 0}, up[3] = {0, 0, 1}, down[3] = {0, 0, -1};
  const double above[3] = {0.3, -0.2, 2.0};
  // Receiver faces the source, source faces away: zero.
  EXPECT_EQ(pointFormFactor(ci, up, above, up, 1.0), 0.0);
  // Receiver faces away from the source: zero.
  EXPECT_EQ(pointFormFactor(ci, down, above, down, 1.0), 0.0);
  // Both face each other: positive, and equal to A cos cos / (pi r^2).
  const double r2 = 0.09 + 0.04 + 4.0, cosine = 2.0 / std::sqrt(r2);
  EXPECT_NEAR(pointFormFactor(ci, up, above, down, 1.0), cosine * cosine / (M_PI * r2), 1e-16);
  // Coplanar patches (both normals perpendicular to d) see nothing.
  const double side[3] = {1.0, 0.0, 0.0};
  EXPECT_EQ(pointFormFactor(ci, up, side, up, 1.0), 0.0);
}

TEST(PointKernel, CoincidentCentresGiveZeroNotNaN) {
  const double c[3] = {0.5, 0.5, 0.5}, n1[3] = {0, 0, 1}, n2[3] = {0, 0, -1};
  EXPECT_EQ(pointFormFactor(c, n1, c, n2, 1.0), 0.0);
  EXPECT_EQ(pointKernel(0.0f, 0.0f, 0.0f, 0.f, 0.f, 1.f, 0.f, 0.f, -1.f), 0.0f);
}

class DirectPrecision : public ::testing::TestWithParam<Precision> {};

template <typename Real>
RgbField gatherFourAtATime(const Patches& p, const RgbField& x) {
  const PointCloud<Real> c = makePointCloud<Real>(p, kernelFrame(p));
  SourceWeights<Real> w;
  setWeights(c, x, w);
  RgbField y = RgbField::Zero(p.size(), 3);
  // Receivers four at a time over sources in two ranges (each receiver is
  // among the sources: its own term must be 0)
  const Index n = p.size(), half = n / 2 + 3;
  for (Index i = 0; i + kGatherRows <= n; i += kGatherRows) {
    const Index rows[kGatherRows] = {i, i + 1, i + 2, i + 3};
    for (const auto& [j0, j1] : {std::pair<Index, Index>{0, half}, std::pair<Index, Index>{half, n}}) {
      Real part[kGatherRows][3];
      p2pGather4(c, rows, c, w, j0, j1, part);
      for (int k = 0; k < kGatherRows; ++k) {
        for (int ch = 0; ch < 3; ++ch) y(i + k, ch) += part[k][ch];
      }
    }
  }
  return y;
}

TEST_P(DirectPrecision, FourReceiverLoopMatchesScalarReference) {
  // p2pGather4 (the box methods' P2P, four receivers per pass over the
  // sources) against the plain double loop; N a multiple of four. The
  // tolerances and their reasons are the direct loop's (test above):
  // ranges here are up to 752 sources, below its 1024-source blocks.
  const Patches p = randomPatches(1500, 6, 0.02);
  const RgbField x = randomField(p.size(), 7);
  const RgbField y = GetParam() == Precision::Double ? gatherFourAtATime<double>(p, x) : gatherFourAtATime<float>(p, x);
  const double tolerance = GetParam() == Precision::Double ? 1e-12 : 2e-5;
  EXPECT_LT(relativeDifference(y, referenceGather(p, x)), tolerance);
}

TEST_P(DirectPrecision, VectorisedLoopMatchesScalarReference) {
  // N above the source block (1024) so that blocking and the tail both run.
  const Patches p = randomPatches(1500, 2, 0.02);
  const RgbField x = randomField(p.size(), 3);
  RgbField y;
  makeDirectOperator(p, GetParam())->apply(x, y);
  const RgbField expected = referenceGather(p, x);
  // double: a few ulps of each term; float: single rounding of ~1e-7 per
  // term, partial sums over 1024-source blocks, measured ~1e-6.
  const double tolerance = GetParam() == Precision::Double ? 1e-12 : 2e-5;
  EXPECT_LT(relativeDifference(y, expected), tolerance);
}

TEST_P(DirectPrecision, InvariantUnderTranslationRotationAndScale) {
  const Patches p = randomPatches(600, 4, 0.03);
  const RgbField x = randomField(p.size(), 5);
  RgbField y0;
  makeDirectOperator(p, GetParam())->apply(x, y0);
  const double tolerance = GetParam() == Precision::Double ? 1e-10 : 1e-4;
  const Eigen::Affine3d moves[] = {
      Eigen::Affine3d(Eigen::Translation3d(1e3, -2e3, 5e2)),
      Eigen::Affine3d(Eigen::AngleAxisd(0.7, Vec3(1, 2, 3).normalized())),
      Eigen::Affine3d(Eigen::Scaling(1e-6)),
      Eigen::Affine3d(Eigen::Scaling(1e6)),
      Eigen::Affine3d(Eigen::Scaling(1e-8)),
      Eigen::Affine3d(Eigen::Scaling(1e8)),
  };
  for (const auto& t : moves) {
    RgbField y;
    makeDirectOperator(transformed(p, t), GetParam())->apply(x, y);
    // F is dimensionless and the kernel runs in a normalised frame, so only
    // the rounding of the transformed vertices differs (float: ~1e-6 per
    // coordinate, amplified by 1/r^2 for the closest pairs).
    EXPECT_LT(relativeDifference(y, y0), tolerance) << t.matrix();
  }
}

INSTANTIATE_TEST_SUITE_P(Precisions, DirectPrecision,
                         ::testing::Values(Precision::Float, Precision::Double),
                         [](const auto& info) { return std::string(precisionName(info.param)); });

}  // namespace
}  // namespace radfmm
