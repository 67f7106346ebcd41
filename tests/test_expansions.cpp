// The two-box hand-built case (exafmm-t's ladder of tests against direct
// sums): a box of patches, its S-expansion seen from far receivers and its
// R-expansion of far sources seen by its patches, each against the direct
// sum of Eq. (2), for every strategy and both surface radii.
//
// Boxes (test_expansions_setup.hpp): "corner", three walls (384 patches, 3
// normals; the seed's scene B) and "mixed", the corner plus a ball (464
// patches, 83 normals; scene A's spheres). Far boxes: the 26 boxes of the
// ring at D h, D = 4 (the nearest far ring), 8, 16; half their triangles
// face the box, half are oblique. P = 80, M = 320 (the seed's), cutoff
// kDefaultFitCutoff.
//
// Every input is fixed (seeded), so the errors are reproducible; each bound
// is the measured error times 1.5, a margin for rounding differences
// between compilers and small edits of the surfaces, not for noise.
//
// What the measurements say: with subset S-proxies the error falls with
// distance while the box has fewer distinct normals than P (corner); with
// more (mixed) it levels off at about 1e-3, the far-field limit, where only
// the directional pattern sum_j A_j x_j max(0, n_j . w) counts and P proxy
// normals cannot reproduce 83 (with P = 320 it falls again: the last test).
// Icosa S-proxies and icosa R-checks are 10-30% off at every distance: the
// seed's artifacts (a tight sphere's normals are not the patches').

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <array>

#include "test_expansions_setup.hpp"

namespace radfmm {
namespace {

using namespace expansion_test;

constexpr std::array<double, 3> kDistances = {4.0, 8.0, 16.0};
constexpr double kMargin = 1.5;
constexpr int kPerFarBox = 20;
constexpr double kSeed = kSeedSurfaceRadius;
constexpr double kFmm = kFmmSurfaceRadius;

enum class Box { Corner, Mixed };

BoxPatches makeBox(Box b, const Vec3& centre, double h) {
  return b == Box::Corner ? roomCorner(centre, h) : cornerAndBall(centre, h);
}

struct Case {
  Box box;
  SurfaceOptions options;
  std::array<double, 3> measured;  // relative L2 error at 4 h, 8 h, 16 h
  bool falls;                      // strictly smaller at each larger distance
};

SurfaceOptions sOptions(SProxyStrategy proxy, SCheckStrategy check, double radius) {
  SurfaceOptions o;
  o.sProxy = proxy;
  o.sCheck = check;
  o.radius = radius;
  return o;
}

SurfaceOptions rOptions(RCheckStrategy check, double radius) {
  SurfaceOptions o;
  o.rCheck = check;
  o.radius = radius;
  return o;
}

constexpr auto kSub = SProxyStrategy::Subset;
constexpr auto kIco = SProxyStrategy::Icosa;
constexpr auto kXyz = SCheckStrategy::IcosaXyz;
constexpr auto kIcoCheck = SCheckStrategy::Icosa;

const Case kSCases[] = {
    {Box::Corner, sOptions(kSub, kXyz, kSeed), {2.4e-4, 1.1e-4, 5.7e-5}, true},
    {Box::Corner, sOptions(kSub, kXyz, kFmm), {2.5e-4, 1.1e-4, 5.4e-5}, true},
    {Box::Corner, sOptions(kSub, kIcoCheck, kSeed), {1.4e-4, 4.5e-5, 1.9e-5}, true},
    {Box::Corner, sOptions(kSub, kIcoCheck, kFmm), {3.6e-4, 1.5e-4, 6.3e-5}, true},
    {Box::Corner, sOptions(kIco, kXyz, kSeed), {1.4e-1, 1.7e-1, 2.5e-1}, false},
    {Box::Corner, sOptions(kIco, kXyz, kFmm), {1.0e-1, 1.9e-1, 2.4e-1}, false},
    {Box::Corner, sOptions(kIco, kIcoCheck, kSeed), {2.8e-1, 1.7e-1, 3.0e-1}, false},
    {Box::Corner, sOptions(kIco, kIcoCheck, kFmm), {9.7e-2, 1.8e-1, 2.5e-1}, false},
    {Box::Mixed, sOptions(kSub, kXyz, kSeed), {2.7e-3, 1.1e-3, 1.3e-3}, false},
    {Box::Mixed, sOptions(kSub, kXyz, kFmm), {3.4e-3, 6.2e-3, 6.9e-3}, false},
    {Box::Mixed, sOptions(kSub, kIcoCheck, kSeed), {3.3e-3, 2.1e-3, 2.9e-3}, false},
    {Box::Mixed, sOptions(kSub, kIcoCheck, kFmm), {5.1e-3, 8.9e-3, 1.0e-2}, false},
    {Box::Mixed, sOptions(kIco, kXyz, kSeed), {1.1e-1, 1.4e-1, 2.0e-1}, false},
    {Box::Mixed, sOptions(kIco, kXyz, kFmm), {8.4e-2, 1.5e-1, 2.0e-1}, false},
    {Box::Mixed, sOptions(kIco, kIcoCheck, kSeed), {2.1e-1, 1.5e-1, 2.6e-1}, false},
    {Box::Mixed, sOptions(kIco, kIcoCheck, kFmm), {7.9e-2, 1.5e-1, 2.0e-1}, false},
};

const Case kRCases[] = {
    {Box::Corner, rOptions(RCheckStrategy::Subset, kSeed), {7.8e-5, 1.2e-5, 5.1e-6}, true},
    // levels off at 2.3e-5 beyond 8 h
    {Box::Corner, rOptions(RCheckStrategy::Subset, kFmm), {6.9e-5, 2.4e-5, 2.3e-5}, false},
    {Box::Corner, rOptions(RCheckStrategy::Icosa, kSeed), {7.7e-2, 6.9e-2, 1.2e-1}, false},
    {Box::Corner, rOptions(RCheckStrategy::Icosa, kFmm), {1.5e-2, 6.0e-2, 9.7e-2}, false},
    {Box::Mixed, rOptions(RCheckStrategy::Subset, kSeed), {4.4e-3, 4.2e-3, 5.8e-3}, false},
    {Box::Mixed, rOptions(RCheckStrategy::Subset, kFmm), {2.7e-3, 5.7e-3, 8.5e-3}, false},
    {Box::Mixed, rOptions(RCheckStrategy::Icosa, kSeed), {8.0e-2, 5.5e-2, 1.1e-1}, false},
    {Box::Mixed, rOptions(RCheckStrategy::Icosa, kFmm), {1.4e-2, 5.5e-2, 8.6e-2}, false},
};

std::string describe(const Case& c) {
  const SurfaceOptions& o = c.options;
  return fmt::format("{} box, S {}/{}, R {}/{}, radius {:.2f} h",
                     c.box == Box::Corner ? "corner" : "mixed", strategyName(o.sProxy),
                     strategyName(o.sCheck), strategyName(o.rProxy), strategyName(o.rCheck),
                     o.radius);
}

// Errors at the three distances, and the checks common to S and R.
void expectWithinMeasured(const Case& c, const std::array<double, 3>& error) {
  for (std::size_t k = 0; k < kDistances.size(); ++k) {
    EXPECT_LT(error[k], kMargin * c.measured[k])
        << describe(c) << ", receivers at " << kDistances[k] << " h: measured " << c.measured[k];
  }
  if (c.falls) {
    EXPECT_LT(error[1], error[0]) << describe(c);
    EXPECT_LT(error[2], error[1]) << describe(c);
  }
}

std::array<double, 3> sErrors(const SurfaceOptions& o, const BoxPatches& box) {
  const Eigen::VectorXd x = randomValues(box.patches.size(), 11);
  std::array<double, 3> error{};
  for (std::size_t k = 0; k < kDistances.size(); ++k) {
    const Surface receivers = farRing(box.centre, box.halfWidth, kDistances[k], kPerFarBox);
    error[k] = sExpansionError(o, box, x, receivers, kDefaultFitCutoff).relativeL2;
  }
  return error;
}

std::array<double, 3> rErrors(const SurfaceOptions& o, const BoxPatches& box) {
  std::array<double, 3> error{};
  for (std::size_t k = 0; k < kDistances.size(); ++k) {
    const Surface sources = farRing(box.centre, box.halfWidth, kDistances[k], kPerFarBox, 3);
    const Eigen::VectorXd x = randomValues(sources.size(), 5);
    error[k] = rExpansionError(o, box, sources, x, kDefaultFitCutoff).relativeL2;
  }
  return error;
}

TEST(ExpansionS, FarReceiversSeeTheBoxWithinTheMeasuredError) {
  for (const Case& c : kSCases) {
    expectWithinMeasured(c, sErrors(c.options, makeBox(c.box, Vec3::Zero(), 1.0)));
  }
}

TEST(ExpansionR, BoxPatchesSeeFarSourcesWithinTheMeasuredError) {
  for (const Case& c : kRCases) {
    expectWithinMeasured(c, rErrors(c.options, makeBox(c.box, Vec3::Zero(), 1.0)));
  }
}

// The seed's finding, measured: subset S-proxies beat icosa ones at every
// distance, for every check strategy, radius and box.
TEST(ExpansionS, SubsetProxiesBeatIcosaProxies) {
  for (const Case& subset : kSCases) {
    if (subset.options.sProxy != kSub) continue;
    SurfaceOptions icosa = subset.options;
    icosa.sProxy = kIco;
    const BoxPatches box = makeBox(subset.box, Vec3::Zero(), 1.0);
    const std::array<double, 3> a = sErrors(subset.options, box), b = sErrors(icosa, box);
    for (std::size_t k = 0; k < kDistances.size(); ++k) {
      EXPECT_LT(10.0 * a[k], b[k]) << describe(subset) << " at " << kDistances[k] << " h";
    }
  }
}

// The kernel is scale-free (F is dimensionless) and the fit's cutoff is
// relative, so a box of the kernel frame's size (h = 1/7, off the origin)
// gives the errors of the h = 1 box, to 1e-6 of their size (rounding in
// fits of condition up to 1e5, seen through errors of 1e-4).
TEST(ExpansionS, ErrorsDoNotDependOnTheBoxScale) {
  const SurfaceOptions o;
  const std::array<double, 3> unit = sErrors(o, roomCorner(Vec3::Zero(), 1.0));
  const std::array<double, 3> small = sErrors(o, roomCorner(Vec3(0.3, -0.2, 0.1), 1.0 / 7.0));
  for (std::size_t k = 0; k < kDistances.size(); ++k) {
    EXPECT_NEAR(small[k], unit[k], 1e-6 * unit[k]) << kDistances[k] << " h";
  }
  const std::array<double, 3> rUnit = rErrors(o, roomCorner(Vec3::Zero(), 1.0));
  const std::array<double, 3> rSmall = rErrors(o, roomCorner(Vec3(0.3, -0.2, 0.1), 1.0 / 7.0));
  for (std::size_t k = 0; k < kDistances.size(); ++k) {
    EXPECT_NEAR(rSmall[k], rUnit[k], 1e-6 * rUnit[k]) << kDistances[k] << " h";
  }
}

// The mixed box's floor is P against the number of distinct normals: with
// P = 320 (M = 1280), more than its 83 normals, both expansions fall with
// distance again, to 1e-5 and below. Measured: S 8.8e-5, 3.4e-5, 7.0e-6;
// R 7.1e-5, 1.0e-5, 6.2e-6.
TEST(ExpansionS, MixedBoxFloorFallsWithMoreProxies) {
  SurfaceOptions o;
  o.proxies = 320;
  o.checks = 1280;
  const BoxPatches box = cornerAndBall(Vec3::Zero(), 1.0);
  const Case s{Box::Mixed, o, {8.8e-5, 3.4e-5, 7.0e-6}, true};
  expectWithinMeasured(s, sErrors(o, box));
  const Case r{Box::Mixed, o, {7.1e-5, 1.0e-5, 6.2e-6}, true};
  expectWithinMeasured(r, rErrors(o, box));
}

}  // namespace
}  // namespace radfmm
