// mlfmm (methods/mlfmm.hpp) against the direct sum: a tree of root leaves is
// the direct sum; on scenes A and B at small N the far field's error is
// within the measured bound and falls with the order; threads do not change
// a bit; the Chebyshev M2M keeps the moments the interpolation promises.

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <omp.h>

#include <map>
#include <string>

#include "methods/chebyshev.hpp"
#include "methods/make_operator.hpp"
#include "methods/mlfmm.hpp"
#include "scene/generate.hpp"
#include "scene/random_patches.hpp"
#include "scene/scene_file.hpp"
#include "scene_fields.hpp"
#include "small_tree_options.hpp"

namespace radfmm {
namespace {

using testing::applyOnce;
using testing::testField;

const Patches& scene(const std::string& file, Index n) { return testing::cachedScene(file, n).patches; }

double maxAbs(const RgbField& a, const RgbField& b) { return (a - b).cwiseAbs().maxCoeff(); }
double relL2(const RgbField& a, const RgbField& b) { return (a - b).norm() / b.norm(); }

TEST(Mlfmm, RootLeavesAreTheDirectSum) {
  // Leaf size above N: every normal class is one leaf, so every pair is
  // dropped as zero or summed by P2P (order 10 makes any far pass cost
  // more than the pairs). In double the sums differ from direct's by the
  // order of summation and by the dropped pairs, whose cosines are below
  // 1e-12 of |d| (kZeroCosineTolerance): 1e-12 relative. Mixed pairs are
  // refined exactly (--mixed-tol 0), the budget's own test is
  // test_mixed_pairs.cpp.
  const Patches p = randomPatches(900, 7, 0.03);
  const RgbField x = testField(p.size());
  const RgbField direct = applyOnce(*makeDirectOperator(p, Precision::Double), x);
  MlfmmOptions o;
  o.leafSize = 1000;
  o.order = 10;
  o.mixedTolerance = 0.0;
  auto op = makeMlfmm(p, o, Precision::Double);
  const RgbField y = applyOnce(*op, x);
  const auto params = op->parameters();
  EXPECT_EQ(params["patch_pairs"]["facing_far_field"].get<Index>(), 0);
  EXPECT_EQ(params["tree"]["leaves"].get<int>(), 6);
  EXPECT_LT(maxAbs(y, direct) / direct.cwiseAbs().maxCoeff(), 1e-12);
}

TEST(Mlfmm, PairClassesAddUpToAllPairs) {
  const Patches& p = scene("a.json", 3000);
  MlfmmOptions o;
  o.leafSize = 16;
  o.tensorCost = 1e-9;
  const auto params = makeMlfmm(p, o, Precision::Float)->parameters();
  const auto& pairs = params["patch_pairs"];
  const Index total = pairs["zero"].get<Index>() + pairs["facing_far_field"].get<Index>() +
                      pairs["mixed_dropped"].get<Index>() + pairs["mixed_far_field"].get<Index>() +
                      pairs["direct"].get<Index>();
  EXPECT_EQ(total, p.size() * p.size()) << "every patch pair, i = j included, in one class";
}

struct SceneCase {
  const char* file;
  int order;
  double theta;
  double minFarShare;    // of the patch pairs: the far field must carry them
  double maxRel, relL2;  // measured bounds (see the test)
};

TEST(Mlfmm, MatchesDirectOnScenesWithinTheMeasuredBound) {
  // N = 3000, leaf size 16, every facing separated pair through the far
  // field (at this N the cost rule would sum most of them directly), both
  // in double so that only the far field's interpolation differs. The far
  // field carries 75% of B's pairs, 3.3% of A's (A's sphere pairs are mostly
  // mixed at this N: terminators, or zero pairs the bounds cannot prove).
  // Measured (this commit), max |y - direct| over the largest |y| and
  // relative L2: B p=3 1.1e-3 / 4.7e-4, p=5 1.1e-5 / 5.0e-6; A p=3
  // 7.8e-4 / 2.4e-4, p=5 9.0e-6 / 1.4e-6, at theta 0.5; at the default
  // theta 0.6, p=5: B 6.6e-5 / 2.2e-5, A 1.6e-5 / 1.7e-6 (a95a453). The bounds are about
  // twice those: the test guards the convergence in the order, not a tuned number.
  // Mixed pairs are refined exactly (--mixed-tol 0): the far field alone is
  // under test here, the budget in test_mixed_pairs.cpp.
  constexpr double kOld = testing::kMeasuredTheta;
  const SceneCase cases[] = {{"b.json", 3, kOld, 0.5, 2.5e-3, 1e-3},
                             {"b.json", 5, kOld, 0.5, 2.5e-5, 1e-5},
                             {"b.json", 5, kDefaultTheta, 0.5, 1.3e-4, 4.5e-5},
                             {"a.json", 3, kOld, 0.02, 2e-3, 5e-4},
                             {"a.json", 5, kOld, 0.02, 2e-5, 3e-6},
                             {"a.json", 5, kDefaultTheta, 0.02, 3.2e-5, 3.5e-6}};
  for (const SceneCase& c : cases) {
    SCOPED_TRACE(std::string(c.file) + " order " + std::to_string(c.order) + " theta " + std::to_string(c.theta));
    const Patches& p = scene(c.file, 3000);
    const RgbField x = testField(p.size());
    const RgbField direct = applyOnce(*makeDirectOperator(p, Precision::Double), x);
    MlfmmOptions o;
    o.leafSize = 16;
    o.order = c.order;
    o.theta = c.theta;
    o.tensorCost = 1e-9;  // every facing, separated pair through the far field
    o.mixedTolerance = 0.0;
    auto op = makeMlfmm(p, o, Precision::Double);
    const RgbField y = applyOnce(*op, x);
    const auto params = op->parameters();
    const double share = params["pair_shares"]["facing_far_field"].get<double>();
    EXPECT_GT(share, c.minFarShare) << "the far field is exercised";
    for (const char* pass : {"far_m2l_entries", "far_m2p_entries", "far_p2l_entries"}) {
      EXPECT_GT(params["lists"][pass].get<Index>(), 0) << pass << ": each far pass is exercised";
    }
    const double maxRel = maxAbs(y, direct) / direct.cwiseAbs().maxCoeff();
    const double l2 = relL2(y, direct);
    const std::string key = fmt::format("{} p={} theta={}", c.file, c.order, c.theta);
    RecordProperty("max_rel " + key, fmt::format("{:.3g}", maxRel));
    RecordProperty("rel_l2 " + key, fmt::format("{:.3g}", l2));
    EXPECT_LT(maxRel, c.maxRel);
    EXPECT_LT(l2, c.relL2);
  }
}

TEST(Mlfmm, TheToolsDefaultsMatchDirectWithinTheMeasuredBound) {
  // defaultMlfmmOptions (what solve and run use: M2L per offset over the
  // shared cube, truncated at 1e-5, planar nodes and flat leaves, theta
  // 0.6) at the test's small tree (leaves of 16, every facing separated
  // pair through the far field, exact mixed pairs), double, against
  // direct on B and A at N = 3000. Measured: B 3.9e-6 / 2.0e-6, A 2.9e-5 /
  // 1.1e-5 (max over the largest |y|, relative L2; B's shared cube gives
  // another tree than MatchesDirect's own cubes); asserted about twice.
  struct Case {
    const char* file;
    double maxRel, relL2;
  };
  for (const Case& c : {Case{"b.json", 8e-6, 4e-6}, Case{"a.json", 6e-5, 2.2e-5}}) {
    SCOPED_TRACE(c.file);
    const Patches& p = scene(c.file, 3000);
    const RgbField x = testField(p.size());
    const RgbField direct = applyOnce(*makeDirectOperator(p, Precision::Double), x);
    MlfmmOptions o = defaultMlfmmOptions();
    o.leafSize = 16;
    o.tensorCost = 1e-9;
    o.mixedTolerance = 0.0;
    auto op = makeMlfmm(p, o, Precision::Double);
    const RgbField y = applyOnce(*op, x);
    const auto params = op->parameters();
    EXPECT_EQ(params["m2l_per_offset"]["mode"], "per-offset");
    EXPECT_GT(params["m2l_per_offset"]["covered_entries"].get<Index>(), 0) << "the operators are exercised";
    EXPECT_TRUE(params["tree"]["shared_cube"].get<bool>());
    EXPECT_GT(params["planar_nodes"]["nodes"].get<Index>(), 0);
    if (std::string(c.file) == "b.json") {
      EXPECT_GT(params["flat_leaves"]["leaves"].get<Index>(), 0) << "B's walls: flat leaves exercised";
    }
    const double maxRel = maxAbs(y, direct) / direct.cwiseAbs().maxCoeff();
    const double l2 = relL2(y, direct);
    RecordProperty(std::string("max_rel ") + c.file, fmt::format("{:.3g}", maxRel));
    RecordProperty(std::string("rel_l2 ") + c.file, fmt::format("{:.3g}", l2));
    EXPECT_LT(maxRel, c.maxRel);
    EXPECT_LT(l2, c.relL2);
  }
}

TEST(Mlfmm, OneAndTwoThreadsAgreeBitForBit) {
  // Every pass writes per node or per row, summing in list order: the
  // thread count changes the schedule, not one sum.
  const Patches& p = scene("a.json", 3000);
  const RgbField x = testField(p.size());
  MlfmmOptions o;
  o.leafSize = 16;
  o.tensorCost = 1e-9;
  auto op = makeMlfmm(p, o, Precision::Float);
  const int saved = omp_get_max_threads();
  omp_set_num_threads(1);
  const RgbField one = applyOnce(*op, x);
  omp_set_num_threads(2);
  const RgbField two = applyOnce(*op, x);
  omp_set_num_threads(saved);
  EXPECT_EQ((one - two).cwiseAbs().maxCoeff(), 0.0);
}

TEST(Mlfmm, FloatAgreesWithDouble) {
  // The same tree and lists in float and in double: the difference is
  // float's rounding of the pair loops and of the far field's operators.
  // Measured (this commit) on A and B at N = 3000: max |float - double|
  // over the largest |y| 6.1e-7 (B), 3.9e-7 (A): float's 6e-8 unit
  // roundoff grown by the sums (P2P sums in blocks, added in double). The
  // bound, 3e-6, is five times the larger.
  for (const char* file : {"b.json", "a.json"}) {
    const Patches& p = scene(file, 3000);
    const RgbField x = testField(p.size());
    MlfmmOptions o;
    o.leafSize = 16;
    o.tensorCost = 1e-9;
    const RgbField d = applyOnce(*makeMlfmm(p, o, Precision::Double), x);
    const RgbField f = applyOnce(*makeMlfmm(p, o, Precision::Float), x);
    const double rel = maxAbs(f, d) / d.cwiseAbs().maxCoeff();
    EXPECT_LT(rel, 3e-6) << file;
  }
}

TEST(Chebyshev, WeightsReproducePolynomialsBelowTheOrder) {
  // sum_m S(x_m, x) f(x_m) = f(x) for deg f < p: exact up to rounding (1e-13)
  for (int p : {1, 3, 5, 8}) {
    const ChebyshevBasis basis(p);
    std::vector<double> w(static_cast<size_t>(p));
    for (double x : {-1.0, -0.37, 0.0, 0.81, 1.0}) {
      basis.weights(x, w.data());
      for (int degree = 0; degree < p; ++degree) {
        double interp = 0.0;
        for (int m = 0; m < p; ++m) interp += w[static_cast<size_t>(m)] * std::pow(basis.nodes()[static_cast<size_t>(m)], degree);
        EXPECT_NEAR(interp, std::pow(x, degree), 1e-13) << "p " << p << " degree " << degree;
      }
    }
  }
}

TEST(Chebyshev, M2MKeepsTheMomentsOfPolynomialsBelowTheOrder) {
  // M2M alone, against the direct sum: for sources q_j at points y_j of a
  // child cell, P2M into the child and M2M into the parent give parent
  // weights whose moments sum_a f(X_a) M_a equal sum_j f(y_j) q_j for every
  // f of degree < p per axis (the far field of such f is then exact). In
  // parent units the child of octant o spans (s + [-1, 1]) / 2 per axis.
  const int p = 4;
  const ChebyshevBasis basis(p);
  const int points = basis.points();
  const double ys[3][3] = {{0.3, -0.8, 0.1}, {-0.95, 0.2, 0.7}, {0.0, 0.55, -0.4}};
  const double q[3] = {1.0, -0.5, 2.0};
  for (int octant : {0, 5, 7}) {
    const double s[3] = {(octant >> 2) & 1 ? 1.0 : -1.0, (octant >> 1) & 1 ? 1.0 : -1.0, octant & 1 ? 1.0 : -1.0};
    Eigen::VectorXd child = Eigen::VectorXd::Zero(points);
    std::vector<double> w(3 * p);
    for (int j = 0; j < 3; ++j) {
      for (int d = 0; d < 3; ++d) basis.weights(ys[j][d], w.data() + d * p);
      for (int a = 0; a < points; ++a) child[a] += q[j] * w[static_cast<size_t>(a / (p * p))] * w[static_cast<size_t>(p + (a / p) % p)] * w[static_cast<size_t>(2 * p + a % p)];
    }
    const Eigen::VectorXd parent = basis.childToParent(octant) * child;
    for (int e = 0; e < 3 * p; ++e) {
      const int ex = e % p, ey = (e / 2) % p, ez = (e / 3) % p;
      const auto f = [&](double x, double y, double z) { return std::pow(x, ex) * std::pow(y, ey) * std::pow(z, ez); };
      double direct = 0.0;
      for (int j = 0; j < 3; ++j) {
        direct += q[j] * f((ys[j][0] + s[0]) / 2, (ys[j][1] + s[1]) / 2, (ys[j][2] + s[2]) / 2);
      }
      double moment = 0.0;
      for (int a = 0; a < points; ++a) moment += parent[a] * f(basis.unit(a, 0), basis.unit(a, 1), basis.unit(a, 2));
      EXPECT_NEAR(moment, direct, 1e-12) << "octant " << octant << " exponents " << ex << ey << ez;
    }
  }
}

}  // namespace
}  // namespace radfmm
