// A bilinear grid with itself (methods/bilinear_self.hpp): the grids are
// recognised from the patches (scene B's six quads, not a reordered wall,
// not a sphere); the closed-form bound holds receiver by receiver against
// every rule's factor summed by brute force, at B's twist and at a twist
// twenty times it, in any unit; and mlfmm, dropping B's left wall with
// itself on it, stays within the error bound it reports and its budget.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "kernel/form_factor.hpp"
#include "kernel/polygon_form_factor.hpp"
#include "kernel/triangle_quadrature.hpp"
#include "methods/band_model.hpp"
#include "methods/bilinear_self.hpp"
#include "methods/make_operator.hpp"
#include "methods/mixed_pairs.hpp"
#include "scene/bilinear_grid.hpp"
#include "scene_fields.hpp"

namespace radfmm {
namespace {

using testing::applyOnce;
using testing::cachedScene;
using testing::testField;

// Scene B's left wall, 3.2 mm off planar (scenes/b.json)
const std::array<Vec3, 4> kLeftWall = {Vec3(552.8, 0.0, 0.0), Vec3(549.6, 0.0, 559.2),
                                       Vec3(556.0, 548.8, 559.2), Vec3(556.0, 548.8, 0.0)};

// The quad's u x v grid as scene/grid.cpp's makeQuadGrid lays it out,
// built here from its definition (bilinear_grid.hpp): #2uv by 9 vertices
Eigen::Matrix<double, Eigen::Dynamic, 9> quadGridTriangles(const std::array<Vec3, 4>& c, int u,
                                                           int v) {
  BilinearGrid g;
  g.corners = c;
  const auto at = [&](int i, int j) {
    return g.at(static_cast<double>(i) / u, static_cast<double>(j) / v);
  };
  Eigen::Matrix<double, Eigen::Dynamic, 9> tri(2 * u * v, 9);
  Index k = 0;
  for (int j = 0; j < v; ++j) {
    for (int i = 0; i < u; ++i) {
      for (const std::array<Vec3, 3>& t :
           {std::array<Vec3, 3>{at(i, j), at(i + 1, j), at(i + 1, j + 1)},
            std::array<Vec3, 3>{at(i, j), at(i + 1, j + 1), at(i, j + 1)}}) {
        for (int m = 0; m < 3; ++m) {
          tri.row(k).segment<3>(3 * m) = t[static_cast<size_t>(m)].transpose();
        }
        ++k;
      }
    }
  }
  return tri;
}

// Grids as shapes 0, 1, ... in order
Patches quadGridsPatches(const std::vector<Eigen::Matrix<double, Eigen::Dynamic, 9>>& grids) {
  Index n = 0;
  for (const auto& g : grids) n += g.rows();
  Eigen::Matrix<double, Eigen::Dynamic, 9> tri(n, 9);
  std::vector<int> shape;
  std::vector<std::string> names;
  for (const auto& g : grids) {
    tri.middleRows(static_cast<Index>(shape.size()), g.rows()) = g;
    shape.insert(shape.end(), static_cast<size_t>(g.rows()), static_cast<int>(names.size()));
    names.push_back("quad " + std::to_string(names.size()));
  }
  const RgbField rho = RgbField::Constant(n, 3, 0.5), emission = RgbField::Constant(n, 3, 1.0);
  return makePatches(tri, rho, emission, shape, names);
}

Patches quadGridPatches(const std::array<Vec3, 4>& c, int u, int v) {
  return quadGridsPatches({quadGridTriangles(c, u, v)});
}

// max over receivers of sum_j max over the rules |F_ij|, j over the other patches
double largestRuleSum(const Patches& p) {
  double largest = 0.0;
  for (Index i = 0; i < p.size(); ++i) {
    const double x[3] = {p.centre(i, 0), p.centre(i, 1), p.centre(i, 2)};
    const double n[3] = {p.normal(i, 0), p.normal(i, 1), p.normal(i, 2)};
    double sum = 0.0;
    for (Index j = 0; j < p.size(); ++j) {
      if (j == i) continue;
      double v[9];
      for (int d = 0; d < 9; ++d) v[d] = p.vertices(j, d);
      const double c[3] = {p.centre(j, 0), p.centre(j, 1), p.centre(j, 2)};
      const double nj[3] = {p.normal(j, 0), p.normal(j, 1), p.normal(j, 2)};
      const double a = p.area(j);
      const double rules[5] = {pointFormFactor(x, n, c, nj, a), momentFormFactor(x, n, v, nj, a),
                               quadratureFormFactor(x, n, v, nj, a),
                               outerQuadratureFormFactor(x, n, v, nj, a),
                               polygonFormFactor(x, n, v)};
      double m = 0.0;
      for (double f : rules) m = std::max(m, std::abs(f));
      sum += m;
    }
    largest = std::max(largest, sum);
  }
  return largest;
}

TEST(BilinearGrid, RecognisesSceneBsQuadsAndNeitherAReorderedWallNorASphere) {
  const GeneratedScene& b = cachedScene("b.json", 2000);
  const std::vector<BilinearGrid> grids = bilinearGrids(b.patches);
  ASSERT_EQ(grids.size(), 6u) << "floor, ceiling, back, right, left, light";
  Index triangles = 0;
  for (const BilinearGrid& g : grids) {
    triangles += g.triangles();
    EXPECT_EQ(g.vertexError, 0.0) << "the generator's formula, the same corners: exact";
  }
  EXPECT_EQ(triangles, b.patches.size());
  const BilinearGrid& left = grids[4];
  EXPECT_EQ(b.shapeNames[static_cast<size_t>(left.shape)], "left (red)");
  EXPECT_LT((left.twist() - Vec3(3.2, 0.0, 0.0)).norm(), 1e-12);
  for (int k = 0; k < 4; ++k) {
    EXPECT_EQ(left.corners[static_cast<size_t>(k)], kLeftWall[static_cast<size_t>(k)]);
  }
  // Two triangles of the left wall swapped: its order is no longer the grid's
  Patches swapped = b.patches;
  const Index first = left.first + 6;
  const Eigen::Matrix<double, 1, 9> row = swapped.vertices.row(first);
  swapped.vertices.row(first) = swapped.vertices.row(first + 3);
  swapped.vertices.row(first + 3) = row;
  const std::vector<BilinearGrid> others = bilinearGrids(swapped);
  EXPECT_EQ(others.size(), 5u);
  for (const BilinearGrid& g : others) EXPECT_NE(g.shape, left.shape);
  EXPECT_TRUE(bilinearGrids(cachedScene("a.json", 2000).patches).empty()) << "spheres";
}

TEST(BilinearSelf, BoundsEveryRulesSumOverTheGridForEveryReceiver) {
  // B's left wall at 11 x 9 and 24 x 20 cells, and with 20 times its
  // twist (c2 moved 60.8 mm along x): the bound against the largest
  // receiver's sum of the largest |F| any rule gives each pair, by brute
  // force. How loose it is, measured (bound / sum): 890 and 198 at B's
  // twist, 2,160 and 353 at 20 times. The neighbouring cells make most of
  // it (the whole cell's largest |a| over its least distance, 1/3 of a
  // cell); their share falls as the cells' area, so at N = 1e6 on scene B
  // the bound is 4.6e-6, mostly the far cells. Asserted under
  // 1.25 times the measured ratio, so that a bound gone slacker fails. In
  // any unit: the grid scaled by 1e-8 and 1e8 gives the same bound to
  // 1e-12 (F is dimensionless; the rounding terms scale with the grid).
  struct Case {
    double stretch;
    int u, v;
    double looseness;  // measured bound / sum
  };
  for (const auto [stretch, u, v, looseness] : {Case{0.0, 11, 9, 890}, Case{60.8, 11, 9, 2160},
                                                Case{0.0, 24, 20, 198}, Case{60.8, 24, 20, 353}}) {
    SCOPED_TRACE(std::to_string(stretch) + " " + std::to_string(u));
    std::array<Vec3, 4> c = kLeftWall;
    c[2].x() += stretch;
    const Patches p = quadGridPatches(c, u, v);
    const std::vector<BilinearGrid> grids = bilinearGrids(p);
    ASSERT_EQ(grids.size(), 1u);
    const double bound = bilinearSelfBound(grids[0], p);
    const double truth = largestRuleSum(p);
    RecordProperty((stretch == 0.0 ? "b_" : "twisted_") + std::to_string(u) + "_bound_over_truth",
                   std::to_string(bound / truth));
    EXPECT_GT(truth, 0.0) << "a twisted grid has pairs that face";
    EXPECT_GE(bound, truth);
    EXPECT_LT(bound, 1.25 * looseness * truth);
    for (const double scale : {1e-8, 1e8}) {
      std::array<Vec3, 4> s = c;
      for (Vec3& corner : s) corner *= scale;
      const Patches q = quadGridPatches(s, u, v);
      const std::vector<BilinearGrid> g = bilinearGrids(q);
      ASSERT_EQ(g.size(), 1u);
      EXPECT_NEAR(bilinearSelfBound(g[0], q) / bound, 1.0, 1e-12) << scale;
    }
  }
  // Far from the origin (the rounding terms follow the position): still a bound
  {
    std::array<Vec3, 4> c = kLeftWall;
    for (Vec3& corner : c) corner += Vec3(1e5, -2e5, 3e5);
    const Patches p = quadGridPatches(c, 11, 9);
    const std::vector<BilinearGrid> g = bilinearGrids(p);
    ASSERT_EQ(g.size(), 1u);
    EXPECT_GE(bilinearSelfBound(g[0], p), largestRuleSum(p));
  }
  // A twist the distance bound cannot take: infinity, never a drop
  std::array<Vec3, 4> folded = kLeftWall;
  folded[2].x() += 2000.0;
  const Patches p = quadGridPatches(folded, 3, 3);
  const std::vector<BilinearGrid> grids = bilinearGrids(p);
  ASSERT_EQ(grids.size(), 1u);
  EXPECT_EQ(bilinearSelfBound(grids[0], p), INFINITY);
}

TEST(BilinearSelf, DropsOnlyTwistedGridsWhoseSpendFitsTheTolerance) {
  const Patches& p = cachedScene("b.json", 2000).patches;
  const ShapeFacing facing = shapeFacing(p);
  const std::vector<double> w = mixedPairWeights(p, 0.0);
  const ShapeFacing dropped = dropBilinearSelfPairs(facing, p, w, 1e-2);
  ASSERT_EQ(dropped.droppedSelf.size(), 1u)
      << "the left wall: the other quads are planar, zero already";
  const DroppedSelfPair& d = dropped.droppedSelf[0];
  EXPECT_EQ(d.shape, 4);
  EXPECT_FALSE(facing.cannotFace(4, 4));
  EXPECT_TRUE(dropped.cannotFace(4, 4));
  EXPECT_GT(d.spend, 0.0);
  EXPECT_LE(d.spend, kDroppedSelfShare * 1e-2);
  RecordProperty("left_wall_spend", std::to_string(d.spend));
  // The spend is the bound times the wall's largest w
  double wMax = 0.0;
  for (Index i = 0; i < p.size(); ++i) {
    if (p.shape[static_cast<size_t>(i)] == 4) wMax = std::max(wMax, w[static_cast<size_t>(i)]);
  }
  EXPECT_DOUBLE_EQ(d.spend, d.unitBound * wMax);
  // Every other pair as it was
  for (int s = 0; s < facing.shapes; ++s) {
    for (int t = 0; t < facing.shapes; ++t) {
      if (s != 4 || t != 4) {
        EXPECT_EQ(dropped.cannotFace(s, t), facing.cannotFace(s, t)) << s << " " << t;
      }
    }
  }
  // A tolerance the spend fits but would take half of: nothing dropped
  // (kDroppedSelfShare); at four times the spend, dropped
  const ShapeFacing kept = dropBilinearSelfPairs(facing, p, w, 2.0 * d.spend);
  EXPECT_TRUE(kept.droppedSelf.empty());
  EXPECT_FALSE(kept.cannotFace(4, 4));
  EXPECT_EQ(dropBilinearSelfPairs(facing, p, w, d.spend / kDroppedSelfShare).droppedSelf.size(),
            1u);
}

TEST(BilinearSelf, KeepsAGridThatSharesItsNormalClass) {
  // The wall alone, then beside a planar panel facing the same way (its
  // own shape, in the wall's normal class, so mlfmm's trees may put both
  // in one node, whose pairs ZeroByShape keeps): dropped alone, kept beside it
  const auto wall = quadGridTriangles(kLeftWall, 40, 40);
  const std::array<Vec3, 4> panel = {Vec3(400.0, 0.0, 0.0), Vec3(400.0, 0.0, 100.0),
                                     Vec3(400.0, 100.0, 100.0), Vec3(400.0, 100.0, 0.0)};
  for (const bool beside : {false, true}) {
    SCOPED_TRACE(beside);
    const Patches p = beside ? quadGridsPatches({wall, quadGridTriangles(panel, 4, 4)})
                             : quadGridsPatches({wall});
    ASSERT_EQ(bilinearGrids(p).size(), beside ? 2u : 1u);
    const ShapeFacing facing = shapeFacing(p);
    EXPECT_FALSE(facing.cannotFace(0, 0)) << "twisted";
    const ShapeFacing dropped = dropBilinearSelfPairs(facing, p, mixedPairWeights(p, 1.0), 1.0);
    EXPECT_EQ(dropped.droppedSelf.size(), beside ? 0u : 1u);
  }
}

TEST(BilinearSelf, MlfmmDroppingTheWallStaysWithinItsReportedBoundAndBudget) {
  // Scene B, N = 3000, double, mlfmm by makeOperator with the near field
  // (the polygon rule, band carried: the defaults), theta 1e-3 so that no
  // pair is separated and every admission is a drop. Against the same
  // without a budget (exact: every mixed pair by P2P, the wall with
  // itself included) the difference is what was dropped: the mixed
  // pairs and the left wall with itself, within the bound the operator
  // reports for this x (<= w = 1), which is within the tolerance; the
  // difference is not 0 on the wall (it was dropped). Rounding: 1e-14 of
  // |y| (double, summation order).
  const Patches& p = cachedScene("b.json", 3000).patches;
  const RgbField x = testField(p.size());
  MethodOptions o;
  o.method = "mlfmm";
  o.precision = Precision::Double;
  o.mlfmm.leafSize = 16;
  o.mlfmm.theta = 1e-3;
  o.mlfmm.radiosityBound = 1.0;
  o.mlfmm.mixedTolerance = 0.0;
  const RgbField exact = applyOnce(*makeOperator(o, p), x);
  // 1e-2: at N = 3000 the wall's bound is 4.1e-4 (its neighbouring cells
  // are large; at the default 1e-4 it is dropped from N = 5e4 or so)
  const double tolerance = 1e-2;
  o.mlfmm.mixedTolerance = tolerance;
  auto op = makeOperator(o, p);
  const RgbField y = applyOnce(*op, x);
  const auto params = op->parameters();
  const auto& dropped = params["mixed_criterion"]["dropped_self_pairs"];
  ASSERT_EQ(dropped.size(), 1u);
  EXPECT_EQ(dropped[0]["shape"].get<int>(), 4);
  const double bound = params["mixed_criterion"]["last_apply_error_bound"].get<double>();
  double wallX = 0.0;  // max |x| / w over the wall's rows, w = 1
  for (Index i = 0; i < p.size(); ++i) {
    if (p.shape[static_cast<size_t>(i)] == 4) {
      wallX = std::max(wallX, x.row(i).cwiseAbs().maxCoeff());
    }
  }
  EXPECT_GE(bound, dropped[0]["spent"].get<double>() * wallX * (1 - 1e-12))
      << "the wall's receivers spent it";
  EXPECT_LE(bound, tolerance * (1 + 1e-12));
  const double rounding = 1e-14 * exact.cwiseAbs().maxCoeff();
  EXPECT_LE((y - exact).cwiseAbs().maxCoeff(), bound + rounding);
  double wall = 0.0;
  for (Index i = 0; i < p.size(); ++i) {
    if (p.shape[static_cast<size_t>(i)] == 4) {
      wall = std::max(wall, (y.row(i) - exact.row(i)).cwiseAbs().maxCoeff());
    }
  }
  EXPECT_GT(wall, rounding) << "the wall's own pairs are gone";
  RecordProperty("largest_wall_difference", std::to_string(wall));
  RecordProperty("reported_bound", std::to_string(bound));
  // With the middle band summed (--band sum) the near field would keep the
  // wall's pairs in its blocks of several shapes: nothing is dropped
  o.mlfmm.band = BandModel::Sum;
  EXPECT_TRUE(makeOperator(o, p)->parameters()["mixed_criterion"]["dropped_self_pairs"].empty());
}

}  // namespace
}  // namespace radfmm
