// mlfmm's M2L per relative offset (issue 11, part 5): the dense operator a
// per-offset precomputation would store gives the locals the on-the-fly M2L
// gives; the operator depends on the pair only through its scale-free
// offset, up to the cube symmetries (what the offset keys of
// methods/m2l_offsets.hpp assume); the keys are counted as built by hand.

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <limits>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "methods/chebyshev.hpp"
#include "methods/m2l_kernel.hpp"
#include "methods/m2l_offsets.hpp"
#include "methods/make_operator.hpp"
#include "methods/mlfmm.hpp"
#include "scene_fields.hpp"
#include "small_tree_options.hpp"

namespace radfmm {
namespace {

constexpr int kOrder = 5;  // mlfmm's default (methods/mlfmm.hpp)

std::vector<double> randomMultipole(int points, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<double> m(static_cast<size_t>(9 * points));
  for (double& v : m) v = u(rng);
  return m;
}

// The largest |on the fly - dense| of one M2L, each row in units of its
// rounding scale (|K| |m|)_row, the sum of its terms' magnitudes.
template <typename Real>
double scaledDifference(const ChebyshevBasis& basis, const Vec3& dc, double hs, double ht) {
  const UnitAxes<Real> grid(basis);
  const UnitAxes<double> exact(basis);
  const int p = basis.points();
  const std::vector<double> m = randomMultipole(p, 11);
  std::vector<Real> mr(m.begin(), m.end()), l(m.size(), Real(0));
  m2lOnTheFly(grid.view(), dc, static_cast<Real>(hs), static_cast<Real>(ht), mr.data(), l.data());
  const Eigen::MatrixXd k = m2lMatrix(exact.view(), dc, hs, ht);
  const Eigen::Map<const Eigen::MatrixXd> mm(m.data(), 3 * p, 3);
  const Eigen::MatrixXd dense = k * mm;
  const Eigen::MatrixXd scale = k.cwiseAbs() * mm.cwiseAbs();
  double worst = 0.0;
  for (int ch = 0; ch < 3; ++ch) {
    for (int row = 0; row < 3 * p; ++row) {
      const double fly = static_cast<double>(l[static_cast<size_t>(ch * 3 * p + row)]);
      worst = std::max(worst, std::abs(fly - dense(row, ch)) / scale(row, ch));
    }
  }
  return worst;
}

TEST(M2lOffsets, DenseOperatorGivesTheOnTheFlyLocals) {
  // A far pair of unequal nodes (h_S = h_T / 2) off every axis, separated
  // as mlfmm's theta = 0.5 allows (sqrt(3) (h_T + h_S) <= 0.5 |dc|). The
  // two forms sum the same 3P = 375 terms per row in different orders, from
  // entries rounded in Real a few times each: a forward error bound of
  // (3P + a few) eps_Real times the row's sum of |terms|; 2 x 3P eps is
  // that bound with room. Measured: about 1e-16 (double) and 1e-7 (float).
  // A sign error in d, or a and b swapped, gives O(1).
  const ChebyshevBasis basis(kOrder);
  const double ht = 0.8, hs = 0.4;
  const Vec3 dc = Vec3(7.3, -2.1, 1.4) * ht;
  const double bound = 2.0 * 3 * basis.points();
  EXPECT_LT(scaledDifference<double>(basis, dc, hs, ht), bound * std::numeric_limits<double>::epsilon());
  EXPECT_LT(scaledDifference<float>(basis, dc, hs, ht), bound * std::numeric_limits<float>::epsilon());
}

// |A - B|_F / |B|_F
double relFrobenius(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) { return (a - b).norm() / b.norm(); }

TEST(M2lOffsets, OperatorDependsOnTheScaleFreeOffsetUpToCubeSymmetries) {
  // T is homogeneous of degree -2: scaling the pair by s scales the
  // operator by s^-2. A mirror (x -> -x) or an axis swap (x <-> y) maps the
  // Chebyshev grid onto itself (its points are symmetric about 0 on every
  // axis), so the mirrored or swapped pair's operator is the original with
  // its points and components relabelled, and a sign per mirrored
  // component. Equal in exact arithmetic; in double the entries differ by
  // the rounding of d (1e-16 relative): 1e-13.
  const ChebyshevBasis basis(kOrder);
  const UnitAxes<double> g(basis);
  const int p = basis.points(), q = basis.order();
  const double ht = 1.0, hs = 2.0;
  const Vec3 dc(9.5, 3.0, -1.5);
  const Eigen::MatrixXd k = m2lMatrix(g.view(), dc, hs, ht);
  const double s = 3.7;
  EXPECT_LT(relFrobenius(s * s * m2lMatrix(g.view(), s * dc, s * hs, s * ht), k), 1e-13);

  // Relabelled: point a = (ax q + ay) q + az
  const auto relabel = [&](const Eigen::MatrixXd& from, auto point, std::array<int, 3> component,
                           std::array<double, 3> sign) {
    Eigen::MatrixXd to(3 * p, 3 * p);
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) {
        for (int a = 0; a < p; ++a) {
          for (int b = 0; b < p; ++b) {
            to(component[static_cast<size_t>(i)] * p + point(a), component[static_cast<size_t>(j)] * p + point(b)) =
                sign[static_cast<size_t>(i)] * sign[static_cast<size_t>(j)] * from(i * p + a, j * p + b);
          }
        }
      }
    }
    return to;
  };
  const auto mirrorX = [&](int a) { return ((q - 1 - a / (q * q)) * q + (a / q) % q) * q + a % q; };
  EXPECT_LT(relFrobenius(relabel(k, mirrorX, {0, 1, 2}, {-1, 1, 1}),
                         m2lMatrix(g.view(), Vec3(-dc[0], dc[1], dc[2]), hs, ht)),
            1e-13);
  const auto swapXY = [&](int a) { return (((a / q) % q) * q + a / (q * q)) * q + a % q; };
  EXPECT_LT(relFrobenius(relabel(k, swapXY, {1, 0, 2}, {1, 1, 1}),
                         m2lMatrix(g.view(), Vec3(dc[1], dc[0], dc[2]), hs, ht)),
            1e-13);
  // And the keys must tell a different offset apart: the operator moves
  EXPECT_GT(relFrobenius(m2lMatrix(g.view(), dc + Vec3(0.5, 0, 0), hs, ht), k), 1e-2);
}

TEST(M2lOffsets, KeysAreCountedAsBuiltByHand) {
  // Ten nodes (centre, half width), two "classes" (nodes 0-3, 4-9), seven
  // far entries (target <- source):
  //   0 <- 1  (8, 0, 0) h, h_S = h_T = 1
  //   2 <- 3  the same offset and sizes:   the same absolute key
  //   4 <- 5  (16, 0, 0), h = 2:           the same scale-free key
  //   0 <- 6  (0, -8, 0):                  the same symmetric key
  //   0 <- 7  (4, 0, 0), h_S = 1/2:        a key of its own
  //   0 <- 8  (8.001, 0, 0):               beyond the resolution: its own
  //   2 <- 9  (8, 0, 0), h_S = 1/2:        the size ratio alone differs: its own
  BoxTree t;
  const std::vector<std::pair<Vec3, double>> nodes = {
      {Vec3(0, 0, 0), 1.0},  {Vec3(8, 0, 0), 1.0},  {Vec3(20, 0, 0), 1.0}, {Vec3(28, 0, 0), 1.0},
      {Vec3(0, 0, 0), 2.0},  {Vec3(16, 0, 0), 2.0}, {Vec3(0, -8, 0), 1.0}, {Vec3(4, 0, 0), 0.5},
      {Vec3(8.001, 0, 0), 1.0}, {Vec3(28, 0, 0), 0.5}};
  for (const auto& [c, h] : nodes) {
    t.centre.push_back(c);
    t.halfWidth.push_back(h);
  }
  InteractionList far;
  far.begin = {0, 4, 4, 6, 6, 7, 7, 7, 7, 7, 7};
  far.source = {1, 6, 7, 8, 3, 9, 5};
  const std::vector<int> classBegin = {0, 4};
  const M2lOffsetCount c = countM2lOffsets(t, far, classBegin);
  EXPECT_EQ(c.entries, 7);
  EXPECT_EQ(c.absoluteKeys, 6);
  EXPECT_EQ(c.scaleFreeKeys, 5);
  EXPECT_EQ(c.symmetricKeys, 4);
  EXPECT_EQ(c.entriesSharingKey, 3);
  EXPECT_EQ(c.largestKeyEntries, 3);
  EXPECT_EQ(c.largestSymmetricKeyEntries, 4);
  EXPECT_EQ(c.sameClassEntries, 3);  // 0 <- 1, 2 <- 3, 4 <- 5
}

TEST(M2lOffsets, SharedCubeRepeatsOffsetsWithinTheFarFieldBound) {
  // Scenes B and A at N = 3000 as Mlfmm.MatchesDirectOnScenesWithinTheMeasuredBound
  // (leaf size 16, order 5, every facing separated pair through the far
  // field, double): with each normal class's own cube the offsets of
  // entries across classes lie on no common lattice; with one cube for all
  // they do, and the far field stays within that test's bounds (twice its
  // measured errors: B 2.5e-5 max over the largest |y| and 1e-5 relative
  // L2, A 2e-5 and 3e-6). The metrics count what the lists hold.
  struct Case {
    const char* file;
    double maxRel, relL2;
  };
  for (const Case& c : {Case{"b.json", 2.5e-5, 1e-5}, Case{"a.json", 2e-5, 3e-6}}) {
    SCOPED_TRACE(c.file);
    const Patches& p = testing::cachedScene(c.file, 3000).patches;
    const RgbField x = testing::testField(p.size());
    const RgbField direct = testing::applyOnce(*makeDirectOperator(p, Precision::Double), x);
    double perKey[2] = {0, 0};  // entries per scale-free key: own cubes, shared cube
    for (bool shared : {false, true}) {
      SCOPED_TRACE(shared ? "shared cube" : "own cubes");
      MlfmmOptions o;
      o.leafSize = 16;
      o.theta = testing::kMeasuredTheta;
      o.tensorCost = 1e-9;
      o.mixedTolerance = 0.0;
      o.sharedCube = shared;
      auto op = makeMlfmm(p, o, Precision::Double);
      const RgbField y = testing::applyOnce(*op, x);
      const auto params = op->parameters();
      const auto& m2l = params["m2l_offsets"];
      const auto entries = m2l["entries"].get<Index>();
      EXPECT_EQ(entries, params["lists"]["far_m2l_entries"].get<Index>());
      EXPECT_GT(entries, 0) << "M2L is exercised";
      EXPECT_LE(m2l["symmetric_keys"].get<Index>(), m2l["scale_free_keys"].get<Index>());
      EXPECT_LE(m2l["scale_free_keys"].get<Index>(), m2l["absolute_keys"].get<Index>());
      RecordProperty(std::string(c.file) + (shared ? " shared" : " own"), m2l.dump());
      perKey[shared ? 1 : 0] = static_cast<double>(entries) / m2l["scale_free_keys"].get<double>();
      const double maxRel = (y - direct).cwiseAbs().maxCoeff() / direct.cwiseAbs().maxCoeff();
      EXPECT_LT(maxRel, c.maxRel);
      EXPECT_LT((y - direct).norm() / direct.norm(), c.relL2);
    }
    // Measured (this commit), entries per scale-free key, own cubes / shared
    // cube: B 1.76 (3624 entries, 2062 keys) / 11.6 (2000, 172); A 1.0
    // (24, 24) / 2.4 (48, 20)
    EXPECT_GE(perKey[1], 2.0);
    EXPECT_GT(perKey[1], 1.5 * perKey[0]);
  }
}

TEST(M2lOffsets, PerOffsetOperatorsGiveTheOnTheFlyResults) {
  // The experimental per-offset M2L (methods/m2l_per_offset.hpp) over the
  // shared cube, every entry through its key's operator (min entries 1),
  // against the same tree's on-the-fly M2L, at N = 3000 with every facing
  // separated pair through the far field (as the tests above), at order 3
  // (P = 27: a thousand keys' dense operators at order 5 would hold a GB):
  //   dense, double: the same sums in another order, 1e-12 of max |y|,
  //     per scale-free key and per key up to the cube symmetries
  //   dense, float: both float's rounding of those sums; float differs
  //     from double by under 6.1e-7 of max |y| here
  //     (Mlfmm.FloatAgreesWithDouble), so the two by under 3e-6
  //   truncated at 1e-7 (double): measured 9.9e-9 (B, mean rank 53 of
  //     81) and 1.9e-9 (A, 43), bound 1e-7; the far
  //     field's own error here is 1.1e-3 (B) and 7.8e-4 (A) of max |y|
  //     (order 3, Mlfmm.MatchesDirectOnScenesWithinTheMeasuredBound)
  for (const char* file : {"b.json", "a.json"}) {
    SCOPED_TRACE(file);
    const Patches& p = testing::cachedScene(file, 3000).patches;
    const RgbField x = testing::testField(p.size());
    MlfmmOptions o;
    o.leafSize = 16;
    o.tensorCost = 1e-9;
    o.mixedTolerance = 0.0;
    o.sharedCube = true;
    o.order = 3;
    // planar: the planar nodes' contracted operators (methods/planar_nodes.hpp),
    // off where the counts are the keys'
    const auto run = [&](int minEntries, double tolerance, Precision precision, nlohmann::json* params = nullptr,
                         bool bySymmetry = false, bool planar = false) {
      MlfmmOptions q = o;
      q.m2lPerOffsetMinEntries = minEntries;
      q.m2lRankTolerance = tolerance;
      q.m2lBySymmetry = bySymmetry;
      q.planarNodes = planar;
      auto op = makeMlfmm(p, q, precision);
      const RgbField y = testing::applyOnce(*op, x);
      if (params) *params = op->parameters();
      return y;
    };
    nlohmann::json params;
    const RgbField fly = run(0, 0.0, Precision::Double);
    const RgbField dense = run(1, 0.0, Precision::Double, &params);
    const double scale = fly.cwiseAbs().maxCoeff();
    const auto& per = params["m2l_per_offset"];
    EXPECT_EQ(per["covered_entries"].get<Index>(), params["m2l_offsets"]["entries"].get<Index>());
    EXPECT_EQ(per["operators"].get<Index>(), params["m2l_offsets"]["scale_free_keys"].get<Index>());
    EXPECT_LT((dense - fly).cwiseAbs().maxCoeff() / scale, 1e-12);
    // Keys of at least 16 entries on B, 4 on A (at 3000 patches keys
    // average 11.6 entries on B, 2.4 on A): the others stay on the fly, the
    // same sums
    const RgbField partly = run(std::string(file) == "b.json" ? 16 : 4, 0.0, Precision::Double, &params);
    EXPECT_GT(params["m2l_per_offset"]["covered_entries"].get<Index>(), 0);
    EXPECT_LT(params["m2l_per_offset"]["covered_entries"].get<Index>(),
              params["m2l_offsets"]["entries"].get<Index>()) << "a mix of covered and on-the-fly entries";
    EXPECT_LT((partly - fly).cwiseAbs().maxCoeff() / scale, 1e-12);
    const RgbField flyF = run(0, 0.0, Precision::Float);
    const RgbField denseF = run(1, 0.0, Precision::Float);
    EXPECT_LT((denseF - flyF).cwiseAbs().maxCoeff() / scale, 3e-6);
    // Up to the cube symmetries: fewer operators, the same sums (relabelled)
    const RgbField sym = run(1, 0.0, Precision::Double, &params, true);
    EXPECT_EQ(params["m2l_per_offset"]["operators"].get<Index>(), params["m2l_offsets"]["symmetric_keys"].get<Index>());
    EXPECT_GT(params["m2l_per_offset"]["relabels"].get<Index>(), 0) << "relabelling is exercised";
    EXPECT_LT((sym - fly).cwiseAbs().maxCoeff() / scale, 1e-12);
    const RgbField low = run(1, 1e-7, Precision::Double, &params);
    const double lowErr = (low - fly).cwiseAbs().maxCoeff() / scale;
    std::ostringstream note;
    note << std::scientific << lowErr << " at mean rank " << params["m2l_per_offset"]["mean_rank"].get<double>();
    RecordProperty(std::string(file) + " truncated 1e-7", note.str());
    EXPECT_LT(lowErr, 1e-7);
    // Planar nodes: on B every wall but the bilinear left one, on A's
    // spheres only nodes of one patch. Dense, up to the symmetries,
    // truncated, and with planar groups too small for their own operator
    // merged into their offset's tensor one: on B the same bounds, as its
    // flat walls' normals agree to 1e-13 (their coordinates' rounding) and
    // round to the axes, so the contraction with one normal is exact to
    // rounding; on A a node's normal is its one patch's rounded to a
    // multiple of 1e-9 and renormalised (planar_nodes.hpp): a few 1e-9 of
    // each planar side's factor at worst, measured 2.8e-11 of max |y|
    // before the renormalisation; bound 1e-9, empirical (35x the measure)
    const bool b = std::string(file) == "b.json";
    const RgbField planarSym = run(1, 0.0, Precision::Double, &params, true, true);
    const auto& planar = params["m2l_per_offset"];
    if (b) {
      EXPECT_GT(planar["planar_entries"].get<Index>(), 0);
      EXPECT_GT(planar["half_planar_entries"].get<Index>(), 0);
      EXPECT_GT(planar["operators"].get<Index>(), params["m2l_offsets"]["symmetric_keys"].get<Index>())
          << "normals split the keys";
    }
    EXPECT_EQ(planar["covered_entries"].get<Index>(), params["m2l_offsets"]["entries"].get<Index>());
    const double planarBound = b ? 1e-12 : 1e-9;
    EXPECT_LT((planarSym - fly).cwiseAbs().maxCoeff() / scale, planarBound);
    const RgbField planarLow = run(1, 1e-7, Precision::Double, &params, true, true);
    RecordProperty(std::string(file) + " planar truncated 1e-7",
                   ::testing::PrintToString((planarLow - fly).cwiseAbs().maxCoeff() / scale));
    EXPECT_LT((planarLow - fly).cwiseAbs().maxCoeff() / scale, 1e-7)
        << "with the node normals unrounded (12d6bfc) this failed with Eigen's BDCSVD unchecked (1.7e-6); "
           "M2lLowRank.MeetsItsBoundWhereEigensDivideAndConquerSvdDoesNot now guards that";
    const int some = b ? 16 : 4;
    run(some, 0.0, Precision::Double, &params, true, false);
    const Index tensorCovered = params["m2l_per_offset"]["covered_entries"].get<Index>();
    const RgbField planarPartly = run(some, 0.0, Precision::Double, &params, true, true);
    EXPECT_EQ(params["m2l_per_offset"]["covered_entries"].get<Index>(), tensorCovered)
        << "small planar groups join their offset's tensor operator";
    if (b) {
      EXPECT_GT(params["m2l_per_offset"]["planar_entries_merged"].get<Index>(), 0) << "the merge is exercised";
    }
    EXPECT_LT((planarPartly - fly).cwiseAbs().maxCoeff() / scale, planarBound);
  }
}

}  // namespace
}  // namespace radfmm
