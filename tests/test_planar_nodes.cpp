// Planar nodes (methods/planar_nodes.hpp): which nodes have one normal, and
// that mlfmm's passes taking it (P2M, L2P, per-offset M2L) give the tensor
// form's sums.

#include <gtest/gtest.h>

#include <vector>

#include "boxes/normal_split.hpp"
#include "methods/make_operator.hpp"
#include "methods/mlfmm.hpp"
#include "methods/planar_nodes.hpp"
#include "scene_fields.hpp"

namespace radfmm {
namespace {

// The normals of the sorted rows, in Real
template <typename Real>
std::array<std::vector<Real>, 3> rowNormals(const BoxTree& t, const Vec3Field& normals) {
  std::array<std::vector<Real>, 3> n;
  for (Index id : t.order) {
    for (int d = 0; d < 3; ++d) n[static_cast<size_t>(d)].push_back(static_cast<Real>(normals(id, d)));
  }
  return n;
}

TEST(PlanarNodes, ANodeIsPlanarWhenEveryNormalIsWithinTheTolerance) {
  // Brute force over every node of B's tree (leaves of 16): planar exactly
  // when each row's normal is within kPlanarNormalTolerance of the node's
  // first row's, per component; B has both kinds (flat walls, the bilinear
  // left wall)
  const Patches& p = testing::cachedScene("b.json", 3000).patches;
  const NormalSplitTree split = normalSplitTree(p.centre, p.normal, 16);
  const BoxTree& t = split.tree;
  const auto n = rowNormals<float>(t, p.normal);
  const PlanarNodes planar = planarNodes(t, n[0].data(), n[1].data(), n[2].data());
  Index planarWithMany = 0, notPlanar = 0;
  for (int node = 0; node < t.nodes(); ++node) {
    const auto u = static_cast<size_t>(node);
    bool same = true;
    const auto first = static_cast<size_t>(t.patchBegin[u]);
    for (auto i = first; i < static_cast<size_t>(t.patchEnd[u]); ++i) {
      for (int d = 0; d < 3; ++d) {
        const auto& c = n[static_cast<size_t>(d)];
        same = same && std::abs(static_cast<double>(c[i]) - static_cast<double>(c[first])) <= kPlanarNormalTolerance;
      }
    }
    EXPECT_EQ(planar.planar[u] != 0, same) << "node " << node;
    if (planar.planar[u]) {
      for (int d = 0; d < 3; ++d) EXPECT_EQ(planar.normal[u][d], static_cast<double>(n[static_cast<size_t>(d)][first]));
    }
    planarWithMany += planar.planar[u] && t.patchesIn(node) > 1;
    notPlanar += !planar.planar[u];
  }
  EXPECT_GT(planarWithMany, t.nodes() / 2) << "the flat walls' nodes";
  EXPECT_GT(notPlanar, 0) << "the left wall's nodes";
  EXPECT_EQ(planar.count(), t.nodes() - notPlanar);
}

TEST(PlanarNodes, ToleranceSeparatesRoundingFromATilt) {
  // Two patches in one leaf: a normal off by half the tolerance keeps the
  // leaf planar, by twice the tolerance does not
  Vec3Field centres(2, 3), normals(2, 3);
  centres << 0.0, 0.0, 0.0, 1.0, 0.0, 0.0;
  for (double off : {0.5 * kPlanarNormalTolerance, 2.0 * kPlanarNormalTolerance}) {
    normals << 0.0, 0.0, 1.0, off, 0.0, 1.0;
    const NormalSplitTree split = normalSplitTree(centres, normals, 4);
    const auto n = rowNormals<double>(split.tree, normals);
    const PlanarNodes planar = planarNodes(split.tree, n[0].data(), n[1].data(), n[2].data());
    ASSERT_EQ(split.tree.nodes(), 1);
    EXPECT_EQ(planar.planar[0] != 0, off < kPlanarNormalTolerance) << off;
  }
}

TEST(PlanarNodes, MlfmmGivesTheTensorFormsSums) {
  // On the fly (P2M and L2P take the planar form) and per offset (M2L too,
  // dense: no truncation), against the same options with planarNodes off,
  // every facing separated pair through the far field (tensorCost near 0).
  // Double: the same sums in another order and the normals' 1e-9, bound
  // 1e-12 of max |y| (measured below 1e-14 on B). Float: both float's
  // rounding, 3e-6 as test_m2l_offsets' dense float.
  const Patches& p = testing::cachedScene("b.json", 3000).patches;
  const RgbField x = testing::testField(p.size());
  for (int perOffset : {0, 1}) {
    for (Precision precision : {Precision::Double, Precision::Float}) {
      SCOPED_TRACE(::testing::Message() << "per-offset " << perOffset << " float " << (precision == Precision::Float));
      MlfmmOptions o;
      o.leafSize = 16;
      o.tensorCost = 1e-9;
      o.mixedTolerance = 0.0;
      o.order = 3;
      o.sharedCube = true;
      o.m2lBySymmetry = true;
      o.m2lPerOffsetMinEntries = perOffset;
      MlfmmOptions off = o;
      off.planarNodes = false;
      auto planarOp = makeMlfmm(p, o, precision);
      const RgbField y = testing::applyOnce(*planarOp, x);
      const RgbField reference = testing::applyOnce(*makeMlfmm(p, off, precision), x);
      if (perOffset) EXPECT_GT(planarOp->parameters()["m2l_per_offset"]["planar_entries"].get<Index>(), 0);
      const double err = (y - reference).cwiseAbs().maxCoeff() / reference.cwiseAbs().maxCoeff();
      EXPECT_LT(err, precision == Precision::Double ? 1e-12 : 3e-6);
    }
  }
}

}  // namespace
}  // namespace radfmm
