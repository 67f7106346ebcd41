// The ray layer (issue 12, part 1) and pair visibility (part 2) on
// hand-built geometry: a blocker between two triangles, no self-hits where
// every segment leaves a plate of edge-sharing triangles, the same answers
// at scales 1e-3 and 1e3, V symmetric, and the audit's support tree.

#include <gtest/gtest.h>

#include <random>

#include "scene/generate.hpp"
#include "scene/scene_file.hpp"
#include "visibility/occlusion_scene.hpp"
#include "visibility/pair_visibility.hpp"
#include "visibility/support_tree.hpp"

namespace radfmm {
namespace {

using Triangles = Eigen::Matrix<double, Eigen::Dynamic, 9>;

Patches patchesOf(const Triangles& t, double scale = 1.0) {
  const Index n = t.rows();
  std::vector<int> shape(static_cast<std::size_t>(n), 0);
  return makePatches(t * scale, RgbField::Constant(n, 3, 0.5), RgbField::Zero(n, 3), shape,
                     {"all"});
}

// A grid of m x m cells (2 triangles each) on z = height, facing `up` or down.
void addPlate(std::vector<std::array<double, 9>>& out, int m, double height, bool up,
              double x0 = 0.0, double side = 1.0) {
  const double h = side / m;
  for (int a = 0; a < m; ++a) {
    for (int b = 0; b < m; ++b) {
      const double x = x0 + a * h, y = x0 + b * h;
      std::array<double, 3> p00{x, y, height}, p10{x + h, y, height}, p11{x + h, y + h, height},
          p01{x, y + h, height};
      const auto tri = [&](const auto& p, const auto& q, const auto& r) {
        std::array<double, 9> t{};
        const auto& s = up ? q : r;
        const auto& u = up ? r : q;
        for (int d = 0; d < 3; ++d) {
          t[d] = p[d];
          t[3 + d] = s[d];
          t[6 + d] = u[d];
        }
        out.push_back(t);
      };
      tri(p00, p10, p11);
      tri(p00, p11, p01);
    }
  }
}

Triangles toMatrix(const std::vector<std::array<double, 9>>& v) {
  Triangles t(static_cast<Index>(v.size()), 9);
  for (std::size_t i = 0; i < v.size(); ++i) {
    for (int m = 0; m < 9; ++m) t(static_cast<Index>(i), m) = v[i][static_cast<std::size_t>(m)];
  }
  return t;
}

bool centroidsOccluded(const OcclusionScene& s, const Patches& p, Index i, Index j) {
  return s.occluded(s.query(i, p.centre.row(i).transpose(), j, p.centre.row(j).transpose()));
}

TEST(OcclusionScene, ABlockerBetweenTwoTrianglesHidesThemOnlyWhileItIsThere) {
  // Receiver (0) at z = 0 facing up, source (1) at z = 2 facing down, and a
  // blocker (2) at z = 1 either over both or moved aside by 5 units.
  for (const double aside : {0.0, 5.0}) {
    Triangles t(3, 9);
    t.row(0) << 0, 0, 0, 1, 0, 0, 0, 1, 0;
    t.row(1) << 0, 0, 2, 0, 1, 2, 1, 0, 2;
    t.row(2) << -2 + aside, -2, 1, 3 + aside, -2, 1, -2 + aside, 3, 1;
    const Patches p = patchesOf(t);
    const OcclusionScene scene(p);
    EXPECT_EQ(centroidsOccluded(scene, p, 0, 1), aside == 0.0) << "aside " << aside;
    EXPECT_EQ(centroidsOccluded(scene, p, 1, 0), aside == 0.0) << "aside " << aside;
    // Every way of handing the batch to Embree agrees
    std::vector<SegmentQuery> q(40, scene.query(0, p.centre.row(0).transpose(), 1,
                                                p.centre.row(1).transpose()));
    for (RayBatch b : {RayBatch::Single, RayBatch::Packet8, RayBatch::Packet16, RayBatch::Stream}) {
      std::vector<std::uint8_t> out(q.size(), 7);
      scene.occluded(q, out, b);
      for (auto o : out) EXPECT_EQ(o, aside == 0.0 ? 1 : 0) << "batch " << static_cast<int>(b);
    }
  }
}

// Two facing plates of 8 x 8 cells each, 0.25 apart (so that many segments
// graze the plates at 80+ degrees from their normals): no segment between
// sample points of the two plates may be reported occluded. Every end
// triangle shares edges with neighbours in its plane, so a self-hit on the
// ends' neighbours, at any scale, fails this test. Exact: no tolerance.
TEST(OcclusionScene, NoSelfHitsBetweenFacingPlatesAtAnyScale) {
  std::vector<std::array<double, 9>> v;
  addPlate(v, 8, 0.0, true);
  addPlate(v, 8, 0.25, false);
  const Triangles t = toMatrix(v);
  for (const double scale : {1e-3, 1.0, 1e3}) {
    const Patches p = patchesOf(t, scale);
    const OcclusionScene scene(p);
    const PairVisibility vis(p, scene, 16);
    long long hidden = 0;
    for (Index i = 0; i < 128; ++i) {
      for (Index j = 128; j < 256; ++j) hidden += vis(i, j) < 1.0 ? 1 : 0;
    }
    EXPECT_EQ(hidden, 0) << "scale " << scale;
  }
}

// The same occluded scene in millimetres, metres and kilometres: every
// pair's V the same (the kernel frame makes the floats the same).
TEST(PairVisibility, SameAnswersAtScales1em3And1e3) {
  std::vector<std::array<double, 9>> v;
  addPlate(v, 6, 0.0, true);
  addPlate(v, 6, 1.0, false);
  addPlate(v, 3, 0.5, true, 0.3, 0.4);  // a blocker in the middle, both sides hit
  const Triangles t = toMatrix(v);
  std::vector<std::vector<double>> byScale;
  for (const double scale : {1e-3, 1.0, 1e3}) {
    const Patches p = patchesOf(t, scale);
    const OcclusionScene scene(p);
    const PairVisibility vis(p, scene, 4);
    std::vector<double> values;
    for (Index i = 0; i < 72; ++i) {
      for (Index j = 72; j < 144; ++j) values.push_back(vis(i, j));
    }
    byScale.push_back(values);
  }
  EXPECT_EQ(byScale[0], byScale[1]);
  EXPECT_EQ(byScale[1], byScale[2]);
  // and the blocker does hide something, partly
  const auto& b = byScale[1];
  EXPECT_GT(std::count_if(b.begin(), b.end(), [](double x) { return x == 0.0; }), 0);
  EXPECT_GT(std::count_if(b.begin(), b.end(), [](double x) { return x > 0.0 && x < 1.0; }), 0);
}

// V_ij = V_ji exactly (the segments depend on the unordered pair), on
// scene C's blocks and walls, for random pairs.
TEST(PairVisibility, IsSymmetricOnSceneC) {
  const GeneratedScene c =
      generateScene(loadScene(std::string(RADFMM_SOURCE_DIR) + "/scenes/c.json"), 1500);
  const OcclusionScene scene(c.patches);
  std::mt19937_64 rng(12);
  std::uniform_int_distribution<Index> pick(0, c.patches.size() - 1);
  for (const int k : {1, 4, 9}) {
    const PairVisibility vis(c.patches, scene, k);
    int partial = 0;
    for (int m = 0; m < 3000; ++m) {
      const Index i = pick(rng), j = pick(rng);
      if (i == j) continue;
      const double vij = vis(i, j);
      ASSERT_EQ(vij, vis(j, i)) << "pair " << i << ", " << j << ", k = " << k;
      partial += vij > 0.0 && vij < 1.0;
    }
    if (k > 1) {
      EXPECT_GT(partial, 0) << "k = " << k << ": no partly visible pair among 3000";
    }
  }
}

TEST(PairVisibility, StratifiedSamplesAreInsideAndAverageToTheCentroid) {
  for (const int k : {1, 4, 9, 16, 64, 256}) {
    const auto uv = stratifiedSamples(k);
    ASSERT_EQ(static_cast<int>(uv.size()), k);
    double su = 0.0, sv = 0.0;
    for (const auto& p : uv) {
      EXPECT_GT(p[0], 0.0);
      EXPECT_GT(p[1], 0.0);
      EXPECT_LT(p[0] + p[1], 1.0);
      su += p[0];
      sv += p[1];
    }
    // Equal-area cells: their centroids average to the triangle's; rounding only
    EXPECT_NEAR(su / k, 1.0 / 3.0, 1e-12);
    EXPECT_NEAR(sv / k, 1.0 / 3.0, 1e-12);
  }
  EXPECT_THROW(stratifiedSamples(3), std::exception);
}

// The many-ray reference experiments/visibility_samples.sh judges the
// default by is the largest k, 256; no larger: the visibility correction
// keeps a pair's unoccluded count (below k, as only V < 1 is kept) in one
// byte, which k = 289 (up to 288 open) would overflow.
TEST(PairVisibility, TakesUpTo256SamplesAndNoMore) {
  EXPECT_EQ(kMaxVisibilitySamples, 256);
  EXPECT_NO_THROW(checkVisibilitySamples(256));
  EXPECT_THROW(checkVisibilitySamples(289), std::exception);  // 17^2
}

}  // namespace
}  // namespace radfmm

namespace radfmm {
namespace {

// The tree's pruning must never change an answer: against a scan of the
// same points, exactly (the same products, the max of the same doubles).
TEST(SupportTree, AnswersAsAScanDoes) {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> g(0.0, 1.0);
  std::vector<Vec3> points;
  for (int k = 0; k < 3000; ++k) points.emplace_back(g(rng), 0.1 * g(rng), 3.0 * g(rng));
  const SupportTree tree(points);
  for (int m = 0; m < 200; ++m) {
    const Vec3 u(g(rng), g(rng), g(rng));
    double scan = -std::numeric_limits<double>::infinity();
    for (const Vec3& p : points) scan = std::max(scan, u.dot(p));
    ASSERT_EQ(tree.maxAlong(u), scan);
    EXPECT_TRUE(tree.anyAbove(u, scan - 1e-9));
    EXPECT_FALSE(tree.anyAbove(u, scan));
  }
  EXPECT_EQ(SupportTree({}).maxAlong(Vec3::UnitX()), -std::numeric_limits<double>::infinity());
}

}  // namespace
}  // namespace radfmm
