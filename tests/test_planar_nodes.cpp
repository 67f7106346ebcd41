// Planar nodes (methods/planar_nodes.hpp): which nodes have one normal, the
// contracted M2L operator, and that mlfmm's passes taking it (P2M, L2P,
// per-offset M2L) give the tensor form's sums.

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "boxes/normal_split.hpp"
#include "methods/chebyshev.hpp"
#include "methods/m2l_kernel.hpp"
#include "methods/make_operator.hpp"
#include "methods/mlfmm.hpp"
#include "methods/planar_nodes.hpp"
#include "scene_fields.hpp"

namespace radfmm {
namespace {

TEST(PlanarNodes, FlatWallsArePlanarTheBilinearWallIsNot) {
  // B's tree (leaves of 16) by shape: a node of one flat wall's (or the
  // light's) patches is planar, with its wall's normal rounded to exactly
  // the axis (their coordinates' rounding is 1e-13-ish); a node holding two
  // or more patches of the bilinear left wall (shape 4, normals 1e-4 apart
  // at this N) is not
  const Patches& p = testing::cachedScene("b.json", 3000).patches;
  const NormalSplitTree split = normalSplitTree(p.centre, p.normal, 16);
  const BoxTree& t = split.tree;
  const auto n = testing::sortedRows<float>(t, p.normal);
  const PlanarNodes planar = planarNodes(t, n[0].data(), n[1].data(), n[2].data());
  constexpr int kLeftWall = 4;
  Index flat = 0, bilinear = 0;
  for (int node = 0; node < t.nodes(); ++node) {
    const auto u = static_cast<size_t>(node);
    Index left = 0, others = 0;
    for (Index r = t.patchBegin[u]; r < t.patchEnd[u]; ++r) {
      (p.shape[static_cast<size_t>(t.order[static_cast<size_t>(r)])] == kLeftWall ? left : others) += 1;
    }
    if (left >= 2) {
      EXPECT_FALSE(planar.planar[u]) << "node " << node;
      ++bilinear;
    }
    if (left == 0 && planar.planar[u]) {
      ++flat;
      for (int d = 0; d < 3; ++d) {
        const double c = planar.normal[u][d];
        EXPECT_TRUE(c == 0.0 || c == 1.0 || c == -1.0) << "node " << node << " component " << d << ": " << c;
      }
    }
    if (left == 0 && !planar.planar[u]) ADD_FAILURE() << "flat node " << node << " not planar";
  }
  EXPECT_GT(flat, t.nodes() / 2);
  EXPECT_GT(bilinear, 0);
}

TEST(PlanarNodes, ToleranceSeparatesRoundingFromATilt) {
  // Two patches in one leaf: a normal off by half the tolerance keeps the
  // leaf planar, by twice the tolerance does not
  Vec3Field centres(2, 3), normals(2, 3);
  centres << 0.0, 0.0, 0.0, 1.0, 0.0, 0.0;
  for (double off : {0.5 * kPlanarNormalTolerance, 2.0 * kPlanarNormalTolerance}) {
    normals << 0.0, 0.0, 1.0, off, 0.0, 1.0;
    const NormalSplitTree split = normalSplitTree(centres, normals, 4);
    const auto n = testing::sortedRows<double>(split.tree, normals);
    const PlanarNodes planar = planarNodes(split.tree, n[0].data(), n[1].data(), n[2].data());
    ASSERT_EQ(split.tree.nodes(), 1);
    EXPECT_EQ(planar.planar[0] != 0, off < kPlanarNormalTolerance) << off;
  }
}

TEST(PlanarNodes, ContractedOperatorIsTheTensorOnesWithTheNormals) {
  // m2lMatrix with a target and/or source normal against the 3P x 3P
  // tensor operator contracted by hand with them: the same products in
  // another order, 1e-14 of the largest entry
  const ChebyshevBasis basis(3);
  const int p = basis.points();
  const UnitAxes<double> axes(basis);
  const UnitGrid<double> grid = axes.view();
  const Vec3 offset(3.1, -1.7, 0.6), nt = Vec3(0.3, 0.9, -0.2).normalized(), ns = Vec3(-0.5, 0.1, 0.8).normalized();
  const Eigen::MatrixXd k = m2lMatrix(grid, offset, 0.5, 1.0);
  Eigen::MatrixXd rows(p, 3 * p), both(p, p), cols(3 * p, p);
  rows = nt[0] * k.topRows(p) + nt[1] * k.middleRows(p, p) + nt[2] * k.bottomRows(p);
  cols = ns[0] * k.leftCols(p) + ns[1] * k.middleCols(p, p) + ns[2] * k.rightCols(p);
  both = ns[0] * rows.leftCols(p) + ns[1] * rows.middleCols(p, p) + ns[2] * rows.rightCols(p);
  const double scale = k.cwiseAbs().maxCoeff();
  EXPECT_LT((m2lMatrix(grid, offset, 0.5, 1.0, &nt, nullptr) - rows).cwiseAbs().maxCoeff(), 1e-14 * scale);
  EXPECT_LT((m2lMatrix(grid, offset, 0.5, 1.0, nullptr, &ns) - cols).cwiseAbs().maxCoeff(), 1e-14 * scale);
  EXPECT_LT((m2lMatrix(grid, offset, 0.5, 1.0, &nt, &ns) - both).cwiseAbs().maxCoeff(), 1e-14 * scale);
}

TEST(PlanarNodes, MlfmmGivesTheTensorFormsSums) {
  // On the fly (P2M and L2P take the planar form) and per offset (M2L too,
  // dense: no truncation), against the same options with planarNodes off,
  // every facing separated pair through the far field (tensorCost near 0).
  // Double: the same sums in another order, bound 1e-12 of max |y|, as B's
  // flat walls' normals agree to 1e-13 (the planar tolerance, 1e-9, would
  // allow more). Float: both float's rounding, 3e-6 as test_m2l_offsets'
  // dense float. The metrics say the planar nodes were used.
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
      const auto params = planarOp->parameters();
      EXPECT_GT(params["planar_nodes"]["nodes"].get<Index>(), 0);
      if (perOffset) {
        EXPECT_GT(params["m2l_per_offset"]["planar_entries"].get<Index>(), 0);
      }
      const double err = (y - reference).cwiseAbs().maxCoeff() / reference.cwiseAbs().maxCoeff();
      EXPECT_LT(err, precision == Precision::Double ? 1e-12 : 3e-6);
    }
  }
}

}  // namespace
}  // namespace radfmm
