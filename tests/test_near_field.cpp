// The exact near field (issue 4; methods/near_field_correction) in a closed
// cube, where the point rule (2) fails (method.md, section 1): row sums, the
// furnace and the spectral radius of F, with every pair exact, with the
// default threshold, and with the point rule; and every fast method with the
// exact near field against the direct method with the same form factor.

#include <gtest/gtest.h>

#include <fmt/format.h>

#include <cmath>
#include <limits>

#include "analysis/energy_checks.hpp"
#include "core/error.hpp"
#include "kernel/form_factor.hpp"
#include "kernel/polygon_form_factor.hpp"
#include "methods/make_operator.hpp"
#include "methods/near_field_correction.hpp"
#include "scene/generate.hpp"
#include "scene/random_patches.hpp"
#include "scene/scene_file.hpp"
#include "solver/jacobi.hpp"

namespace radfmm {
namespace {

constexpr double kEveryPair = std::numeric_limits<double>::infinity();

// A closed cube of side `side` seen from inside, uniform rho and E = 1.
Patches cube(Index n, double rho, double side = 1.0) {
  const std::string text = fmt::format(
      R"({{"format": "radfmm-scene", "version": 1, "shapes": [{{"type": "box",
         "min": [0, 0, 0], "max": [{s}, {s}, {s}], "inward": true,
         "reflectance": [{r}, {r}, {r}], "emission": [1, 1, 1]}}]}})",
      fmt::arg("s", side), fmt::arg("r", rho));
  return generateScene(parseScene(text, "cube", "."), n).patches;
}

std::unique_ptr<GatherOperator> directOperator(const Patches& p, FormFactorOptions formFactor) {
  MethodOptions o;
  o.precision = Precision::Double;
  o.formFactor = formFactor;
  return makeOperator(o, p);
}

const FormFactorOptions kPoint{FormFactorRule::Point, 1.0};
const FormFactorOptions kExact{FormFactorRule::Polygon, kEveryPair};
// Issue 4's fixed threshold (these tests measure it); the tolerance rule
// of issue 15 (the default) is tested in tests/test_near_tol.cpp.
const FormFactorOptions kDefault{FormFactorRule::Polygon, kDefaultPolygonThreshold};
const FormFactorOptions kTolerance{};


// The largest eigenvalue of F: its entries are non-negative, so power
// iteration from the ones vector converges to the Perron root (the cube's
// symmetry makes it fast: 100 steps move it by less than 1e-12 here).
double spectralRadius(GatherOperator& op, Index n) {
  RgbField x = RgbField::Ones(n, 3), y;
  double lambda = 0.0;
  for (int k = 0; k < 100; ++k) {
    op.apply(x, y);
    lambda = y.col(0).norm() / x.col(0).norm();
    x = y / y.col(0).norm();
  }
  return lambda;
}

TEST(ExactNearField, DefaultIsPolygonByTolerance) {
  EXPECT_EQ(kTolerance.rule, FormFactorRule::Polygon);
  EXPECT_EQ(kTolerance.threshold, 0.0);
  EXPECT_EQ(kTolerance.nearTol, kDefaultNearTol);
}

TEST(ExactNearField, EveryPairExactCubeRowSumsAreOne) {
  // A closed polyhedron: the exact factors from any interior point sum to 1
  // (the projected hemisphere), so every row sum is 1 to rounding; 1e-9
  // allows N-term summation in double with a wide margin (measured 4e-15).
  for (double side : {1.0, 1e-8, 1e8}) {  // scale-free: the kernel frame
    const Patches p = cube(768, 0.5, side);
    auto op = directOperator(p, kExact);
    const Eigen::VectorXd s = rowSums(*op, p.size());
    EXPECT_LT((s.array() - 1.0).abs().maxCoeff(), 1e-9) << "side " << side;
  }
}

TEST(ExactNearField, PointRuleCubeRowSumsExceedOne) {
  // method.md, section 1: the point rule's largest row sum in a cube split
  // into two triangles per square is 1.20 at every N (measured 1.2005 at
  // 768, 1.2001 at 3,072); its smallest is above 1 too.
  for (Index n : {768, 3072}) {
    const Patches p = cube(n, 0.5);
    auto op = directOperator(p, kPoint);
    const Eigen::VectorXd s = rowSums(*op, p.size());
    EXPECT_NEAR(s.maxCoeff(), 1.20, 0.005) << "N " << n;
    EXPECT_GT(s.minCoeff(), 1.0) << "N " << n;
  }
}

TEST(ExactNearField, DefaultThresholdCubeRowSumsWithinBound) {
  // Threshold 4: pairs beyond 4 source sizes keep the point rule, whose
  // error (size/distance)^2 leaves the row sums near 1. Measured: 1.00030 to
  // 1.00105 at N = 768, 0.99950 to 1.00139 at 3,072 (threshold 2: up to
  // 1.0052; 8: 1.0003). Bound: within 2e-3 of 1, half the seed's 1/255.
  for (Index n : {768, 3072}) {
    const Patches p = cube(n, 0.5);
    auto op = directOperator(p, kDefault);
    const Eigen::VectorXd s = rowSums(*op, p.size());
    EXPECT_LT((s.array() - 1.0).abs().maxCoeff(), 2e-3) << "N " << n;
  }
}

TEST(ExactNearField, CubeFurnaceIsExactWithEveryPairExact) {
  // Uniform E = 1 and rho in a closed room: after k Jacobi steps
  // R = 1 + rho + ... + rho^k at every patch, exactly when the row sums are 1
  // (1e-9: rounding, as above). The point rule is off at the corners by a
  // fifth of the reflected term (method.md); the default threshold by at
  // most 2e-3 of it (row sums within 2e-3, measured 1.4e-3).
  const double rho = 0.5;
  const int k = 6;
  double expected = 0.0;
  for (int m = 0; m <= k; ++m) expected += std::pow(rho, m);
  const double reflected = expected - 1.0;
  const Patches p = cube(768, rho);
  const auto furnaceError = [&](const FormFactorOptions& ff) {
    auto op = directOperator(p, ff);
    const RgbField r = solveJacobi(*op, p, {.iterations = k}).radiosity;
    return (r.array() - expected).abs().maxCoeff() / reflected;
  };
  EXPECT_LT(furnaceError(kExact), 1e-9);
  EXPECT_LT(furnaceError(kDefault), 2e-3);
  EXPECT_GT(furnaceError(kPoint), 0.2);
}

TEST(ExactNearField, CubeSpectralRadius) {
  // Every pair exact: F is row-stochastic, so its spectral radius is 1
  // (1e-9: rounding). The point rule's exceeds 1 (method.md: 1.044 at
  // N = 768, 1.023 at 3,072; measured 1.04421 and 1.02269), so Jacobi with
  // rho near 1 diverges. Default threshold: measured 1.00066 and 1.00038;
  // bound 1e-3 above 1 (Jacobi converges for rho < 0.999).
  for (Index n : {768, 3072}) {
    const Patches p = cube(n, 0.5);
    if (n == 768) {
      auto exact = directOperator(p, kExact);
      EXPECT_NEAR(spectralRadius(*exact, p.size()), 1.0, 1e-9);
    }
    auto point = directOperator(p, kPoint);
    EXPECT_NEAR(spectralRadius(*point, p.size()), n == 768 ? 1.044 : 1.023, 1e-3) << "N " << n;
    auto standard = directOperator(p, kDefault);
    const double rhoDefault = spectralRadius(*standard, p.size());
    EXPECT_GT(rhoDefault, 1.0 - 1e-3) << "N " << n;
    EXPECT_LT(rhoDefault, 1.0 + 1e-3) << "N " << n;
  }
}

TEST(ExactNearField, ConvexAndCoplanarPairsStoreNothing) {
  // An outward sphere (every near pair back to back) and a flat plate (every
  // pair coplanar): both rules give 0, so C stores no pair (scene A at
  // N = 20,000 stores none of its 2.4 million near pairs).
  const std::string text = R"({"format": "radfmm-scene", "version": 1, "shapes": [
      {"type": "sphere", "center": [0, 0, 0], "radius": 1, "reflectance": [0.5, 0.5, 0.5]},
      {"type": "quad", "corners": [[3, 0, 0], [4, 0, 0], [4, 1, 0], [3, 1, 0]],
       "reflectance": [0.5, 0.5, 0.5]}]})";
  const Patches p = generateScene(parseScene(text, "convex", "."), 2000).patches;
  const NearFieldCorrection c = makeNearFieldCorrection(p, kDefaultPolygonThreshold);
  EXPECT_GT(c.candidatePairs, 10 * p.size());
  EXPECT_EQ(c.pairs(), 0);
}

TEST(ExactNearField, SampledRowsMatchTheFullCorrection) {
  // The sampled-error reference (directGatherRows) builds C for its rows
  // only: the same rows of the same matrix, bit for bit.
  const Patches p = cube(768, 0.5);
  const NearFieldCorrection full = makeNearFieldCorrection(p, kDefaultPolygonThreshold);
  const std::vector<Index> rows = {0, 17, 400, 767};
  const NearFieldCorrection some = makeNearFieldCorrection(p, kDefaultPolygonThreshold, rows);
  for (size_t k = 0; k < rows.size(); ++k) {
    const Eigen::SparseVector<double> a = full.c.row(rows[k]);
    const Eigen::SparseVector<double> b = some.c.row(static_cast<Index>(k));
    EXPECT_EQ((Eigen::VectorXd(a) - Eigen::VectorXd(b)).cwiseAbs().maxCoeff(), 0.0);
  }
  EXPECT_THROW(makeNearFieldCorrection(p, 0.0), InputError);
  EXPECT_THROW(makeNearFieldCorrection(p, -1.0), InputError);
}

TEST(ExactNearField, NearPairSearchMatchesABruteForceScan) {
  // The grid search against every pair, on triangles of mixed sizes (the
  // grid's cells follow the largest): the same pairs and the same entries,
  // at thresholds below one size, the default, and infinity.
  // Random triangles in the unit cube, half of size 0.03 and half of 0.15
  const Patches small = randomPatches(600, 41, 0.03), large = randomPatches(300, 42, 0.15);
  Eigen::Matrix<double, Eigen::Dynamic, 9> v(small.size() + large.size(), 9);
  v << small.vertices, large.vertices;
  const Index n = v.rows();
  const Patches p = makePatches(v, RgbField::Constant(n, 3, 0.5), RgbField::Zero(n, 3),
                                std::vector<int>(static_cast<size_t>(n), 0), {"random"});
  const Eigen::VectorXd size = triangleSizes(p);
  ASSERT_GT(size.maxCoeff(), 2 * size.minCoeff());
  const KernelFrame frame = kernelFrame(p);
  for (double t : {0.5, kDefaultPolygonThreshold, kEveryPair}) {
    const NearFieldCorrection c = makeNearFieldCorrection(p, t);
    const Eigen::MatrixXd stored = Eigen::MatrixXd(c.c);
    Index candidates = 0;
    for (Index i = 0; i < p.size(); ++i) {
      for (Index j = 0; j < p.size(); ++j) {
        if (j == i || !((p.centre.row(i) - p.centre.row(j)).norm() < t * size(j))) {
          EXPECT_EQ(stored(i, j), 0.0) << i << " " << j << " t " << t;
          continue;
        }
        ++candidates;
        // The same numbers as the correction computes (kernel frame)
        double ci[3], ni[3], cj[3], nj[3], v[9];
        for (int d = 0; d < 3; ++d) {
          ci[d] = (p.centre(i, d) - frame.origin[d]) / frame.scale;
          cj[d] = (p.centre(j, d) - frame.origin[d]) / frame.scale;
          ni[d] = p.normal(i, d);
          nj[d] = p.normal(j, d);
          for (int k = 0; k < 3; ++k) v[3 * k + d] = (p.vertices(j, 3 * k + d) - frame.origin[d]) / frame.scale;
        }
        const double expected = polygonFormFactor(ci, ni, v) -
                                pointFormFactor(ci, ni, cj, nj, p.area(j) / (frame.scale * frame.scale));
        // (1e-15 absolute, the drop threshold, plus 1e-13 relative: the
        // frame is applied as a division here, as a multiplication by its
        // inverse there, which moves a difference of two O(F) numbers by
        // ~1e-17, and a large one by some ulps)
        EXPECT_NEAR(stored(i, j), std::abs(expected) > 1e-15 ? expected : 0.0,
                    1e-15 + 1e-13 * std::abs(expected))
            << i << " " << j;
      }
    }
    EXPECT_EQ(c.candidatePairs, candidates) << "t " << t;
  }
}

TEST(ExactNearField, FastMethodsKeepTheirErrorAgainstDirectWithTheSameFormFactor) {
  // C (and with the tolerance rule the quadrature band) is added
  // identically to the direct and the fast operator, so the fast method's
  // error against direct is the same for every form factor (to rounding:
  // 1e-12 of the field's size, double throughout): the fits approximate
  // Eq. (2) alone. N = 6,144 and
  // K = 3 give 113 patches per face box, more than P = 80, so the far field
  // is approximated (with fewer, boxes switch to their exact shortcut).
  const Patches p = cube(6144, 0.5);
  const RgbField x = RgbField::Ones(p.size(), 3);
  for (const char* method : {"pre-fmm-s", "pre-fmm-r", "slfmm"}) {
    RgbField difference[3];
    int k = 0;
    for (const FormFactorOptions& ff : {kPoint, kDefault, kTolerance}) {
      MethodOptions o;
      o.method = method;
      o.precision = Precision::Double;
      o.box.boxes = 3;
      o.formFactor = ff;
      RgbField fast, direct;
      makeOperator(o, p)->apply(x, fast);
      directOperator(p, ff)->apply(x, direct);
      difference[k++] = fast - direct;
    }
    EXPECT_GT(difference[0].cwiseAbs().maxCoeff(), 1e-8) << method << ": a real approximation";
    EXPECT_LT((difference[1] - difference[0]).cwiseAbs().maxCoeff(), 1e-12) << method;
    EXPECT_LT((difference[2] - difference[0]).cwiseAbs().maxCoeff(), 1e-12) << method;
  }
}

}  // namespace
}  // namespace radfmm
