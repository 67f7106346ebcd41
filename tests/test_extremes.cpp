// Parameters and geometry at their extremes (issue 7, parts 1-2): each case
// asserts what the method does there (exact, degraded within a measured
// bound, or a clear refusal), never a crash, an Inf or a NaN. The report's
// table "stability at the extremes" (experiments/stability.sh) runs the same
// cases through the CLI at a larger N.

#include <gtest/gtest.h>

#include <fmt/format.h>

#include <cmath>
#include <functional>
#include <limits>
#include <map>

#include "analysis/energy_checks.hpp"
#include "core/error.hpp"
#include "methods/make_operator.hpp"
#include "scene/generate.hpp"
#include "scene/patches.hpp"
#include "scene/scene_file.hpp"
#include "solver/jacobi.hpp"
#include "surfaces/surface_options.hpp"

namespace radfmm {
namespace {

const Patches& scene(const std::string& name, Index n) {
  static std::map<std::pair<std::string, Index>, Patches> cache;
  const auto key = std::make_pair(name, n);
  auto it = cache.find(key);
  if (it == cache.end()) {
    const auto file = std::string(RADFMM_SOURCE_DIR) + "/scenes/" + name + ".json";
    it = cache.emplace(key, generateScene(loadScene(file), n).patches).first;
  }
  return it->second;
}

Patches fromText(const std::string& shapes, Index n) {
  const std::string text =
      R"({"format": "radfmm-scene", "version": 1, "shapes": [)" + shapes + "]}";
  return generateScene(parseScene(text, "test", "."), n).patches;
}

RgbField gather(const MethodOptions& o, const Patches& p, const RgbField& x) {
  RgbField y;
  makeOperator(o, p)->apply(x, y);
  return y;
}

MethodOptions options(const std::string& method) {
  MethodOptions o;
  o.method = method;
  o.precision = Precision::Double;
  o.formFactor.rule = FormFactorRule::Point;
  return o;
}

// max |y - direct| for one apply to the emission (the direct light), and
// the operator's fits, on scene A at N = 3,000.
struct Outcome {
  double maxAbs;
  nlohmann::json parameters;
};
Outcome slfmmOnA(const std::function<void(MethodOptions&)>& set) {
  const Patches& p = scene("a", 3000);
  MethodOptions o = options("slfmm");
  set(o);
  auto op = makeOperator(o, p);
  RgbField y, direct;
  op->apply(p.emission, y);
  makeOperator(options("direct"), p)->apply(p.emission, direct);
  EXPECT_TRUE(y.allFinite());
  return {(y - direct).cwiseAbs().maxCoeff(), op->parameters()};
}

// Measured at N = 3,000 on scene A, one apply of SLFMM to the emission
// against direct, double, point rule (the default parameters give 9.1e-3 at
// K = 3). Bounds are the measured values x1.5 unless said otherwise.
constexpr double kDefaultError = 9.1e-3;

TEST(Extremes, BoxCountOneAndManyAreExact) {
  // K = 1: every pair is near. K = 40 (64,000 cells for 3,000 patches):
  // nearly every box holds fewer patches than P and takes its exact
  // shortcut. Both are the direct sum in another order (measured 3e-16).
  for (int k : {1, 40}) {
    EXPECT_LT(slfmmOnA([&](MethodOptions& o) { o.box.boxes = k; }).maxAbs, 1e-12) << "K " << k;
  }
}

TEST(Extremes, ProxyCounts) {
  // P = 1: one proxy per box fits nothing but the box's total: runs, finite,
  // 28x the default's error (measured 0.258). P larger than any box: every
  // box uses its own patches as proxies, exact (measured 4e-16).
  const auto at = [](long proxies) {
    return slfmmOnA([&](MethodOptions& o) {
      o.box.boxes = 3;
      o.box.surfaces.proxies = proxies;
      o.box.surfaces.checks = 4 * proxies;
    });
  };
  const double one = at(1).maxAbs;
  EXPECT_GT(one, 10 * kDefaultError);
  EXPECT_LT(one, 0.39);
  EXPECT_LT(at(100000).maxAbs, 1e-12);
}

TEST(Extremes, CheckCountsBelowAndFarAboveTheProxies) {
  // M < P is under-determined: the pseudo-inverse gives the minimum-norm
  // proxy values (documented in surfaces/fit.hpp), rank <= M. Measured:
  // M = 10: 9.0e-2; M = 79 (square, the worst): 0.104; M = 4P = 320:
  // 9.1e-3; M = 1,600 = 20P: 3.0e-3 (more checks, better fits, slower setup).
  const auto at = [](long checks) {
    return slfmmOnA([&](MethodOptions& o) {
      o.box.boxes = 3;
      o.box.surfaces.checks = checks;
    });
  };
  const Outcome few = at(10);
  EXPECT_LT(few.maxAbs, 0.14);
  // The R-checks (subset) are exactly M = 10 patches: rank <= 10 of 80
  // proxies. (The S-checks, icosa-xyz, round M up to whole icosahedral
  // layers: at least 60 triangles.)
  EXPECT_LE(few.parameters["r_fits"]["rank"]["max"].get<double>(), 10);
  EXPECT_LT(at(79).maxAbs, 0.16);
  EXPECT_LT(at(1600).maxAbs, 4.5e-3);  // measured 3.0e-3
}

TEST(Extremes, SurfaceRadius) {
  // Below the box's outer radius sqrt(3) h the surfaces cut through the
  // box: refused. At sqrt(3) h (touching the corners) the fits degrade 3x
  // (measured 2.9e-2); at 100 h the check surface sees every box as a
  // point and the error doubles (1.9e-2).
  EXPECT_THROW(slfmmOnA([](MethodOptions& o) { o.box.surfaces.radius = 1.7; }), InputError);
  const double touching =
      slfmmOnA([](MethodOptions& o) {
        o.box.boxes = 3;
        o.box.surfaces.radius = kOuterRadiusOverHalfWidth;
      }).maxAbs;
  EXPECT_LT(touching, 4.4e-2);
  const double far = slfmmOnA([](MethodOptions& o) {
                       o.box.boxes = 3;
                       o.box.surfaces.radius = 100;
                     }).maxAbs;
  EXPECT_LT(far, 2.9e-2);
}

TEST(Extremes, FitCutoffFromNoneToAggressive) {
  // The error is flat from no cutoff (0) to 1e-3 (the fits' condition
  // numbers here are at most 421, so nothing is cut) and the default 1e-6
  // sits on that flat part; at 1e-2 the kept condition number drops to 100
  // and the error grows (1.4e-2), at 0.5 to 0.22. The kept condition number
  // never exceeds 1 / cutoff.
  const auto at = [](double cutoff) {
    return slfmmOnA([&](MethodOptions& o) {
      o.box.boxes = 3;
      o.box.fitCutoff = cutoff;
    });
  };
  const double atDefault = at(kDefaultFitCutoff).maxAbs;
  for (double c : {0.0, 1e-12, 1e-9, 1e-4}) EXPECT_NEAR(at(c).maxAbs, atDefault, 1e-9) << c;
  for (double c : {1e-2, 0.1, 0.5}) {
    const Outcome o = at(c);
    EXPECT_GT(o.maxAbs, atDefault) << c;
    EXPECT_LE(o.parameters["s_fits"]["kept_condition_number"]["max"].get<double>(), 1.0 / c);
  }
}

TEST(Extremes, FloatAgainstDouble) {
  // Float pair loops against double for every method on the same fits:
  // measured 1e-7-level differences; 1e-5 is far below 1/255.
  const Patches& p = scene("b", 3000);
  for (const char* m : {"direct", "pre-fmm-s", "pre-fmm-r", "slfmm"}) {
    MethodOptions o = options(m);
    const RgbField d = gather(o, p, p.emission);
    o.precision = Precision::Float;
    const RgbField f = gather(o, p, p.emission);
    EXPECT_LT((f - d).cwiseAbs().maxCoeff(), 1e-5) << m;
  }
}

TEST(Extremes, ClosedCubeNearRhoOnePointDivergesPolygonConverges) {
  // rho = 0.999 in a closed cube: the point rule's spectral radius of F is
  // 1.044 at N = 768 (method.md), so rho F has 1.043 > 1: Jacobi must
  // detect the divergence and say so. With the exact near field (every pair
  // exact at this N), rho F has spectral radius 0.999: the update shrinks
  // every step, slowly (measured ratio 0.9962 at step 300, tending to 0.999
  // as the slower modes take over).
  const std::string cube = R"({"type": "box", "min": [0, 0, 0], "max": [1, 1, 1], "inward": true,
      "reflectance": [0.999, 0.999, 0.999], "emission": [1, 1, 1]})";
  const Patches p = fromText(cube, 768);
  MethodOptions o = options("direct");
  auto point = makeOperator(o, p);
  try {
    solveJacobi(*point, p, {.tolerance = 1e-6, .maxIterations = 2000});
    ADD_FAILURE() << "the point rule's solve did not report its divergence";
  } catch (const SolveError& e) {
    EXPECT_NE(std::string(e.what()).find("diverg"), std::string::npos) << e.what();
  }
  o.formFactor = {FormFactorRule::Polygon, std::numeric_limits<double>::infinity()};
  auto exact = makeOperator(o, p);
  const JacobiResult r = solveJacobi(*exact, p, {.iterations = 300});
  const auto& it = r.iterations;
  for (size_t k = 1; k < it.size(); ++k) EXPECT_LT(it[k].updateSize, it[k - 1].updateSize) << k;
  const double ratio = it.back().updateSize / it[it.size() - 2].updateSize;
  EXPECT_GT(ratio, 0.99);
  EXPECT_LT(ratio, 0.999 + 1e-9);
}

TEST(Extremes, OneAndTwoPatches) {
  // N = 1: nothing to see, F = 0 and R = E for every method. N = 2: a
  // triangle facing another across a unit gap: F as the closed form and
  // the point rule give it, the same for every method (exact shortcuts).
  const Patches one = makePatches((Eigen::Matrix<double, 1, 9>() << 0, 0, 0, 1, 0, 0, 0, 1, 0).finished(),
                                  RgbField::Constant(1, 3, 0.5), RgbField::Ones(1, 3), {0}, {"t"});
  Eigen::Matrix<double, 2, 9> v;
  v << 0, 0, 0, 1, 0, 0, 0, 1, 0,   // faces +z
      0, 0, 1, 0, 1, 1, 1, 0, 1;    // faces -z, one unit above
  const Patches two = makePatches(v, RgbField::Constant(2, 3, 0.5), RgbField::Ones(2, 3), {0, 0}, {"t"});
  for (const char* m : {"direct", "pre-fmm-s", "pre-fmm-r", "slfmm"}) {
    for (FormFactorRule rule : {FormFactorRule::Point, FormFactorRule::Polygon}) {
      MethodOptions o = options(m);
      o.formFactor.rule = rule;
      EXPECT_EQ(gather(o, one, one.emission).cwiseAbs().maxCoeff(), 0.0) << m;
      const RgbField y = gather(o, two, two.emission);
      ASSERT_TRUE(y.allFinite()) << m;
      EXPECT_GT(y(0, 0), 0.0) << m;
      MethodOptions d = options("direct");
      d.formFactor.rule = rule;
      EXPECT_NEAR(y(0, 0), gather(d, two, two.emission)(0, 0), 1e-15) << m;
    }
  }
}

TEST(Extremes, OnePlaneGivesExactlyZero) {
  // Every patch in one plane: n_i . d = 0 for every pair, so F = 0 exactly
  // for both rules and every method (no rounding: the plane is z = 0).
  const Patches p = fromText(R"({"type": "quad", "corners": [[0,0,0], [2,0,0], [2,1,0], [0,1,0]],
      "reflectance": [0.5, 0.5, 0.5], "emission": [1, 1, 1]})", 4000);
  for (const char* m : {"direct", "pre-fmm-s", "pre-fmm-r", "slfmm"}) {
    for (FormFactorRule rule : {FormFactorRule::Point, FormFactorRule::Polygon}) {
      MethodOptions o = options(m);
      o.formFactor.rule = rule;
      o.box.surfaces.sProxy = SProxyStrategy::Subset;
      EXPECT_EQ(gather(o, p, p.emission).cwiseAbs().maxCoeff(), 0.0) << m;
    }
  }
}

TEST(Extremes, CoincidentAndNearlyCoincidentCentres) {
  // Two triangles facing each other with the same centre (a patch and its
  // flipped copy, d = 0): the point rule defines the pair as 0
  // (kCoincidentSquaredDistance); the closed form gives 0 (the receiver is
  // on the source's plane). Nearly coincident (1e-9 apart in a unit scene):
  // the point rule is huge but finite in float and double (it is bounded by
  // A / (pi r^2)); the closed form is at most 1.
  for (double gap : {0.0, 1e-9}) {
    Eigen::Matrix<double, 3, 9> v;
    v << 0, 0, 0, 1, 0, 0, 0, 1, 0,
        0, 0, gap, 0, 1, gap, 1, 0, gap,
        5, 5, 5, 6, 5, 5, 5, 6, 5;  // a third patch: the scene's extent
    const Patches p = makePatches(v, RgbField::Constant(3, 3, 0.5), RgbField::Ones(3, 3),
                                  {0, 0, 0}, {"t"});
    for (Precision precision : {Precision::Float, Precision::Double}) {
      MethodOptions o = options("direct");
      o.precision = precision;
      const RgbField y = gather(o, p, p.emission);
      EXPECT_TRUE(y.allFinite()) << gap;
      if (gap == 0.0) {
        EXPECT_EQ(y(0, 0), 0.0);
      }
      o.formFactor.rule = FormFactorRule::Polygon;
      const RgbField exact = gather(o, p, p.emission);
      EXPECT_TRUE(exact.allFinite()) << gap;
      EXPECT_LE(exact(0, 0), 1.0 + 1e-6) << gap;
    }
  }
}

TEST(Extremes, ScaledScenesGiveTheSameResult) {
  // Scene B scaled by 1e-8 and 1e8: the kernels run in a normalised frame,
  // so every method in float gives the unscaled result (1e-6 relative:
  // float rounding of the normalised coordinates), point and polygon.
  const Patches& base = scene("b", 3000);
  for (double s : {1e-8, 1e8}) {
    Patches scaled = base;
    scaled.centre *= s;
    scaled.vertices *= s;
    scaled.area *= s * s;
    for (const char* m : {"direct", "pre-fmm-s", "pre-fmm-r", "slfmm"}) {
      for (FormFactorRule rule : {FormFactorRule::Point, FormFactorRule::Polygon}) {
        MethodOptions o = options(m);
        o.precision = Precision::Float;
        o.formFactor.rule = rule;
        const RgbField a = gather(o, base, base.emission);
        const RgbField b = gather(o, scaled, scaled.emission);
        EXPECT_LT((a - b).cwiseAbs().maxCoeff(), 1e-6 * a.cwiseAbs().maxCoeff()) << m << " " << s;
      }
    }
  }
}

TEST(Extremes, SliversOfAspectAMillion) {
  // A fan of slivers (aspect 1e6) facing a plate: finite factors, both
  // rules, and the closed form's row sums stay at most 1.
  const int n = 200;
  Eigen::Matrix<double, Eigen::Dynamic, 9> v(n + 2, 9);
  for (int k = 0; k < n; ++k) {
    const double x = k * 1e-2;
    v.row(k) << x, 0, 0, x + 1e-8, 1e-2, 0, x, 1e4 * 1e-2, 0;  // long and thin, facing +z
  }
  v.row(n) << 0, 0, 0.5, 0, 1, 0.5, 2, 0, 0.5;  // a plate above, facing down
  v.row(n + 1) << 2, 0, 0.5, 0, 1, 0.5, 2, 1, 0.5;
  const Patches p = makePatches(v, RgbField::Constant(n + 2, 3, 0.5), RgbField::Ones(n + 2, 3),
                                std::vector<int>(n + 2, 0), {"slivers"});
  Eigen::VectorXd pointSums;
  for (FormFactorRule rule : {FormFactorRule::Point, FormFactorRule::Polygon}) {
    MethodOptions o = options("direct");
    o.formFactor = {rule, std::numeric_limits<double>::infinity()};
    auto op = makeOperator(o, p);
    const Eigen::VectorXd s = rowSums(*op, p.size());
    EXPECT_TRUE(s.allFinite());
    if (rule == FormFactorRule::Point) {
      pointSums = s;
      continue;
    }
    EXPECT_LE(s.maxCoeff(), 1.0 + 1e-12);
    // Not zero: each sliver's centre (a third of the way up, y ~ 33) sees
    // the plate (at z = 0.5, y in [0, 1]) from about 33 away, where the
    // plate is small and the point rule is accurate to its size over the
    // distance squared (~1e-3): the exact factor must agree with it to 1%.
    for (int k = 0; k < n; ++k) {
      ASSERT_GT(pointSums(k), 0.0) << k;
      EXPECT_NEAR(s(k), pointSums(k), 1e-2 * pointSums(k)) << "sliver " << k;
    }
    // The plate sees the slivers pass right under it (0.5 away): the exact
    // factor of a sliver as a source is small (their area is 5e-7 each;
    // measured row sum 6.9e-7) but not 0 (the point rule, from the far-off
    // centres, is no reference there)
    EXPECT_GT(s(n), 0.0);
  }
}

}  // namespace
}  // namespace radfmm
