// Pairs zero by their shapes (visibility/shape_facing.hpp,
// methods/zero_by_shape.hpp): which shape pairs of scenes A and B cannot
// face each other; that every patch pair of such shapes is exactly 0 under
// every rule the operators evaluate (point, quadrature, exact); that mlfmm
// dropping their node pairs changes its apply by rounding only and still
// meets the direct sum; and that the near field's skip of them changes no
// bit.

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <string>

#include "kernel/form_factor.hpp"
#include "kernel/point_cloud.hpp"
#include "kernel/polygon_form_factor.hpp"
#include "kernel/triangle_quadrature.hpp"
#include "methods/direct.hpp"
#include "methods/mlfmm.hpp"
#include "methods/near_band.hpp"
#include "methods/near_field_correction.hpp"
#include "methods/zero_by_shape.hpp"
#include "scene_fields.hpp"
#include "small_tree_options.hpp"
#include "visibility/shape_facing.hpp"

namespace radfmm {
namespace {

using testing::applyOnce;
using testing::cachedScene;
using testing::testField;

int shapeIndex(const GeneratedScene& s, const std::string& name) {
  const auto it = std::find(s.shapeNames.begin(), s.shapeNames.end(), name);
  EXPECT_NE(it, s.shapeNames.end()) << name;
  return static_cast<int>(it - s.shapeNames.begin());
}

TEST(ShapeFacing, SpheresWithThemselvesWallsWithThemselvesLightWithCeiling) {
  // A: each convex sphere with itself, no two spheres (they face).
  const GeneratedScene& a = cachedScene("a.json", 3000);
  const ShapeFacing fa = shapeFacing(a.patches);
  ASSERT_EQ(fa.shapes, 5);
  for (int s = 0; s < 5; ++s) {
    for (int t = 0; t < 5; ++t) EXPECT_EQ(fa.cannotFace(s, t), s == t) << s << " " << t;
  }
  EXPECT_EQ(fa.pairsNever, 5);
  // B: the planar walls and the light with themselves, the ceiling wholly
  // behind the light's plane; the red wall is 3.2 mm off planar (neither
  // planar nor convex: left to the bounds).
  const GeneratedScene& b = cachedScene("b.json", 3000);
  const ShapeFacing fb = shapeFacing(b.patches);
  for (const char* wall : {"floor", "ceiling", "back", "right (green)", "light"}) {
    EXPECT_TRUE(fb.cannotFace(shapeIndex(b, wall), shapeIndex(b, wall))) << wall;
  }
  EXPECT_FALSE(fb.cannotFace(shapeIndex(b, "left (red)"), shapeIndex(b, "left (red)")));
  EXPECT_TRUE(fb.cannotFace(shapeIndex(b, "light"), shapeIndex(b, "ceiling")));
  EXPECT_TRUE(fb.cannotFace(shapeIndex(b, "ceiling"), shapeIndex(b, "light")));
  EXPECT_FALSE(fb.cannotFace(shapeIndex(b, "floor"), shapeIndex(b, "light")));
  EXPECT_EQ(fb.pairsNever, 6);
}

TEST(ShapeFacing, EveryPatchPairOfShapesThatCannotFaceIsExactlyZero) {
  // Brute force over every patch pair (i, j != i) of shapes that cannot
  // face, in the kernel frame the operators use: the point kernel in double
  // and in float, the 6-point and 4-point quadratures and the exact
  // point-to-triangle factor. On A all are exactly 0 (a sphere's
  // neighbours lie behind each other's planes by far more than rounding).
  // On B the walls at y = 548.8 and z = 559.2 (not binary fractions) have
  // centroids (v0 + v1 + v2) / 3 off their plane by rounding, so coplanar
  // pairs there give rounding instead of 0 (measured: point 5.5e-30, float
  // 8.1e-27, exact rule 7.1e-17); the bounds' Zero class drops the same
  // pairs (kZeroCosineTolerance), and the near field stores no |C_ij|
  // below 1e-15 (its kNegligibleCorrection), the bound asserted here.
  // mlfmm, the near field's exact part and its band skip only such pairs.
  constexpr double kRounding = 1e-15;
  for (const char* file : {"a.json", "b.json"}) {
    SCOPED_TRACE(file);
    const Patches& p = cachedScene(file, 3000).patches;
    const ShapeFacing facing = shapeFacing(p);
    const KernelFrame frame = kernelFrame(p);
    const PointCloud<double> cd = makePointCloud<double>(p, frame);
    const PointCloud<float> cf = makePointCloud<float>(p, frame);
    std::vector<std::array<double, 9>> v(static_cast<size_t>(p.size()));
    for (Index j = 0; j < p.size(); ++j) {
      for (int k = 0; k < 3; ++k) {
        const Vec3 q = frame.fromWorld(p.vertices.row(j).segment<3>(3 * k).transpose());
        for (int d = 0; d < 3; ++d) v[static_cast<size_t>(j)][static_cast<size_t>(3 * k + d)] = q[d];
      }
    }
    Index pairs = 0, nonZero = 0;
    double largest = 0.0;
    for (Index i = 0; i < p.size(); ++i) {
      const auto u = static_cast<size_t>(i);
      const double ci[3] = {cd.x[u], cd.y[u], cd.z[u]}, ni[3] = {cd.nx[u], cd.ny[u], cd.nz[u]};
      for (Index j = 0; j < p.size(); ++j) {
        const auto w = static_cast<size_t>(j);
        if (j == i || !facing.cannotFace(p.shape[u], p.shape[w])) continue;
        ++pairs;
        const double cj[3] = {cd.x[w], cd.y[w], cd.z[w]}, nj[3] = {cd.nx[w], cd.ny[w], cd.nz[w]};
        const double area = frame.areaFromWorld(p.area(j));
        double rules = std::abs(pointFormFactor(ci, ni, cj, nj, area)) +
                       std::abs(quadratureFormFactor(ci, ni, v[w].data(), nj, area)) +
                       std::abs(polygonFormFactor(ci, ni, v[w].data()));
        for (int k = 0; k < kOuterPoints; ++k) {
          double q[3];
          outerPoint(v[w].data(), k, q);
          rules += std::abs(pointKernel(q[0] - ci[0], q[1] - ci[1], q[2] - ci[2], ni[0], ni[1], ni[2],
                                        nj[0], nj[1], nj[2]));
        }
        const float inFloat = pointKernel(cf.x[w] - cf.x[u], cf.y[w] - cf.y[u], cf.z[w] - cf.z[u],
                                          cf.nx[u], cf.ny[u], cf.nz[u], cf.nx[w], cf.ny[w], cf.nz[w]);
        nonZero += rules != 0.0 || inFloat != 0.0f;
        largest = std::max({largest, rules, static_cast<double>(inFloat)});
      }
    }
    EXPECT_GT(pairs, p.size() * p.size() / 10) << "a tenth of all pairs or more are under test";
    RecordProperty(std::string(file) + "_largest", std::to_string(largest));
    if (std::string(file) == "a.json") {
      EXPECT_EQ(nonZero, 0) << "of " << pairs << " pairs of shapes that cannot face";
    } else {
      EXPECT_LE(largest, kRounding) << nonZero << " of " << pairs << " pairs not exactly 0";
    }
  }
}

struct MlfmmCase {
  const char* file;
  double maxRel;  // against direct: test_mlfmm.cpp's measured bound at order 5
};

TEST(ZeroByShape, NodesOfSeveralShapesAreZeroWhenNoShapeOfOneMayFaceOneOfTheOther) {
  // Hand-built nodes over B's rows sorted by shape (zeroByShape reads only
  // the rows' ranges and order): the ceiling and the light together, as
  // they share mlfmm's nodes (the light is 0.8 mm below the ceiling), each
  // alone, the floor with the ceiling, the red wall alone, with the light
  // and with the ceiling. A pair is zero
  // exactly when every shape pair across it cannot face (the definition,
  // brute force over every patch pair), and the ceiling-and-light node is
  // one the one-shape rule could not prove.
  const GeneratedScene& b = cachedScene("b.json", 3000);
  const Patches& p = b.patches;
  const int ceiling = shapeIndex(b, "ceiling"), light = shapeIndex(b, "light");
  const int floor = shapeIndex(b, "floor"), red = shapeIndex(b, "left (red)");
  BoxTree t;
  const auto add = [&](std::initializer_list<int> shapes) {
    t.patchBegin.push_back(static_cast<Index>(t.order.size()));
    for (int shape : shapes) {
      for (Index i = 0; i < p.size(); ++i) {
        if (p.shape[static_cast<size_t>(i)] == shape) t.order.push_back(i);
      }
    }
    t.patchEnd.push_back(static_cast<Index>(t.order.size()));
    t.centre.emplace_back(Vec3::Zero());
  };
  add({ceiling, light});
  add({ceiling});
  add({light});
  add({floor, ceiling});
  add({red});
  add({light, red});
  add({ceiling, red});  // its first shape cannot face the light, its second can
  const ShapeFacing facing = shapeFacing(p);
  const ZeroByShape z = zeroByShape(t, p, facing);
  ASSERT_FALSE(z.nodeShapes.empty()) << "6 shapes: masks";
  EXPECT_EQ(z.nodeShape[0], kSeveralShapes);
  EXPECT_TRUE(z.zero(0, 0)) << "ceiling and light with themselves";
  EXPECT_FALSE(facing.cannotFace(z.nodeShape[0], z.nodeShape[0]))
      << "what the one-shape rule alone says";
  EXPECT_FALSE(z.zero(3, 3)) << "the floor faces the ceiling";
  EXPECT_FALSE(z.zero(4, 4)) << "the red wall is not planar";
  EXPECT_FALSE(z.zero(6, 2)) << "the red wall faces the light";
  int proved = 0;
  for (int u = 0; u < t.nodes(); ++u) {
    for (int v = 0; v < t.nodes(); ++v) {
      bool never = true;
      for (Index r = t.patchBegin[static_cast<size_t>(u)];
           r < t.patchEnd[static_cast<size_t>(u)] && never; ++r) {
        for (Index q = t.patchBegin[static_cast<size_t>(v)];
             q < t.patchEnd[static_cast<size_t>(v)] && never; ++q) {
          never = facing.cannotFace(p.shape[static_cast<size_t>(t.order[static_cast<size_t>(r)])],
                                    p.shape[static_cast<size_t>(t.order[static_cast<size_t>(q)])]);
        }
      }
      EXPECT_EQ(z.zero(u, v), never) << u << " <- " << v;
      proved += never;
    }
  }
  EXPECT_EQ(proved, 9) << "the ceiling and light nodes (0-2) with each other";
  // A shape the proof does not know (from other patches' ShapeFacing) proves nothing
  Patches q = p;
  q.shape[static_cast<size_t>(t.order[static_cast<size_t>(t.patchBegin[1])])] = facing.shapes;
  const ZeroByShape unknown = zeroByShape(t, q, facing);
  EXPECT_FALSE(unknown.zero(1, 1)) << "a ceiling node holding an unknown shape";
  EXPECT_TRUE(unknown.zero(2, 2)) << "the light node, untouched";
}

TEST(ZeroByShape, MlfmmDropsThemAndStillMatchesDirect) {
  // mlfmm with and without the rule, in double, mixed pairs refined
  // exactly (--mixed-tol 0: no budget to redistribute), every facing
  // separated pair through the far field: the rule only removes pairs whose
  // every term is 0, so the two applies differ by the order of summation
  // (1e-12 relative is far above double's 1e-16 per sum and far below any
  // dropped pair's share). Against direct, the bounds of
  // test_mlfmm.cpp's MatchesDirectOnScenesWithinTheMeasuredBound at order 5.
  for (const MlfmmCase& c : {MlfmmCase{"a.json", 2e-5}, MlfmmCase{"b.json", 2.5e-5}}) {
    SCOPED_TRACE(c.file);
    const Patches& p = cachedScene(c.file, 3000).patches;
    const RgbField x = testField(p.size());
    const RgbField direct = applyOnce(*makeDirectOperator(p, Precision::Double), x);
    MlfmmOptions o;
    o.leafSize = 16;
    o.theta = testing::kMeasuredTheta;
    o.order = 5;
    o.tensorCost = 1e-9;
    o.mixedTolerance = 0.0;
    auto with = makeMlfmm(p, o, Precision::Double);
    o.zeroByShape = false;
    auto without = makeMlfmm(p, o, Precision::Double);
    const RgbField y = applyOnce(*with, x), y0 = applyOnce(*without, x);
    const auto pw = with->parameters(), p0 = without->parameters();
    const auto& z = pw["zero_by_shape"];
    EXPECT_GT(z["patch_pairs"].get<Index>(), 0);
    // On A the bounds leave pairs of one sphere mixed; B's walls are flat
    // and axis-aligned, where the bounds give exact zeros too
    if (std::string(c.file) == "a.json") {
      EXPECT_GT(z["node_pairs_bounds_mixed"].get<Index>(), 0) << "pairs the bounds could not drop";
    }
    EXPECT_EQ(z["node_pairs_bounds_facing"].get<Index>(), 0) << "bounds and shapes contradict";
    EXPECT_EQ(p0["patch_pairs"]["zero_by_shape"].get<Index>(), 0);
    EXPECT_LE(pw["patch_pairs"]["direct"].get<Index>(), p0["patch_pairs"]["direct"].get<Index>());
    const auto& pairs = pw["patch_pairs"];
    EXPECT_EQ(pairs["zero"].get<Index>() + pairs["facing_far_field"].get<Index>() +
                  pairs["mixed_dropped"].get<Index>() + pairs["mixed_far_field"].get<Index>() +
                  pairs["direct"].get<Index>(),
              p.size() * p.size());
    const double scale = direct.cwiseAbs().maxCoeff();
    EXPECT_LT((y - y0).cwiseAbs().maxCoeff() / scale, 1e-12);
    EXPECT_LT((y - direct).cwiseAbs().maxCoeff() / scale, c.maxRel);
  }
  // On A at the default options, fewer mixed direct pairs in either order
  // of the budget (methods/mixed_order.hpp): the shapes' zeros no longer
  // take the budget and the exact checks' cap from the other pairs.
  // Measured at N = 3000: 1,450,972 with, 1,592,777 without, breadth
  // first; 1,348,403 and 1,573,963 by work saved per unit of error, which
  // also surveys fewer candidates with the rule.
  const Patches& a = cachedScene("a.json", 3000).patches;
  for (const MixedOrder order : {MixedOrder::BreadthFirst, MixedOrder::SavedWorkPerError}) {
    const bool breadth = order == MixedOrder::BreadthFirst;
    SCOPED_TRACE(breadth ? "breadth first" : "saved work per error");
    MlfmmOptions o;
    o.leafSize = 16;
    o.mixedOrder = order;
    const auto with = makeMlfmm(a, o, Precision::Float)->parameters();
    o.zeroByShape = false;
    const auto without = makeMlfmm(a, o, Precision::Float)->parameters();
    const auto withMixed = with["patch_pairs"]["direct_mixed"].get<Index>();
    const auto withoutMixed = without["patch_pairs"]["direct_mixed"].get<Index>();
    EXPECT_LT(withMixed, withoutMixed);
    if (!breadth) {
      EXPECT_LT(with["mixed_criterion"]["candidates"].get<Index>(),
                without["mixed_criterion"]["candidates"].get<Index>());
    }
    const std::string name = breadth ? "breadth_first" : "saved_work_per_error";
    RecordProperty("a_direct_mixed_with_" + name, std::to_string(withMixed));
    RecordProperty("a_direct_mixed_without_" + name, std::to_string(withoutMixed));
  }
}

TEST(ZeroByShape, NearFieldSkipChangesNoBit) {
  // The near field's exact part (C = exact - 6-point) and band with and
  // without the skip of pairs of shapes that cannot face: the same C entry
  // for entry, the same band sums bit for bit (the skipped lanes added +0),
  // in float and double. B's walls are skipped by the band's own plane
  // tests before the shapes are asked, so only A's band skips by shape.
  const FormFactorOptions options;
  const NearRadii radii = nearRadii(options);
  for (const char* file : {"a.json", "b.json"}) {
    SCOPED_TRACE(file);
    const Patches& p = cachedScene(file, 3000).patches;
    const ShapeFacing facing = shapeFacing(p);
    const NearFieldCorrection with =
        makeNearFieldCorrection(p, radii.exact, {}, NearBase::Quadrature, &facing);
    const NearFieldCorrection without = makeNearFieldCorrection(p, radii.exact, {}, NearBase::Quadrature);
    EXPECT_GT(with.zeroByShapeCandidates, 0);
    EXPECT_EQ(without.zeroByShapeCandidates, 0);
    ASSERT_EQ(with.c.nonZeros(), without.c.nonZeros());
    EXPECT_EQ((with.c - without.c).norm(), 0.0);
    // The search skips runs of a shape whole (session 18): what it still
    // evaluates is exactly the near pairs of shapes that may face, counted
    // here pair by pair, and what it skipped holds at least the rest
    const Eigen::VectorXd size = triangleSizes(p);
    Index near = 0, mayFace = 0;
    for (Index i = 0; i < p.size(); ++i) {
      for (Index j = 0; j < p.size(); ++j) {
        // The search's own test (squared), so that the counts agree exactly
        const double reach = radii.exact * size(j);
        if (j == i || !((p.centre.row(j) - p.centre.row(i)).squaredNorm() < reach * reach)) {
          continue;
        }
        ++near;
        const int si = p.shape[static_cast<size_t>(i)], sj = p.shape[static_cast<size_t>(j)];
        if (!facing.cannotFace(si, sj)) ++mayFace;
      }
    }
    EXPECT_EQ(without.candidatePairs, near);
    EXPECT_EQ(with.candidatePairs, mayFace);
    EXPECT_LT(mayFace, near) << "the scene has near pairs of shapes that cannot face";
    EXPECT_GE(with.zeroByShapeCandidates, near - mayFace);
    const RgbField x = testField(p.size());
    for (Precision precision : {Precision::Float, Precision::Double}) {
      const auto bw = makeNearBand(p, 0.0, nearFineRadius(options), nearMomentRadius(options), radii,
                                   precision, {}, &facing);
      const auto b0 = makeNearBand(p, 0.0, nearFineRadius(options), nearMomentRadius(options), radii,
                                   precision);
      const bool a = std::string(file) == "a.json";
      if (a) {
        EXPECT_GT(b0->pairs(), bw->pairs()) << "A's band has pairs of a sphere with itself";
      }
      // Only pairs are left out, and each of them was counted as a
      // candidate (the count is of candidates, so it may exceed them)
      EXPECT_LE(bw->pairs(), b0->pairs());
      EXPECT_GE(bw->candidatesZeroByShape(), b0->pairs() - bw->pairs());
      EXPECT_EQ(b0->candidatesZeroByShape(), 0);
      RgbField yw = RgbField::Zero(p.size(), 3), y0 = RgbField::Zero(p.size(), 3);
      bw->addTo(x, yw);
      b0->addTo(x, y0);
      if (!a) {
        EXPECT_GT(y0.cwiseAbs().maxCoeff(), 0.0) << "the band is exercised";
      }
      EXPECT_EQ((yw - y0).cwiseAbs().maxCoeff(), 0.0);
    }
  }
}

TEST(ZeroByShape, BandCandidatesOverRowSharesAddUpToTheWhole) {
  // Under MPI each rank's band counts the skipped candidates of its own
  // receivers (a tile of one shape counts its owned receivers); over the
  // shares they add up to one process's count, as the distributed metrics
  // assume (parallel/distributed_rows.cpp). On A, where a sphere's own
  // blocks are skipped; shares that cut tiles in the middle.
  const FormFactorOptions options;
  const NearRadii radii = nearRadii(options);
  const Patches& p = cachedScene("a.json", 3000).patches;
  const ShapeFacing facing = shapeFacing(p);
  const auto band = [&](RowRange rows) {
    return makeNearBand(p, 0.0, nearFineRadius(options), nearMomentRadius(options), radii,
                        Precision::Float, rows, &facing);
  };
  const Index whole = band({})->candidatesZeroByShape();
  ASSERT_GT(whole, 0);
  const Index n = p.size(), a = n / 3 + 17, b = 2 * n / 3 + 5;
  const Index shares = band({0, a})->candidatesZeroByShape() + band({a, b})->candidatesZeroByShape() +
                       band({b, n})->candidatesZeroByShape();
  EXPECT_EQ(shares, whole);
}

}  // namespace
}  // namespace radfmm
