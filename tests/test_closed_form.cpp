// The direct method against closed-form truth (reference-data.md): the
// parallel-plates and coaxial-disks form factors, measured with the solver
// as reference-data.md describes, and the furnace inside a sphere. The point
// rule (2) converges to these as the mesh is refined; each test shows the
// error shrinking with N and under a stated bound at the finest N.

#include <gtest/gtest.h>

#include <fmt/format.h>

#include "methods/direct.hpp"
#include "scene/generate.hpp"
#include "scene/scene_file.hpp"
#include "solver/jacobi.hpp"

namespace radfmm {
namespace {

GeneratedScene sceneFrom(const std::string& shapes, Index n) {
  const std::string text =
      R"({"format": "radfmm-scene", "version": 1, "shapes": [)" + shapes + "]}";
  return generateScene(parseScene(text, "test", "."), n);
}

// Form factor from shape 0 (receiver: rho 0.5, E 0) to shape 1 (emitter:
// E 1, rho 0): after one Jacobi step, R_i / rho_i = sum_j F_ij over the
// emitter's patches; the area-weighted mean over the receiver is the form
// factor of the receiver to the emitter.
double measuredFormFactor(const GeneratedScene& scene) {
  const Patches& p = scene.patches;
  auto op = makeDirectOperator(p, Precision::Double);
  const JacobiResult r = solveJacobi(*op, p, {.iterations = 1});
  double weighted = 0.0, area = 0.0;
  for (Index i = 0; i < p.size(); ++i) {
    if (p.shape[static_cast<size_t>(i)] != 0) continue;
    weighted += p.area(i) * r.radiosity(i, 0) / p.rho(i, 0);
    area += p.area(i);
  }
  return weighted / area;
}

struct ConvergenceCase {
  const char* name;
  std::string shapes;
  double exact;
  double finestBound;  // relative error allowed at the finest N
};

// Receiver plate a x b at z = 0 facing up, emitter at z = c facing down.
std::string plates(double a, double b, double c) {
  return fmt::format(
      R"({{"type": "quad", "reflectance": [0.5, 0.5, 0.5],
           "corners": [[0,0,0], [{a},0,0], [{a},{b},0], [0,{b},0]]}},
         {{"type": "quad", "reflectance": [0, 0, 0], "emission": [1, 1, 1],
           "corners": [[0,0,{c}], [0,{b},{c}], [{a},{b},{c}], [{a},0,{c}]]}})",
      fmt::arg("a", a), fmt::arg("b", b), fmt::arg("c", c));
}

// Receiver disk r1 at z = 0 facing up, emitter disk r2 at z = h facing down.
std::string disks(double r1, double r2, double h) {
  return fmt::format(
      R"({{"type": "disk", "reflectance": [0.5, 0.5, 0.5],
           "center": [0,0,0], "normal": [0,0,1], "radius": {r1}}},
         {{"type": "disk", "reflectance": [0, 0, 0], "emission": [1, 1, 1],
           "center": [0,0,{h}], "normal": [0,0,-1], "radius": {r2}}})",
      fmt::arg("r1", r1), fmt::arg("r2", r2), fmt::arg("h", h));
}

// What gtest prints for a case: its name and value, not a hex dump.
void PrintTo(const ConvergenceCase& c, std::ostream* os) {
  *os << c.name << " (F = " << c.exact << ")";
}

class ClosedForm : public ::testing::TestWithParam<ConvergenceCase> {};

TEST_P(ClosedForm, PointRuleConvergesToTheCatalogueValue) {
  const ConvergenceCase& c = GetParam();
  // The midpoint rule's error falls as h^2 ~ 1/N, so a 16x refinement should
  // cut it about 16x; asserted: at least 4x. (Not step by step: for disks the
  // polygon's area deficit and the point rule's excess have opposite signs,
  // and the error of disks 1-1-1 crosses zero between N = 2,000 and 8,000.)
  std::vector<double> errors;
  for (Index n : {500, 2000, 8000}) {
    const double f = measuredFormFactor(sceneFrom(c.shapes, n));
    errors.push_back(std::abs(f - c.exact) / c.exact);
    RecordProperty(fmt::format("rel_error_N{}", n), fmt::format("{:.3e}", errors.back()));
  }
  EXPECT_LT(errors.back(), 0.25 * errors.front()) << c.name;
  EXPECT_LT(errors.back(), c.finestBound) << c.name;
}

// Bounds: the relative error measured at N = 8,000 (double, this build),
// times 1.5 for other compilers' rounding. Measured at N = 500 / 2,000 /
// 8,000: plates 1x1 c1 1.7e-3 / 4.2e-4 / 9.9e-5; 2x2 c1 3.0e-3 / 7.4e-4 /
// 1.8e-4; 1x1.5 c0.5 3.4e-3 / 8.7e-4 / 2.1e-4; 1x1 c2 6.9e-4 / 1.7e-4 /
// 3.5e-5; disks 1-1-1 1.2e-4 / 1.1e-4 / 2.6e-5; 0.1-0.2-0.5 1.4e-3 / 3.4e-4 /
// 7.7e-5; 1-2-1 1.5e-3 / 3.3e-4 / 8.0e-5. The catalogue values carry six
// digits (up to 2.5e-6 relative), far below these.
INSTANTIATE_TEST_SUITE_P(
    Catalogue, ClosedForm,
    ::testing::Values(ConvergenceCase{"plates_1x1_c1", plates(1, 1, 1), 0.199825, 1.5e-4},
                      ConvergenceCase{"plates_2x2_c1", plates(2, 2, 1), 0.415253, 2.7e-4},
                      ConvergenceCase{"plates_1x1.5_c0.5", plates(1, 1.5, 0.5), 0.475576, 3.2e-4},
                      ConvergenceCase{"plates_1x1_c2", plates(1, 1, 2), 0.068590, 5.4e-5},
                      ConvergenceCase{"disks_1_1_1", disks(1, 1, 1), 0.381966, 4e-5},
                      ConvergenceCase{"disks_0.1_0.2_0.5", disks(0.1, 0.2, 0.5), 0.133931, 1.2e-4},
                      ConvergenceCase{"disks_1_2_1", disks(1, 2, 1), 0.763932, 1.2e-4}),
    [](const auto& info) {
      std::string s = info.param.name;
      for (char& ch : s) if (ch == '.') ch = 'p';
      return s;
    });

TEST(Furnace, InsideASphereGivesTheGeometricSeries) {
  // Uniform E = 1 and rho = 0.5 inside a closed sphere: every row of F sums
  // to 1 in the limit, so after k steps R = 1 + rho + ... + rho^k.
  const int k = 4;
  double series = 0.0;
  for (int m = 0; m <= k; ++m) series += std::pow(0.5, m);
  const std::string sphere =
      R"({"type": "sphere", "center": [0,0,0], "radius": 1, "inward": true,
          "reflectance": [0.5, 0.5, 0.5], "emission": [1, 1, 1]})";
  double previous = INFINITY;
  for (Index n : {500, 2000, 8000}) {
    const GeneratedScene scene = sceneFrom(sphere, n);
    auto op = makeDirectOperator(scene.patches, Precision::Double);
    const JacobiResult r = solveJacobi(*op, scene.patches, {.iterations = k});
    const double error = (r.radiosity.array() - series).abs().maxCoeff() / series;
    // Each 4x refinement cuts the error about 4x (measured 4.8e-3, 1.2e-3,
    // 3.0e-4 at N = 500, 2,000, 8,000); asserted: at least 2x.
    EXPECT_LT(error, 0.5 * previous) << "N=" << n;
    previous = error;
  }
  // Measured 3.0e-4 at N = 8,000; 1.5x margin.
  EXPECT_LT(previous, 4.5e-4);
}

}  // namespace
}  // namespace radfmm
