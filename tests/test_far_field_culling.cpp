// The far field's culling proof (visibility/far_field_culling.cpp,
// far_field_own_shape.cpp, box_pair_hull.cpp; issue 12): culled(a, b)
// must mean that no segment between the two groups' patches is cut, so
// the per-pair rule gives V = 1 to every pair that exchanges light. Checked
// against brute force on random groups of scenes C and D, and on a twisted
// wall standing on a floor, where the capsule proof of before culled
// nothing.

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <array>
#include <random>
#include <vector>

#include "scene_fields.hpp"
#include "square_plates.hpp"
#include "visibility/box_pair_hull.hpp"
#include "visibility/far_field_classifier.hpp"
#include "visibility/occlusion_audit.hpp"
#include "visibility/occlusion_scene.hpp"
#include "visibility/pair_visibility.hpp"
#include "visibility/plane_crossings.hpp"

namespace radfmm {
namespace {

// Barycentric points inside a triangle: the centroid, three near the
// corners, three near the edges' midpoints (away from the edges, as the
// rule's own samples are).
const std::array<std::array<double, 3>, 7> kPoints = {{{1.0 / 3, 1.0 / 3, 1.0 / 3},
                                                       {0.8, 0.1, 0.1},
                                                       {0.1, 0.8, 0.1},
                                                       {0.1, 0.1, 0.8},
                                                       {0.45, 0.45, 0.1},
                                                       {0.1, 0.45, 0.45},
                                                       {0.45, 0.1, 0.45}}};

Vec3 pointOn(const Patches& p, Index i, const std::array<double, 3>& w) {
  Vec3 x = Vec3::Zero();
  for (int c = 0; c < 3; ++c) x += w[static_cast<std::size_t>(c)] * p.vertices.row(i).segment<3>(3 * c).transpose();
  return x;
}

// Brute force over a culled pair: the patch pairs that can exchange light
// (each centre in front of the other's plane beyond rounding, the point
// rule's test) and whose V under the per-pair rule (16 rays) is below 1,
// and the segments between the 7 x 7 points of each patch pair that face
// each other pointwise and are cut. Both must be 0: the proof allows no
// cut at all (its only slack is the tracer's own: kSegmentEnds and the end
// triangles left out).
struct Violations {
  long long pairs = 0, segments = 0, checked = 0;
};

Violations bruteForce(const Patches& p, const OcclusionScene& scene, const PairVisibility& v,
                      std::span<const Index> a, std::span<const Index> b) {
  Violations out;
  std::vector<SegmentQuery> queries;
  for (Index i : a) {
    for (Index j : b) {
      if (i == j) continue;
      const Vec3 d = p.centre.row(j) - p.centre.row(i);
      const double tol = 1e-9 * d.norm();
      if (p.normal.row(i).dot(d) > tol && p.normal.row(j).dot(d) < -tol && v(i, j) < 1.0) ++out.pairs;
      for (const auto& wi : kPoints) {
        const Vec3 x = pointOn(p, i, wi);
        for (const auto& wj : kPoints) {
          const Vec3 y = pointOn(p, j, wj);
          const Vec3 e = y - x;
          const double t = 1e-9 * e.norm();
          if (p.normal.row(i).dot(e) > t && p.normal.row(j).dot(e) < -t) {
            queries.push_back(scene.query(i, x, j, y));
          }
        }
      }
    }
  }
  std::vector<std::uint8_t> hit(queries.size());
  scene.occluded(queries, hit);
  out.segments = std::count(hit.begin(), hit.end(), std::uint8_t{1});
  out.checked = static_cast<long long>(queries.size());
  return out;
}

// Groups of the k patches nearest a random patch's centre (k = 1 .. 16, the
// shapes mixed as in a tree's nodes), on scenes C (its twisted left wall,
// the blocks) and D; random pairs among them. Every pair culled passes the
// brute force, and the share culled has a floor, so that a proof that culls
// little does not pass silently.
TEST(FarFieldCulling, CulledGroupPairsAreFreeByBruteForce) {
  for (const char* file : {"c.json", "d.json"}) {
    const GeneratedScene& s = testing::cachedScene(file, 1500);
    const Patches& p = s.patches;
    const OcclusionScene scene(p);
    const OcclusionAudit audit = auditOcclusion(p, s.shapeNames);
    const PairVisibility visibility(p, scene, 16);
    std::mt19937 rng(12);  // fixed seed: the same groups every run
    std::uniform_int_distribution<Index> patch(0, p.size() - 1);
    const std::array<int, 5> sizes = {1, 2, 4, 8, 16};
    std::vector<Index> ids, begin{0};
    for (int g = 0; g < 200; ++g) {
      const Vec3 c = p.centre.row(patch(rng)).transpose();
      std::vector<Index> order(static_cast<std::size_t>(p.size()));
      for (Index i = 0; i < p.size(); ++i) order[static_cast<std::size_t>(i)] = i;
      const auto k = static_cast<std::size_t>(sizes[static_cast<std::size_t>(g) % sizes.size()]);
      std::partial_sort(order.begin(), order.begin() + static_cast<long>(k), order.end(), [&](Index i, Index j) {
        return (p.centre.row(i).transpose() - c).squaredNorm() < (p.centre.row(j).transpose() - c).squaredNorm();
      });
      ids.insert(ids.end(), order.begin(), order.begin() + static_cast<long>(k));
      begin.push_back(static_cast<Index>(ids.size()));
    }
    const FarFieldClassifier classifier(p, scene, audit, ids, begin, &visibility);
    std::uniform_int_distribution<int> group(0, classifier.groups() - 1);
    long long culled = 0, tried = 0, checked = 0;
    Violations bad;
    for (int k = 0; k < 3000; ++k) {
      const int a = group(rng), b = group(rng);
      if (a == b) continue;
      ++tried;
      if (!classifier.culled(a, b)) continue;
      ++culled;
      const Violations v = bruteForce(p, scene, visibility, classifier.group(a), classifier.group(b));
      bad.pairs += v.pairs;
      bad.segments += v.segments;
      checked += v.checked;
    }
    EXPECT_EQ(bad.pairs, 0) << file << ": culled patch pairs with V < 1 under the per-pair rule";
    EXPECT_EQ(bad.segments, 0) << file << ": culled segments cut (of " << checked << ")";
    // The share culled: 0.32 on C and 0.35 on D; 0.20 and 0.23 with the
    // proof of 303c684 (capsule and box corners), which this floor fails
    EXPECT_GT(static_cast<double>(culled), 0.28 * static_cast<double>(tried))
        << file << ": " << culled << " of " << tried << " culled";
    std::printf("%s: %lld of %lld pairs culled, %lld segments checked\n", file, culled, tried, checked);
  }
}

// A room's corner after scene C's measured left wall: a floor (y = 0,
// facing up), a ceiling (y = 1, facing down) and a wall between them along
// x ~ 1 (facing -x), its bottom edge slanted by -twist in x over its depth,
// its top edge pushed out by +twist: the wall is a twisted quad, and as
// floor and ceiling touch its two skew edges no plane parts it from both,
// so the audit lists it as a cutter of floor-ceiling segments.
struct TwistedRoom {
  Patches patches;
  std::vector<std::string> names = {"floor", "wall", "ceiling"};
  std::vector<Index> strip, ceiling;  // the floor along the wall; the ceiling's half away from it
};

TwistedRoom twistedRoom(double twist) {
  std::vector<std::array<double, 9>> t;
  std::vector<int> shape;
  testing::addBilinear(t, shape, 0, 8, Vec3(0, 0, 0), Vec3(0, 0, 1), Vec3(1 - twist, 0, 1), Vec3(1, 0, 0));
  testing::addBilinear(t, shape, 1, 8, Vec3(1, 0, 0), Vec3(1 - twist, 0, 1), Vec3(1 + twist, 1, 1),
              Vec3(1 + twist, 1, 0));
  testing::addBilinear(t, shape, 2, 8, Vec3(0, 1, 0), Vec3(1 + twist, 1, 0), Vec3(1 + twist, 1, 1),
              Vec3(0, 1, 1));
  TwistedRoom r;
  r.patches = testing::platePatches(t, shape, 2, r.names);
  for (Index i = 0; i < r.patches.size(); ++i) {
    const int s = r.patches.shape[static_cast<std::size_t>(i)];
    if (s == 0 && r.patches.centre(i, 0) > 1.0 - 1.0 / 8 - twist) r.strip.push_back(i);
    if (s == 2 && r.patches.centre(i, 0) < 0.5) r.ceiling.push_back(i);
  }
  return r;
}

// The two groups (strip, ceiling half) of a twisted room.
std::pair<std::vector<Index>, std::vector<Index>> stripAndCeiling(const TwistedRoom& r) {
  std::vector<Index> ids = r.strip;
  ids.insert(ids.end(), r.ceiling.begin(), r.ceiling.end());
  return {ids, {0, static_cast<Index>(r.strip.size()), static_cast<Index>(ids.size())}};
}

// The floor's patches along the wall against the ceiling's half away from
// it, the wall twisted by 2e-4 of the room: the wall's triangles that
// touch the floor's edge at one corner only have planes a hair (~2e-5 of
// the room) off that edge, so the strip's
// box (and vertices) straddle them, and the capsule around the two groups
// reaches the wall: the proof of before (capsule and box corners) did not
// cull the pair. Now the ceiling lies strictly in front of those planes,
// and the segments from the strip cross them within 1e-4 of their length
// from the strip (the part the tracer leaves out) or out of the triangles'
// reach: culled, and brute force agrees. Checked to fail on the code of
// 303c684.
TEST(FarFieldCulling, AFloorStripAlongATwistedWallIsCulled) {
  const TwistedRoom r = twistedRoom(2e-4);
  const Patches& p = r.patches;
  const OcclusionScene scene(p);
  const OcclusionAudit audit = auditOcclusion(p, r.names);
  ASSERT_FALSE(audit.cuttersOf(0, 2).empty());  // the wall may cut floor-ceiling segments
  const auto [ids, begin] = stripAndCeiling(r);
  const PairVisibility visibility(p, scene, 16);
  const FarFieldClassifier c(p, scene, audit, ids, begin, &visibility);
  EXPECT_TRUE(c.culled(0, 1));
  EXPECT_TRUE(c.culled(1, 0));
  const Violations v = bruteForce(p, scene, visibility, c.group(0), c.group(1));
  EXPECT_GT(v.checked, 0);
  EXPECT_EQ(v.pairs, 0);
  EXPECT_EQ(v.segments, 0);
}

// The same room with a wall twisted 500 times more (0.1): the strip's
// segments to the ceiling now cross the planes of the wall's corner-
// touching triangles up to ~1e-2 of their length out, beyond the traced-out ends
// and inside the triangles' reach: not culled (the proof does not stretch
// with the twist).
TEST(FarFieldCulling, AStronglyTwistedWallIsNotCulled) {
  const TwistedRoom r = twistedRoom(0.1);
  const Patches& p = r.patches;
  const OcclusionScene scene(p);
  const OcclusionAudit audit = auditOcclusion(p, r.names);
  ASSERT_FALSE(audit.cuttersOf(0, 2).empty());
  const auto [ids, begin] = stripAndCeiling(r);
  const FarFieldClassifier c(p, scene, audit, ids, begin);
  EXPECT_FALSE(c.culled(0, 1));
}

// The hull of two boxes: its axes separate what lies outside it and keep
// what meets it. Boxes [0, 1]^3 and [3, 4] x [0, 1] x [3, 4]: the point
// (2, 0.5, 2) lies on the segment between their centres (inside); (2, 0.5,
// 0) lies outside the bridging facet x - z = 1 ... by 1 / sqrt 2 along its
// normal, beyond the coordinate axes' reach (inside the union box).
TEST(FarFieldCulling, BoxPairHullSeparatesOnlyWhatLiesOutside) {
  const BoxPairHull h(Vec3(0, 0, 0), Vec3(1, 1, 1), Vec3(3, 0, 3), Vec3(4, 1, 4));
  EXPECT_FALSE(h.separatesSphere(Vec3(2, 0.5, 2), 0.0, 0.0));
  EXPECT_TRUE(h.separatesSphere(Vec3(2.5, 0.5, 0.5), 0.0, 0.0));
  // a radius up to the distance to the facet (1 / sqrt 2 = 0.7071) keeps it separated
  EXPECT_TRUE(h.separatesSphere(Vec3(2.5, 0.5, 0.5), 0.70, 0.0));
  EXPECT_FALSE(h.separatesSphere(Vec3(2.5, 0.5, 0.5), 0.72, 0.0));
  // a triangle crossing the shaft, none of its corners inside
  EXPECT_FALSE(h.separatesTriangle(Vec3(2, -1, 2), Vec3(2, 2, 1), Vec3(2, 2, 3), 0.0));
  EXPECT_TRUE(h.separatesTriangle(Vec3(2.5, -1, 0.2), Vec3(2.6, 2, 0.3), Vec3(3.2, 2, 0.1), 0.0));
}

// Segments from the box [0, 1]^2 x [0, 2] clipped to z >= 0.5 down to the
// box [0, 1]^2 x [-2, -1] cross the plane z = 0 inside [0, 1]^2 (both boxes
// stand over it): a triangle of that plane beyond x = 1 + margin is missed,
// one reaching into the square is not, nor one 0.5e-6 beyond with a margin
// of 1e-6.
TEST(FarFieldCulling, PlaneCrossingsMissOnlyTrianglesOutsideTheirHull) {
  const Vec3 n(0, 0, 1);
  std::array<Vec3, 20> p, q;
  const int np = clipBox(Vec3(0, 0, 0), Vec3(1, 1, 2), n, 0.0, 1.0, 0.5, p);
  const int nq = clipBox(Vec3(0, 0, -2), Vec3(1, 1, -1), n, 0.0, -1.0, 1.0, q);
  EXPECT_EQ(np, 8);  // 4 corners at z = 2 and 4 edge crossings of z = 0.5
  EXPECT_EQ(nq, 8);  // all 8 corners (-z >= 1 throughout)
  const std::span<const Vec3> ps(p.data(), static_cast<std::size_t>(np)), qs(q.data(), static_cast<std::size_t>(nq));
  EXPECT_TRUE(crossingsMissTriangle({Vec3(2, 0, 0), Vec3(3, 0, 0), Vec3(2, 1, 0)}, n, 0.0, ps, qs, 1e-6));
  EXPECT_FALSE(crossingsMissTriangle({Vec3(0.5, 0.5, 0), Vec3(3, 0.5, 0), Vec3(0.5, 3, 0)}, n, 0.0, ps, qs, 1e-6));
  EXPECT_FALSE(crossingsMissTriangle({Vec3(1 + 0.5e-6, 0, 0), Vec3(3, 0, 0), Vec3(1 + 0.5e-6, 1, 0)}, n, 0.0, ps,
                                     qs, 1e-6));
}

}  // namespace
}  // namespace radfmm
