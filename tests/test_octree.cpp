// The adaptive octree and its lists (method.md, section 5; Ying, Biros and
// Zorin 2004): the tree partitions the patches in nested cubes, and through
// U, V, W and X every target leaf meets every source leaf exactly once.
// Every check here is exact (integer cells, counts) unless it says otherwise.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "boxes/node_bounds.hpp"
#include "boxes/octree.hpp"
#include "boxes/octree_lists.hpp"
#include "core/error.hpp"
#include "scene/random_patches.hpp"

namespace radfmm {
namespace {

// Uniform points in the unit cube, and a cluster 1e-4 wide at one corner
// holding as many more: leaves then range over many levels, which is what
// W and X are for.
Vec3Field clusteredCloud(Index n, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  Vec3Field c(2 * n, 3);
  for (Index i = 0; i < 2 * n; ++i) {
    const double scale = i < n ? 1.0 : 1e-4;
    for (int d = 0; d < 3; ++d) c(i, d) = 0.1 + scale * unit(rng);
  }
  return c;
}

size_t at(int node) { return static_cast<size_t>(node); }

void expectTreeInvariants(const BoxTree& t, const Vec3Field& centres, int leafSize, const char* what) {
  SCOPED_TRACE(what);
  const Index n = centres.rows();
  ASSERT_EQ(static_cast<Index>(t.order.size()), n);
  std::vector<int> seen(static_cast<size_t>(n), 0);
  for (Index id : t.order) ++seen[static_cast<size_t>(id)];
  EXPECT_TRUE(std::all_of(seen.begin(), seen.end(), [](int s) { return s == 1; })) << "order is a permutation";
  EXPECT_EQ(t.patchBegin[0], 0);
  EXPECT_EQ(t.patchEnd[0], n);
  for (int node = 0; node < t.nodes(); ++node) {
    EXPECT_GT(t.patchesIn(node), 0) << "no empty node";
    if (node > 0) {
      const int p = t.parent[at(node)];
      EXPECT_LT(p, node) << "parents precede children";
      EXPECT_GE(node, t.childBegin[at(p)]);
      EXPECT_LT(node, t.childEnd[at(p)]);
      EXPECT_EQ(t.level[at(node)], t.level[at(p)] + 1);
      for (int d = 0; d < 3; ++d) EXPECT_EQ(t.cell[at(node)][d] >> 1, t.cell[at(p)][d]) << "child inside parent";
      EXPECT_EQ(t.halfWidth[at(node)], 0.5 * t.halfWidth[at(p)]);  // exact: a power of two
    }
    if (t.isLeaf(node)) {
      // Leaves hold at most leafSize patches unless they could not be split
      const bool capped = t.level[at(node)] == kMaxOctreeDepth;
      if (!capped) {
        EXPECT_LE(t.patchesIn(node), leafSize) << "leaf " << node;
      }
      continue;
    }
    // Children partition the parent's rows, in order
    Index r = t.patchBegin[at(node)];
    for (int c = t.childBegin[at(node)]; c < t.childEnd[at(node)]; ++c) {
      EXPECT_EQ(t.parent[at(c)], node);
      EXPECT_EQ(t.patchBegin[at(c)], r);
      r = t.patchEnd[at(c)];
    }
    EXPECT_EQ(r, t.patchEnd[at(node)]);
  }
  // Leaves partition the rows in order: every patch in exactly one leaf
  Index r = 0;
  for (size_t l = 0; l < t.leaves.size(); ++l) {
    const int leaf = t.leaves[l];
    EXPECT_TRUE(t.isLeaf(leaf));
    EXPECT_EQ(t.leafIndex[at(leaf)], static_cast<int>(l));
    EXPECT_EQ(t.patchBegin[at(leaf)], r);
    r = t.patchEnd[at(leaf)];
  }
  EXPECT_EQ(r, n);
  // Each leaf's centres lie in its cube; 1e-12 of the cube for the rounding
  // of centre +- halfWidth (the cube edge is an exact binary fraction of the
  // root, its position carries the root corner's rounding)
  for (int leaf : t.leaves) {
    for (Index row = t.patchBegin[at(leaf)]; row < t.patchEnd[at(leaf)]; ++row) {
      const Vec3 gap = (centres.row(t.order[static_cast<size_t>(row)]).transpose() - t.centre[at(leaf)]).cwiseAbs();
      EXPECT_LE(gap.maxCoeff(), t.halfWidth[at(leaf)] + 1e-12 * t.halfWidth[0]);
    }
  }
}

// Counts, for each target leaf t and source leaf s, the ways t meets s:
// s in U(t); b in V(a), a ancestor-or-self of t, b of s (b's multipole
// covers s, a's local expansion reaches t); b in W(t), b ancestor-or-self
// of s; s in X(a), a ancestor-or-self of t. Asserts exactly one.
void expectEveryPairExactlyOnce(const BoxTree& t, const OctreeLists& lists, const char* what) {
  SCOPED_TRACE(what);
  const auto nodes = static_cast<size_t>(t.nodes());
  Index pairsChecked = 0;
  for (int target : t.leaves) {
    std::vector<int> direct(nodes, 0), viaNode(nodes, 0), viaX(nodes, 0);
    for (int s : lists.u.of(target)) ++direct[at(s)];
    for (int b : lists.w.of(target)) ++viaNode[at(b)];
    for (int a = target; a >= 0; a = t.parent[at(a)]) {
      for (int b : lists.v.of(a)) ++viaNode[at(b)];
      for (int s : lists.x.of(a)) ++viaX[at(s)];
    }
    Index patches = 0;
    for (int s : t.leaves) {
      int met = direct[at(s)] + viaX[at(s)];
      for (int b = s; b >= 0; b = t.parent[at(b)]) met += viaNode[at(b)];
      EXPECT_EQ(met, 1) << "target leaf " << target << " source leaf " << s;
      patches += met * t.patchesIn(s);
      ++pairsChecked;
    }
    EXPECT_EQ(patches, t.patchesIn(0)) << "unit densities: target " << target << " receives every patch once";
  }
  EXPECT_EQ(pairsChecked, static_cast<Index>(t.leaves.size() * t.leaves.size()));
}

// Largest coordinate gap between two nodes' cubes from their centres and
// half-widths (geometry, independent of the integer cells): <= 0 when the
// closed cubes meet. Rounding is 1e-12 of the root; a gap between
// non-adjacent nodes is at least the finer node's side.
double axisGap(const BoxTree& t, int a, int b) {
  const Vec3 d = (t.centre[at(a)] - t.centre[at(b)]).cwiseAbs();
  return d.maxCoeff() - t.halfWidth[at(a)] - t.halfWidth[at(b)];
}

// What each list holds, by its definition
void expectListShapes(const BoxTree& t, const OctreeLists& l) {
  const double rounding = 1e-12 * t.halfWidth[0];
  for (int b = 0; b < t.nodes(); ++b) {
    for (int s : l.u.of(b)) {
      EXPECT_TRUE(t.isLeaf(s) && adjacent(t, b, s));
      EXPECT_LE(axisGap(t, b, s), rounding) << "U: cubes meet";
    }
    for (int s : l.v.of(b)) EXPECT_GE(axisGap(t, b, s), 2 * t.halfWidth[at(b)] - rounding) << "V: one box apart";
    for (int s : l.w.of(b)) EXPECT_GE(axisGap(t, b, s), 2 * t.halfWidth[at(s)] - rounding) << "W: separated";
    if (!t.isLeaf(b)) {
      EXPECT_TRUE(l.u.of(b).empty());
      EXPECT_TRUE(l.w.of(b).empty());
    }
    for (int s : l.v.of(b)) {
      EXPECT_EQ(t.level[at(s)], t.level[at(b)]);
      EXPECT_FALSE(adjacent(t, b, s));
      EXPECT_TRUE(adjacent(t, t.parent[at(b)], t.parent[at(s)]));
    }
    for (int s : l.w.of(b)) {
      EXPECT_GT(t.level[at(s)], t.level[at(b)]);
      EXPECT_FALSE(adjacent(t, b, s));
      EXPECT_TRUE(adjacent(t, b, t.parent[at(s)]));
    }
    for (int s : l.x.of(b)) {
      EXPECT_TRUE(t.isLeaf(s));
      EXPECT_LT(t.level[at(s)], t.level[at(b)]);
    }
    // V has at most 6^3 - 3^3 = 189 entries (the paper's bound)
    EXPECT_LE(l.v.of(b).size(), 189u);
  }
}

TEST(Octree, RandomCloudsAreNestedPartitions) {
  for (int leafSize : {1, 8, 40}) {
    const Patches p = randomPatches(3000, 17);
    const BoxTree t = adaptiveOctree(p.centre, leafSize);
    expectTreeInvariants(t, p.centre, leafSize, "uniform");
    EXPECT_GE(static_cast<Index>(t.leaves.size()), p.size() / leafSize) << "leaf size " << leafSize;
  }
  const Vec3Field c = clusteredCloud(1500, 3);
  const BoxTree t = adaptiveOctree(c, 20);
  expectTreeInvariants(t, c, 20, "clustered");
  int shallowest = kMaxOctreeDepth, deepest = 0;
  for (int leaf : t.leaves) {
    shallowest = std::min(shallowest, t.level[at(leaf)]);
    deepest = std::max(deepest, t.level[at(leaf)]);
  }
  EXPECT_GE(deepest - shallowest, 10) << "the cluster (1e-4 of the cube) lies ~13 levels down";
}

TEST(Octree, CoincidentCentresStopAtOneLeaf) {
  // 50 equal centres cannot be separated: one root leaf, beyond leafSize
  const Vec3Field c = Vec3Field::Constant(50, 3, 0.25);
  const BoxTree t = adaptiveOctree(c, 4);
  ASSERT_EQ(t.nodes(), 1);
  EXPECT_EQ(t.patchesIn(0), 50);
  // Two coincident pairs far apart: split down to two leaves, no further
  Vec3Field d(8, 3);
  for (Index i = 0; i < 8; ++i) d.row(i) = i < 4 ? Vec3(0, 0, 0).transpose() : Vec3(1, 1, 1).transpose();
  const BoxTree u = adaptiveOctree(d, 1);
  EXPECT_EQ(u.leaves.size(), 2u);
  EXPECT_THROW(adaptiveOctree(d, 0), InputError);
}

TEST(OctreeLists, EveryLeafMeetsEveryLeafExactlyOnce) {
  const Patches p = randomPatches(2000, 23);
  for (int leafSize : {1, 6, 30}) {
    const BoxTree t = adaptiveOctree(p.centre, leafSize);
    const OctreeLists l = octreeLists(t);
    expectListShapes(t, l);
    expectEveryPairExactlyOnce(t, l, "uniform");
    EXPECT_GT(l.v.entries(), 0) << "leaf size " << leafSize;
  }
  const Vec3Field c = clusteredCloud(800, 5);
  for (int leafSize : {1, 10}) {
    const BoxTree t = adaptiveOctree(c, leafSize);
    const OctreeLists l = octreeLists(t);
    expectListShapes(t, l);
    expectEveryPairExactlyOnce(t, l, "clustered");
    // The test exercises every list: leaves of different levels meet
    EXPECT_GT(l.w.entries(), 0) << "leaf size " << leafSize;
    EXPECT_EQ(l.x.entries(), l.w.entries()) << "X is W transposed";
  }
}

TEST(OctreeLists, OneLeafTreeMeetsOnlyItself) {
  const Patches p = randomPatches(100, 2);
  const BoxTree t = adaptiveOctree(p.centre, 100);
  ASSERT_EQ(t.nodes(), 1);
  const OctreeLists l = octreeLists(t);
  ASSERT_EQ(l.u.of(0).size(), 1u);
  EXPECT_EQ(l.u.of(0)[0], 0);
  EXPECT_EQ(l.v.entries() + l.w.entries() + l.x.entries(), 0);
}

TEST(NodeBounds, SpheresAndConesHoldTheirPatches) {
  const Patches p = randomPatches(1500, 31);
  const BoxTree t = adaptiveOctree(p.centre, 10);
  const BoundingSpheres s = boundingSpheres(t, p.centre);
  const NormalCones c = normalCones(t, p.normal);
  for (int node = 0; node < t.nodes(); ++node) {
    // The sphere is never wider than the node's cube's corner sphere; 1e-12
    // relative for rounding of both
    EXPECT_LE(s.radius[at(node)], std::sqrt(3.0) * t.halfWidth[at(node)] * (1 + 1e-12));
    EXPECT_NEAR(c.axis[at(node)].norm(), 1.0, 1e-12);
    for (Index r = t.patchBegin[at(node)]; r < t.patchEnd[at(node)]; ++r) {
      const Index id = t.order[static_cast<size_t>(r)];
      // The same dot product as normalCones; slack for an acos near 0, where
      // 1e-16 in the cosine is 1e-8 in the angle
      EXPECT_LE((p.centre.row(id).transpose() - s.centre[at(node)]).norm(), s.radius[at(node)] * (1 + 1e-12));
      const double angle = std::acos(std::clamp(c.axis[at(node)].dot(p.normal.row(id).transpose()), -1.0, 1.0));
      EXPECT_LE(angle, c.halfAngle[at(node)] + 1e-7);
    }
  }
  // Random orientations: the root's cone is wide
  EXPECT_GT(c.halfAngle[0], 2.0);
  // A closed pair of opposite normals has no axis: the whole sphere
  Vec3Field n(2, 3);
  n << 0, 0, 1, 0, 0, -1;
  Vec3Field cc(2, 3);
  cc << 0, 0, 0, 0, 0, 0;
  const BoxTree two = adaptiveOctree(cc, 2);
  EXPECT_DOUBLE_EQ(normalCones(two, n).halfAngle[0], std::acos(-1.0));
}

}  // namespace
}  // namespace radfmm
