// The four surfaces of one box (method.md, section 3, Conventions): counts,
// the radius of the surfaces around the box, facing, the xyz check
// triangles, and subset triangles that are the box's own patches.

#include <gtest/gtest.h>

#include <set>

#include "surfaces/box_surfaces.hpp"
#include "test_expansions_setup.hpp"

namespace radfmm {
namespace {

// Off-origin, small (the kernel frame's boxes have h = 1 / K) and a box
// with fewer patches than P.
const Vec3 kCentre(0.3, -0.2, 0.1);
constexpr double kHalfWidth = 1.0 / 7.0;
// Distances and directions are computed from a few roundings of values
// of size h: 1e-12 relative is far above them and far below any real error.
constexpr double kTol = 1e-12;

BoxPatches fewPatches() {
  BoxPatches box = expansion_test::roomCorner(kCentre, kHalfWidth, 3);  // 54 patches
  return box;
}

TEST(SurfaceBox, CountsFollowTheConventions) {
  const BoxPatches big = expansion_test::cornerAndBall(kCentre, kHalfWidth);  // 464 patches
  const BoxPatches small = fewPatches();
  SurfaceOptions o;  // seed: subset, icosa-xyz, icosa, subset; P = 80, M = 320
  EXPECT_EQ(makeSProxy(o, big).size(), 80);
  EXPECT_EQ(makeSProxy(o, small).size(), 54) << "subset: min(P, n)";
  EXPECT_EQ(makeSCheck(o, big).size(), 960) << "ceil(320 / 3) = 107 locations -> 320, x3";
  EXPECT_EQ(makeRProxy(o, big).size(), 80);
  EXPECT_EQ(makeRCheck(o, big).size(), 320);
  EXPECT_EQ(makeRCheck(o, small).size(), 54) << "subset: min(M, n)";

  o.sProxy = SProxyStrategy::Icosa;
  o.sCheck = SCheckStrategy::Icosa;
  o.rCheck = RCheckStrategy::Icosa;
  EXPECT_EQ(makeSProxy(o, small).size(), 80) << "icosa does not depend on n";
  EXPECT_EQ(makeSCheck(o, big).size(), 320);
  EXPECT_EQ(makeRCheck(o, small).size(), 320);

  o.proxies = 81;  // the smallest 20 * 4^k reaching the count
  o.checks = 240;
  EXPECT_EQ(makeSProxy(o, big).size(), 320);
  EXPECT_EQ(makeRProxy(o, big).size(), 320);
  EXPECT_EQ(makeSCheck(o, big).size(), 320);
  o.sCheck = SCheckStrategy::IcosaXyz;
  EXPECT_EQ(makeSCheck(o, big).size(), 240) << "240 / 3 = 80 locations, x3";
}

TEST(SurfaceBox, SurfacesAroundTheBoxAtTheRadiusFacingIt) {
  const BoxPatches box = fewPatches();
  for (double radius : {kSeedSurfaceRadius, kFmmSurfaceRadius}) {
    SurfaceOptions o;
    o.radius = radius;
    o.sCheck = SCheckStrategy::Icosa;
    for (const Surface& s : {makeSCheck(o, box), makeRProxy(o, box)}) {
      EXPECT_TRUE(s.patch.empty());
      for (Index i = 0; i < s.size(); ++i) {
        const Vec3 toCentre = kCentre - s.centre.row(i).transpose();
        ASSERT_NEAR(toCentre.norm(), radius * kHalfWidth, kTol * kHalfWidth);
        ASSERT_NEAR(s.normal.row(i).dot(toCentre.normalized()), 1.0, kTol) << "faces the box";
      }
    }
  }
}

// Three co-located triangles per location, X then Y then Z, each facing the
// half-space that holds the box centre; +axis where the location lies in
// the plane through the centre (the documented tie).
TEST(SurfaceBox, XyzChecksFaceTheBoxAlongEachAxis) {
  const BoxPatches box = fewPatches();
  const SurfaceOptions o;  // icosa-xyz
  const Surface s = makeSCheck(o, box);
  ASSERT_EQ(s.size() % 3, 0);
  const double radius = o.radius * kHalfWidth;
  for (Index loc = 0; loc < s.size() / 3; ++loc) {
    for (int a = 0; a < 3; ++a) {
      const Index row = 3 * loc + a;
      EXPECT_EQ(s.centre.row(row), s.centre.row(3 * loc));
      EXPECT_EQ(s.area(row), s.area(3 * loc));
      const Vec3 n = s.normal.row(row).transpose();
      EXPECT_EQ(std::abs(n(a)), 1.0);
      EXPECT_EQ(n.squaredNorm(), 1.0) << "a unit axis vector";
      const double offset = s.centre(row, a) - kCentre(a);
      const double facing = n(a) * -offset;  // > 0: towards the centre
      if (std::abs(offset) > 1e-12 * radius) {
        EXPECT_GT(facing, 0.0) << "location " << loc << " axis " << a;
      } else {
        EXPECT_EQ(n(a), 1.0) << "tie: +axis";
      }
    }
  }
  // The locations are the icosa check surface's, area and all
  SurfaceOptions plain = o;
  plain.sCheck = SCheckStrategy::Icosa;
  plain.checks = 107;  // ceil(320 / 3)
  const Surface icosa = makeSCheck(plain, box);
  ASSERT_EQ(3 * icosa.size(), s.size());
  for (Index loc = 0; loc < icosa.size(); ++loc) {
    EXPECT_EQ(s.centre.row(3 * loc), icosa.centre.row(loc));
    EXPECT_EQ(s.area(3 * loc), icosa.area(loc));
  }
}

// Tightly fitted surfaces (S-proxy icosa, R-check icosa) enclose every patch
// and face outward from the patches' centroid.
TEST(SurfaceBox, TightSurfacesEncloseThePatchesFacingOutward) {
  const BoxPatches box = expansion_test::cornerAndBall(kCentre, kHalfWidth);
  const Sphere sphere = tightSphere(box.patches);
  const Vec3 centroid = box.patches.centre.colwise().mean().transpose();
  EXPECT_LT((sphere.centre - centroid).norm(), kTol * kHalfWidth);
  for (Index i = 0; i < box.patches.size(); ++i) {
    EXPECT_LT((box.patches.centre.row(i).transpose() - sphere.centre).norm(), sphere.radius);
  }
  // Tight: no farther out than the box's outer radius plus a patch size
  EXPECT_LT(sphere.radius, (std::sqrt(3.0) + 0.2) * kHalfWidth);

  SurfaceOptions o;
  o.sProxy = SProxyStrategy::Icosa;
  o.rCheck = RCheckStrategy::Icosa;
  for (const Surface& s : {makeSProxy(o, box), makeRCheck(o, box)}) {
    for (Index i = 0; i < s.size(); ++i) {
      const Vec3 out = s.centre.row(i).transpose() - sphere.centre;
      ASSERT_NEAR(out.norm(), sphere.radius, kTol * sphere.radius);
      ASSERT_NEAR(s.normal.row(i).dot(out.normalized()), 1.0, kTol) << "faces outward";
    }
  }
}

// Subset triangles are the box's own patches, copied exactly, with .patch
// valid and distinct.
TEST(SurfaceBox, SubsetTrianglesAreTheBoxsOwnPatches) {
  const BoxPatches box = expansion_test::cornerAndBall(kCentre, kHalfWidth);
  const SurfaceOptions o;  // subset S-proxy and R-check
  for (const Surface& s : {makeSProxy(o, box), makeRCheck(o, box)}) {
    ASSERT_EQ(static_cast<Index>(s.patch.size()), s.size());
    std::set<Index> seen;
    for (Index k = 0; k < s.size(); ++k) {
      const Index i = s.patch[static_cast<std::size_t>(k)];
      ASSERT_GE(i, 0);
      ASSERT_LT(i, box.patches.size());
      EXPECT_TRUE(seen.insert(i).second) << "patch " << i << " twice";
      EXPECT_EQ(s.centre.row(k), box.patches.centre.row(i));
      EXPECT_EQ(s.normal.row(k), box.patches.normal.row(i));
      EXPECT_EQ(s.area(k), box.patches.area(i));
    }
  }
}

TEST(SurfaceBox, RejectsAnEmptyOrFlatBox) {
  const SurfaceOptions o;
  BoxPatches box = fewPatches();
  box.halfWidth = 0.0;
  EXPECT_THROW(makeSCheck(o, box), std::invalid_argument);
  BoxPatches empty{kCentre, kHalfWidth, Surface{}};
  EXPECT_THROW(makeSProxy(o, empty), std::invalid_argument);
  EXPECT_THROW(makeRCheck(o, empty), std::invalid_argument);
}

}  // namespace
}  // namespace radfmm
