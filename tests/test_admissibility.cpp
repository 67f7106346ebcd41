// Clamp-aware admissibility (boxes/admissibility.hpp) against brute force:
// a pair called facing has no clamped patch pair, a pair called zero has no
// pair where both clamps are open, on random node pairs and on node pairs of
// the normal-split trees of scenes A and B.

#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <string>

#include "boxes/admissibility.hpp"
#include "boxes/normal_split.hpp"
#include "scene_tree.hpp"

namespace radfmm {
namespace {

size_t at(int i) { return static_cast<size_t>(i); }

// Brute force over every patch pair of (target, source) in double: are both
// clamps open everywhere (facing), or is one of them shut everywhere
// (zero, up to kZeroCosineTolerance of the pair's |d|max, the rule's stated
// tolerance)?
struct Truth {
  bool allFacing = true;
  bool aShut = true, bShut = true;
};

Truth bruteForce(const BoxTree& t, const Vec3Field& c, const Vec3Field& n, int target, int source,
                 double dMax) {
  Truth truth;
  const double tiny = kZeroCosineTolerance * dMax;
  for (Index r = t.patchBegin[at(target)]; r < t.patchEnd[at(target)]; ++r) {
    const Index i = t.order[static_cast<size_t>(r)];
    for (Index s = t.patchBegin[at(source)]; s < t.patchEnd[at(source)]; ++s) {
      const Index j = t.order[static_cast<size_t>(s)];
      const Vec3 d = (c.row(j) - c.row(i)).transpose();
      const double a = n.row(i).dot(d.transpose()), b = -n.row(j).dot(d.transpose());
      if (!(a > 0.0 && b > 0.0)) truth.allFacing = false;
      if (a > tiny) truth.aShut = false;
      if (b > tiny) truth.bShut = false;
    }
  }
  return truth;
}

struct Counts {
  int zero = 0, facing = 0, mixed = 0;
};

void expectAgrees(const BoxTree& t, const NodeBoxes& boxes, const Vec3Field& c, const Vec3Field& n,
                  int target, int source, Counts& counts) {
  const PairBounds bounds = pairBounds(boxes, target, source);
  const PairClass cls = classify(bounds);
  const Truth truth = bruteForce(t, c, n, target, source, bounds.dMax);
  switch (cls) {
    case PairClass::Zero:
      ++counts.zero;
      EXPECT_TRUE(truth.aShut || truth.bShut) << "zero pair " << target << " <- " << source;
      break;
    case PairClass::Facing:
      ++counts.facing;
      EXPECT_TRUE(truth.allFacing) << "facing pair " << target << " <- " << source;
      break;
    case PairClass::Mixed: ++counts.mixed; break;
  }
}

// Two nodes as the leaves of a root: node 1 holds rows [0, m), node 2 rows [m, 2m).
BoxTree twoLeaves(Index m) {
  BoxTree t;
  for (int k = 0; k < 3; ++k) {
    t.centre.push_back(Vec3::Zero());
    t.halfWidth.push_back(1.0);
    t.level.push_back(k == 0 ? 0 : 1);
    t.cell.push_back({0, 0, 0});
    t.parent.push_back(k == 0 ? -1 : 0);
    t.childBegin.push_back(k == 0 ? 1 : 3);
    t.childEnd.push_back(k == 0 ? 3 : 3);
    t.leafIndex.push_back(k - 1);
  }
  t.patchBegin = {0, 0, m};
  t.patchEnd = {2 * m, m, 2 * m};
  t.leaves = {1, 2};
  for (Index r = 0; r < 2 * m; ++r) t.order.push_back(r);
  return t;
}

TEST(Admissibility, RandomNodePairsAgreeWithBruteForce) {
  // Clusters of 30 centres in random boxes, normals within a random cone
  // (half-angle up to 60 degrees) of a random axis or of the direction to
  // the other cluster; every third trial puts
  // both clusters on one plane z = z0 with the normal exactly +z (a wall in
  // two pieces, at any gap, touching included), which must come out zero.
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const Index m = 30;
  const BoxTree t = twoLeaves(m);
  Counts counts;
  int coplanarZero = 0, coplanarTrials = 0;
  for (int trial = 0; trial < 600; ++trial) {
    Vec3Field c(2 * m, 3), n(2 * m, 3);
    const bool coplanar = trial % 3 == 0;
    const double z0 = u(rng);
    // Every other trial aims each cluster's normals at the other (facing
    // pairs are otherwise rare), the rest are random directions
    const Vec3 mids[2] = {Vec3(u(rng), u(rng), u(rng)), Vec3(u(rng), u(rng), u(rng))};
    const bool aimed = trial % 2 == 0;
    for (int node = 0; node < 2; ++node) {
      const Vec3 mid = mids[node];
      const double size = 0.05 + 0.4 * (u(rng) + 1.0);
      Vec3 axis = aimed ? Vec3(mids[1 - node] - mid).normalized() + 0.3 * Vec3(u(rng), u(rng), u(rng))
                        : Vec3(u(rng), u(rng), u(rng));
      axis.normalize();
      const double spread = 0.5 * (u(rng) + 1.0);
      for (Index k = node * m; k < (node + 1) * m; ++k) {
        c.row(k) = (mid + 0.5 * size * Vec3(u(rng), u(rng), u(rng))).transpose();
        if (coplanar) {
          c(k, 2) = z0;
          n.row(k) = Vec3::UnitZ().transpose();
        } else {
          n.row(k) = (axis + spread * Vec3(u(rng), u(rng), u(rng))).normalized().transpose();
        }
      }
    }
    const NodeBoxes boxes = nodeBoxes(t, c, n);
    expectAgrees(t, boxes, c, n, 1, 2, counts);
    expectAgrees(t, boxes, c, n, 2, 1, counts);
    expectAgrees(t, boxes, c, n, 1, 1, counts);  // a node with itself
    if (coplanar) {
      coplanarTrials += 3;
      for (auto [a, b] : {std::pair{1, 2}, {2, 1}, {1, 1}}) coplanarZero += classifyPair(boxes, a, b) == PairClass::Zero;
    }
  }
  EXPECT_EQ(coplanarZero, coplanarTrials) << "coplanar pieces of one wall are exactly zero";
  // The test means something only if every class occurs
  EXPECT_GT(counts.facing, 20);
  EXPECT_GT(counts.mixed, 20);
  EXPECT_GT(counts.zero, coplanarTrials);
}

using testing::SceneTree;
using testing::sceneTree;

TEST(Admissibility, SceneNodePairsAgreeWithBruteForce) {
  for (const char* file : {"b.json", "a.json"}) {
    SCOPED_TRACE(file);
    const SceneTree s = sceneTree(file, 3000, 16);
    const BoxTree& t = s.split.tree;
    std::mt19937_64 rng(5);
    std::uniform_int_distribution<int> pick(0, t.nodes() - 1);
    Counts counts;
    for (int k = 0; k < 3000; ++k) expectAgrees(t, s.boxes, s.centres, s.normals, pick(rng), pick(rng), counts);
    EXPECT_GT(counts.facing, 100);
    EXPECT_GT(counts.zero, 100);
  }
}

TEST(Admissibility, SceneBFloorIsZeroAgainstItselfAtEveryNode) {
  // The floor (y = 0, normal exactly +y, the only +y class patches of scene
  // B) against itself: every node pair of its tree, neighbours and the node
  // with itself included, is proved zero by the box bound.
  const SceneTree s = sceneTree("b.json", 3000, 16);
  const BoxTree& t = s.split.tree;
  int floorRoot = -1;
  for (size_t r = 0; r < s.split.roots.size(); ++r) {
    if (s.split.rootClass[r] == normalClass(Vec3::UnitY())) floorRoot = s.split.roots[r];
  }
  ASSERT_GE(floorRoot, 0);
  int end = t.nodes();  // the floor's nodes run to the next class's root
  for (int root : s.split.roots) {
    if (root > floorRoot) end = std::min(end, root);
  }
  ASSERT_GT(end - floorRoot, 10);
  for (int a = floorRoot; a < end; ++a) {
    for (int b = floorRoot; b < end; ++b) {
      ASSERT_EQ(classifyPair(s.boxes, a, b), PairClass::Zero) << a << " <- " << b;
    }
  }
}

TEST(NormalSplit, EveryNodeHoldsOneNormalClass) {
  const SceneTree s = sceneTree("a.json", 3000, 16);
  const BoxTree& t = s.split.tree;
  ASSERT_EQ(static_cast<Index>(t.order.size()), s.centres.rows());
  for (size_t r = 0; r < s.split.roots.size(); ++r) {
    const int root = s.split.roots[r];
    for (Index row = t.patchBegin[at(root)]; row < t.patchEnd[at(root)]; ++row) {
      EXPECT_EQ(normalClass(s.normals.row(t.order[static_cast<size_t>(row)]).transpose()), s.split.rootClass[r]);
    }
  }
  // Every patch in exactly one leaf
  std::vector<int> seen(static_cast<size_t>(s.centres.rows()), 0);
  for (int leaf : t.leaves) {
    for (Index row = t.patchBegin[at(leaf)]; row < t.patchEnd[at(leaf)]; ++row) ++seen[static_cast<size_t>(t.order[static_cast<size_t>(row)])];
  }
  for (int v : seen) EXPECT_EQ(v, 1);
}

}  // namespace
}  // namespace radfmm
