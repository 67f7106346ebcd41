// Icosahedral proxy and check surfaces and the surface options (method.md,
// section 3, "Counts" and "Facing"): counts 20 * 4^k, samples on the sphere,
// normals radial and facing as asked, areas converging to the sphere's;
// CLI names round-trip and bad input names its option.

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <numbers>
#include <string>

#include "core/error.hpp"
#include "surfaces/icosahedral_surface.hpp"
#include "surfaces/surface_options.hpp"

namespace radfmm {
namespace {

TEST(SurfaceIcosahedral, CountsAreTwentyTimesFourToTheLevel) {
  Index expected = 20;
  for (int level = 0; level <= 3; ++level) {
    const Surface s = icosahedralSurface(Vec3::Zero(), 1.0, level, true);
    EXPECT_EQ(s.size(), expected) << "level " << level;
    EXPECT_EQ(s.normal.rows(), expected);
    EXPECT_EQ(s.area.size(), expected);
    EXPECT_TRUE(s.patch.empty()) << "icosahedra are not patches of the box";
    expected *= 4;
  }
}

TEST(SurfaceIcosahedral, LevelIsTheSmallestReachingTheCount) {
  EXPECT_EQ(icosahedralLevelFor(1), 0);
  EXPECT_EQ(icosahedralLevelFor(20), 0);
  EXPECT_EQ(icosahedralLevelFor(21), 1);
  EXPECT_EQ(icosahedralLevelFor(80), 1);
  EXPECT_EQ(icosahedralLevelFor(81), 2);
  EXPECT_EQ(icosahedralLevelFor(320), 2);
  EXPECT_EQ(icosahedralLevelFor(321), 3);
  EXPECT_EQ(icosahedralLevelFor(0), 0);
}

// At several centres and at scales 1e-8 and 1e8 (a scale bug shows there):
// every sample at exactly `radius` from the centre, normals unit and radial,
// inward or outward as asked. Tolerance 1e-12 relative: a handful of
// roundings in normalising and scaling a 3-vector.
TEST(SurfaceIcosahedral, SamplesOnTheSphereWithRadialNormals) {
  constexpr double kTol = 1e-12;
  for (double radius : {1e-8, 0.37, 1e8}) {
    for (bool facingCentre : {true, false}) {
      const Vec3 centre = Vec3(0.3, -1.2, 2.5) * radius;
      const Surface s = icosahedralSurface(centre, radius, 2, facingCentre);
      for (Index i = 0; i < s.size(); ++i) {
        const Vec3 offset = s.centre.row(i).transpose() - centre;
        const Vec3 n = s.normal.row(i).transpose();
        ASSERT_NEAR(offset.norm() / radius, 1.0, kTol) << "sample " << i;
        ASSERT_NEAR(n.norm(), 1.0, kTol);
        ASSERT_NEAR(n.dot(offset.normalized()), facingCentre ? -1.0 : 1.0, kTol);
        ASSERT_GT(s.area(i), 0.0);
      }
    }
  }
}

// The flat triangles' areas sum to less than the sphere's 4 pi r^2, and the
// deficit shrinks by about 4x per level (it is O(h^2) in the edge length h,
// which halves per level). Computed sums: 76.2%, 92.8%, 98.1%, 99.5%,
// 99.88% of the sphere (deficit ratios 0.301, 0.263, 0.253, 0.251); a ratio
// above 0.35 would mean the subdivision is not refining uniformly.
TEST(SurfaceIcosahedral, AreaSumApproachesTheSphereFromBelow) {
  const double r = 2.0;
  const double sphere = 4.0 * std::numbers::pi * r * r;
  double previousDeficit = 1.0;
  for (int level = 0; level <= 4; ++level) {
    const double sum = icosahedralSurface(Vec3::Zero(), r, level, false).area.sum();
    const double deficit = 1.0 - sum / sphere;
    EXPECT_GT(deficit, 0.0) << "level " << level;
    if (level > 0) {
      EXPECT_LT(deficit, 0.35 * previousDeficit) << "level " << level;
    }
    previousDeficit = deficit;
  }
  EXPECT_LT(previousDeficit, 2e-3) << "level 4 holds 99.9% of the sphere's area";
}

// Evenly spread over all directions: the area-weighted normals of a closed
// surface cancel (to rounding, 1e-13 of the total area, by the icosahedron's
// symmetry), and every direction is within a small angle of some sample.
// The angle bound: at level 2 the worst direction, over 20,000 spiral
// directions, is 9.9 degrees from a sample; 12 degrees leaves a margin.
TEST(SurfaceIcosahedral, SpreadEvenlyOverAllDirections) {
  const Surface s = icosahedralSurface(Vec3::Zero(), 1.0, 2, false);
  const Vec3 weighted = (s.normal.array().colwise() * s.area.array()).colwise().sum().transpose();
  EXPECT_LT(weighted.norm(), 1e-13 * s.area.sum());

  const double cosBound = std::cos(12.0 * std::numbers::pi / 180.0);
  for (int t = 0; t < 500; ++t) {
    // Deterministic directions on a spiral (golden-angle sphere points)
    const double z = 1.0 - (2.0 * t + 1.0) / 500.0;
    const double phi = t * std::numbers::pi * (3.0 - std::sqrt(5.0));
    const Vec3 d(std::sqrt(1.0 - z * z) * std::cos(phi), std::sqrt(1.0 - z * z) * std::sin(phi), z);
    ASSERT_GT((s.normal * d).maxCoeff(), cosBound) << "direction " << t;
  }
}

TEST(SurfaceIcosahedral, RejectsBadArguments) {
  EXPECT_THROW(icosahedralSurface(Vec3::Zero(), 1.0, -1, true), std::invalid_argument);
  EXPECT_THROW(icosahedralSurface(Vec3::Zero(), 1.0, 13, true), std::invalid_argument);
  EXPECT_THROW(icosahedralSurface(Vec3::Zero(), 0.0, 1, true), std::invalid_argument);
  EXPECT_THROW(icosahedralSurface(Vec3::Zero(), std::nan(""), 1, true), std::invalid_argument);
}

TEST(SurfaceOptions, DefaultsAreTheSeedsChoices) {
  const SurfaceOptions o;
  EXPECT_EQ(o.sProxy, SProxyStrategy::Subset);
  EXPECT_EQ(o.sCheck, SCheckStrategy::IcosaXyz);
  EXPECT_EQ(o.rProxy, RProxyStrategy::Icosa);
  EXPECT_EQ(o.rCheck, RCheckStrategy::Subset);
  EXPECT_EQ(o.proxies, 80);
  EXPECT_EQ(o.checks, 320);
  // 3x the outer radius sqrt(3) h; 1e-15: the constant is written to 17 digits
  EXPECT_NEAR(o.radius, 3.0 * std::sqrt(3.0), 1e-15);
  EXPECT_NO_THROW(validate(o));
}

TEST(SurfaceOptions, NamesRoundTrip) {
  for (SProxyStrategy s : {SProxyStrategy::Icosa, SProxyStrategy::Subset}) {
    EXPECT_EQ(parseSProxy(strategyName(s)), s);
  }
  for (SCheckStrategy s : {SCheckStrategy::Icosa, SCheckStrategy::IcosaXyz}) {
    EXPECT_EQ(parseSCheck(strategyName(s)), s);
  }
  EXPECT_EQ(parseRProxy(strategyName(RProxyStrategy::Icosa)), RProxyStrategy::Icosa);
  for (RCheckStrategy s : {RCheckStrategy::Icosa, RCheckStrategy::Subset}) {
    EXPECT_EQ(parseRCheck(strategyName(s)), s);
  }
  EXPECT_STREQ(strategyName(SCheckStrategy::IcosaXyz), "icosa-xyz");
  EXPECT_STREQ(strategyName(SProxyStrategy::Subset), "subset");
}

// The message names the option, the bad value and the choices.
void expectInputError(const std::function<void()>& f, const std::string& needle) {
  try {
    f();
    ADD_FAILURE() << "no InputError; expected one naming " << needle;
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
}

TEST(SurfaceOptions, BadNamesAreInputErrorsNamingTheOption) {
  expectInputError([] { parseSProxy("x"); }, "--s-proxy: 'x' is not one of icosa, subset");
  expectInputError([] { parseSCheck("xyz"); }, "--s-check: 'xyz' is not one of icosa, icosa-xyz");
  expectInputError([] { parseRProxy("subset"); }, "--r-proxy: 'subset' is not one of icosa");
  expectInputError([] { parseRCheck("Icosa"); }, "--r-check: 'Icosa' is not one of icosa, subset");
}

TEST(SurfaceOptions, ValidateNamesTheOption) {
  SurfaceOptions o;
  o.proxies = 0;
  expectInputError([&] { validate(o); }, "--proxies");
  o = SurfaceOptions{};
  o.checks = -3;
  expectInputError([&] { validate(o); }, "--checks");
  for (double bad : {0.0, -1.0, std::numeric_limits<double>::infinity(), std::nan("")}) {
    o = SurfaceOptions{};
    o.radius = bad;
    expectInputError([&] { validate(o); }, "--radius");
  }
  o = SurfaceOptions{};
  o.radius = kFmmSurfaceRadius;
  o.proxies = 1;
  o.checks = 1;
  EXPECT_NO_THROW(validate(o));
}

}  // namespace
}  // namespace radfmm
