// The tolerance rule of the near field (issue 15) against closed forms
// nobody in the project wrote (reference-data.md; Howell's catalogue): at
// the default --near-tol the direct method's form factors are within 0.1%
// at <= 512 triangles per plate and do not grow with N, where issue 4's
// fixed threshold grew to -0.29% (a small patch close over a large plate);
// and the closed-cube furnace error falls with N.

#include <gtest/gtest.h>

#include <fmt/format.h>

#include <cmath>
#include <iostream>
#include <limits>

#include "methods/direct.hpp"
#include "methods/make_operator.hpp"
#include "scene/generate.hpp"
#include "scene/scene_file.hpp"
#include "scene_fields.hpp"
#include "solver/jacobi.hpp"

namespace radfmm {
namespace {

// Receiver (shape 0: rho 0.5, E 0) and emitter (shape 1: rho 0, E 1) in
// one scene of about perPlate * (1 + emitter area / receiver area)
// triangles, which the generator shares by area: about perPlate on the
// receiver (experiments/closed_forms.sh builds the same scenes).
Patches receiverAndEmitter(const std::string& receiver, const std::string& emitter,
                           double areaRatio, Index perPlate) {
  std::string e = emitter;
  e.replace(e.find(R"("reflectance": [0.5, 0.5, 0.5])"), 30,
            R"("reflectance": [0, 0, 0], "emission": [1, 1, 1])");
  const std::string text = R"({"format": "radfmm-scene", "version": 1, "shapes": [)" + receiver +
                           ", " + e + "]}";
  const auto n = static_cast<Index>(std::lround(static_cast<double>(perPlate) * (1 + areaRatio)));
  return generateScene(parseScene(text, "test", "."), n).patches;
}

// reference-data.md's measurement: after one Jacobi step R_i / rho_i is
// sum_j F_ij over the emitter; its area-weighted mean over the receiver is
// the receiver's form factor to the emitter.
double measured(const Patches& p, const FormFactorOptions& ff) {
  MethodOptions o;
  o.precision = Precision::Double;
  o.formFactor = ff;
  auto op = makeOperator(o, p);
  const JacobiResult r = solveJacobi(*op, p, {.iterations = 1});
  double weighted = 0.0, area = 0.0;
  for (Index i = 0; i < p.size(); ++i) {
    if (p.shape[static_cast<size_t>(i)] != 0) continue;
    weighted += p.area(i) * r.radiosity(i, 0) / 0.5;
    area += p.area(i);
  }
  return weighted / area;
}

std::string quad(double x0, double y0, double z0, double ux, double uy, double uz, double vx,
                 double vy, double vz) {
  // Corners p, p + u, p + u + v, p + v: front normal u x v
  return fmt::format(R"({{"type": "quad", "reflectance": [0.5, 0.5, 0.5],
      "corners": [[{},{},{}], [{},{},{}], [{},{},{}], [{},{},{}]]}})",
                     x0, y0, z0, x0 + ux, y0 + uy, z0 + uz, x0 + ux + vx, y0 + uy + vy,
                     z0 + uz + vz, x0 + vx, y0 + vy, z0 + vz);
}

std::string disk(double r, double z, double nz) {
  return fmt::format(R"({{"type": "disk", "reflectance": [0.5, 0.5, 0.5],
      "center": [0,0,{}], "normal": [0,0,{}], "radius": {}}})",
                     z, nz, r);
}

// Howell C-14: perpendicular rectangles with a common edge of length l,
// receiver width w, emitter height h (W = w / l, H = h / l).
double perpendicular(double l, double w, double h) {
  const double W = w / l, H = h / l, s = std::sqrt(H * H + W * W);
  const double a = (1 + W * W) * (1 + H * H) / (1 + W * W + H * H);
  const double b = W * W * (1 + W * W + H * H) / ((1 + W * W) * (W * W + H * H));
  const double c = H * H * (1 + H * H + W * W) / ((1 + H * H) * (H * H + W * W));
  return (W * std::atan(1 / W) + H * std::atan(1 / H) - s * std::atan(1 / s) +
          0.25 * (std::log(a) + W * W * std::log(b) + H * H * std::log(c))) /
         (std::numbers::pi * W);
}

// Howell C-11 (reference-data.md): directly opposed rectangles a x b at c.
double parallel(double a, double b, double c) {
  const double X = a / c, Y = b / c;
  return 2 / (std::numbers::pi * X * Y) *
         (std::log(std::sqrt((1 + X * X) * (1 + Y * Y) / (1 + X * X + Y * Y))) +
          X * std::sqrt(1 + Y * Y) * std::atan(X / std::sqrt(1 + Y * Y)) +
          Y * std::sqrt(1 + X * X) * std::atan(Y / std::sqrt(1 + X * X)) - X * std::atan(X) -
          Y * std::atan(Y));
}

// reference-data.md: coaxial disks r1 (from) and r2 (to) at distance h.
double disks(double r1, double r2, double h) {
  const double R1 = r1 / h, R2 = r2 / h, X = 1 + (1 + R2 * R2) / (R1 * R1);
  return (X - std::sqrt(X * X - 4 * (R2 / R1) * (R2 / R1))) / 2;
}

TEST(NearTol, ClosedFormulasMatchTheCatalogue) {
  // The formulas as coded against catalogue values (six digits: 5e-6 relative).
  EXPECT_NEAR(parallel(1, 1, 1), 0.199825, 1e-6);
  EXPECT_NEAR(parallel(1, 1.5, 0.5), 0.475576, 1e-6);
  EXPECT_NEAR(disks(1, 1, 1), 0.381966, 1e-6);
  EXPECT_NEAR(disks(0.1, 0.2, 0.5), 0.133931, 1e-6);
  EXPECT_NEAR(perpendicular(1, 1, 1), 0.200044, 1e-6);  // Howell C-14, W = H = 1
}

struct Config {
  const char* name;
  std::string receiver, emitter;
  double areaRatio;  // emitter area / receiver area
  double exact;
};

std::vector<Config> configs() {
  return {
      {"perpendicular_1x1", quad(0, 0, 0, 1, 0, 0, 0, 1, 0), quad(0, 0, 0, 0, 1, 0, 0, 0, 1),
       1, perpendicular(1, 1, 1)},
      {"parallel_1x1_c1", quad(0, 0, 0, 1, 0, 0, 0, 1, 0), quad(0, 0, 1, 0, 1, 0, 1, 0, 0),
       1, parallel(1, 1, 1)},
      {"parallel_1x1.5_c0.5", quad(0, 0, 0, 1, 0, 0, 0, 1.5, 0),
       quad(0, 0, 0.5, 0, 1.5, 0, 1, 0, 0), 1, parallel(1, 1.5, 0.5)},
      {"disks_1_1_1", disk(1, 0, 1), disk(1, 1, -1), 1, disks(1, 1, 1)},
      // A small patch close over a large plate: the distances are a few
      // emitter sizes at every N
      {"disk_0.5_under_1_at_0.25", disk(0.5, 0, 1), disk(1, 0.25, -1), 4, disks(0.5, 1, 0.25)},
  };
}

TEST(NearTol, DefaultMeetsTheClosedFormsAndFallsWithN) {
  const FormFactorOptions point{FormFactorRule::Point, 0.0};
  const FormFactorOptions threshold4{FormFactorRule::Polygon, 4.0};
  const FormFactorOptions standard{};
  FormFactorOptions moment;  // --far-rule moment: no band edge
  moment.farRule = FarRule::Moment;
  for (const Config& c : configs()) {
    std::vector<double> errors, momentErrors;
    for (Index perPlate : {128, 512, 2048}) {
      const Patches p = receiverAndEmitter(c.receiver, c.emitter, c.areaRatio, perPlate);
      const double d = measured(p, standard) / c.exact - 1;
      const double t = measured(p, threshold4) / c.exact - 1;
      const double q = measured(p, point) / c.exact - 1;
      const double m = measured(p, moment) / c.exact - 1;
      std::cout << fmt::format("{} per plate {}: default {:+.4f}% threshold4 {:+.4f}% point {:+.4f}% "
                               "far-rule moment {:+.4f}%\n",
                               c.name, perPlate, 100 * d, 100 * t, 100 * q, 100 * m);
      errors.push_back(std::abs(d));
      momentErrors.push_back(std::abs(m));
    }
    // The moment far rule meets the same goal (measured in the output above;
    // the README's form-factor section has the table)
    EXPECT_LT(momentErrors[1], 1e-3) << c.name << " far-rule moment";
    EXPECT_LT(momentErrors[2], 1e-3) << c.name << " far-rule moment";
    // The goal: 0.1% by 512 triangles per plate, and at 2,048. Measured at
    // the default 1e-2, 128 / 512 / 2,048 per plate: perpendicular -0.039 /
    // +0.003 / +0.008%; parallel 1x1 +0.154 / +0.079 / +0.020%; 1x1.5
    // +0.395 / +0.060 / +0.042%; disks +0.126 / -0.020 / +0.002%; small
    // disk +0.020 / -0.037 / -0.013% (+0.016 at 128 with the 6-point rule
    // over the whole band) (threshold 4 at 512: +0.027, +0.079,
    // +0.164, +0.025, -0.079%).
    EXPECT_LT(errors[1], 1e-3) << c.name;
    EXPECT_LT(errors[2], 1e-3) << c.name;
    // Falling with N from 128 to 2,048 per plate (by 1.2x to 50x). Not step
    // by step: at a fixed tolerance the band's error (up to near-tol per
    // pair, either sign) is comparable to the receiver's discretisation
    // error at 512, and the sum crosses zero (perpendicular, small disk).
    EXPECT_LT(errors[2], errors[0]) << c.name;
  }
}

TEST(NearTol, BandMatchesTheScalarReference) {
  // The vectorised band (methods/near_band: Morton blocks, skipped by
  // reach, by the receiver's tangent plane and by coplanarity) against the
  // scalar double loop over every pair (directGatherRows), at sampled
  // receivers of a closed cube (planar blocks) inside which sits a sphere
  // (curved blocks, facing out): the same sum to 1e-12 of the row (double;
  // the block skips drop only pairs where both rules give 0 in a cube, and
  // a sphere's blocks are not planar).
  const Patches p = testing::cubeWithSphere(4000);
  RgbField x(p.size(), 3);
  for (Index i = 0; i < p.size(); ++i) x.row(i) << 1.0 + 0.3 * std::sin(i), 0.5, 1.0;
  // Every sub-band: at the default the 6-point rule covers [0, 2.1) under
  // C, the 4-point rule [2.1, 2.41) and the moment rule [2.41, 7.4 and
  // more for small sources); at 1e-3 the 6-point rule also runs in the
  // band proper, [2.1, 2.66), the 4-point rule in [2.66, 5.19) and the
  // moment rule in [5.19, 23.5 and more).
  std::vector<Index> rows;
  for (Index i = 0; i < p.size(); i += 37) rows.push_back(i);
  for (double eps : {kDefaultNearTol, 1e-3}) {
    MethodOptions o;
    o.precision = Precision::Double;
    o.formFactor.nearTol = eps;
    RgbField y;
    makeOperator(o, p)->apply(x, y);
    const RgbField reference = directGatherRows(p, rows, x, o.formFactor);
    for (size_t k = 0; k < rows.size(); ++k) {
      const double scale = reference.row(static_cast<Index>(k)).cwiseAbs().maxCoeff();
      EXPECT_LT((y.row(rows[k]) - reference.row(static_cast<Index>(k))).cwiseAbs().maxCoeff(),
                1e-12 * scale + 1e-15)
          << "near-tol " << eps << " row " << rows[k];
    }
  }
}

// A closed cube of side 1 seen from inside, E = 1 and rho = 0.5.
Patches cube(Index n) {
  return generateScene(parseScene(R"({"format": "radfmm-scene", "version": 1, "shapes": [
      {"type": "box", "min": [0, 0, 0], "max": [1, 1, 1], "inward": true,
       "reflectance": [0.5, 0.5, 0.5], "emission": [1, 1, 1]}]})",
                                  "cube", "."),
                       n)
      .patches;
}

// The furnace's largest error over patches, as a fraction of the
// reflected term, after 6 Jacobi steps (R = 1 + rho + ... + rho^6 exactly
// when the row sums are 1).
double furnaceError(const Patches& p, const FormFactorOptions& ff) {
  MethodOptions o;
  o.precision = Precision::Double;
  o.formFactor = ff;
  auto op = makeOperator(o, p);
  const RgbField r = solveJacobi(*op, p, {.iterations = 6}).radiosity;
  double expected = 0.0;
  for (int m = 0; m <= 6; ++m) expected += std::pow(0.5, m);
  return (r.array() - expected).abs().maxCoeff() / (expected - 1.0);
}

TEST(NearTol, CubeFurnace) {
  // Default: measured 7.0e-5 at N = 768 and 4.9e-4 at 3,072 (threshold 4:
  // 1.7e-3 and 1.8e-3; point: 0.3); the goal is 5e-4 at 3,072, asserted
  // with 10% margin for other compilers' rounding. At 768 the band spans
  // the whole cube, at 3,072 no longer (see CubeFurnaceFallsWithN for
  // larger N). It falls when the tolerance is tightened: at 1e-3, 3.1e-7 /
  // 2.5e-5.
  const FormFactorOptions standard{};
  const FormFactorOptions threshold4{FormFactorRule::Polygon, 4.0};
  const Patches small = cube(768), large = cube(3072);
  const double e768 = furnaceError(small, standard), e3072 = furnaceError(large, standard);
  RecordProperty("default_768", std::to_string(e768));
  RecordProperty("default_3072", std::to_string(e3072));
  EXPECT_LT(e3072, 5.5e-4);
  EXPECT_LT(e3072, 0.5 * furnaceError(large, threshold4));
  // A tighter tolerance, tighter furnace, at each N (the rule is error-controlled)
  FormFactorOptions tight;
  tight.nearTol = 1e-3;
  EXPECT_LT(furnaceError(large, tight), 0.2 * e3072);
  EXPECT_LT(furnaceError(small, tight), 0.2 * e768);
}

TEST(NearTol, CubeFurnaceFallsWithN) {
  // Issue 15, part 4: at the default the largest furnace error falls step
  // by step from N = 3,072 on. Measured with the band growing as
  // size^(-2/3) (kBandGrowthExponent) and the moment rule in its outer part:
  // 4.85e-4 / 3.68e-4 / 3.10e-4 / 1.64e-4 at N = 3,072 / 6,912 / 12,288 /
  // 27,648, steps of 0.76, 0.84 and 0.53 (5.7e-5 at 768, where the band
  // spans the whole cube). With size^(-1/3): 4.88e-4 / 6.08e-4 / 3.89e-4 /
  // 2.23e-4, a rise of 1.25 where the band ceases to span a face's centre
  // to its neighbours (half a side, past 3,072) and the ring of receivers a
  // band's radius from the adjacent wall takes the point rule's error at
  // the band's edge. Asserted: every step below 0.92 (margins of 0.08 over
  // the largest measured step, 0.84, for other compilers' rounding; the
  // size^(-1/3) band fails the first step by 0.33, which the band's radius
  // decides, not rounding), and 2e-4 at 27,648 (22% over the measured).
  const FormFactorOptions standard{};
  FormFactorOptions moment;
  moment.farRule = FarRule::Moment;
  std::vector<double> errors, momentErrors;
  for (Index n : {3072, 6912, 12288, 27648}) {
    const Patches p = cube(n);
    errors.push_back(furnaceError(p, standard));
    momentErrors.push_back(furnaceError(p, moment));
    RecordProperty(fmt::format("default_{}", n), std::to_string(errors.back()));
    std::cout << fmt::format("cube furnace N {}: largest error {:.3e}, far-rule moment {:.3e}\n", n,
                             errors.back(), momentErrors.back());
  }
  for (size_t k = 1; k < errors.size(); ++k) EXPECT_LT(errors[k], 0.92 * errors[k - 1]) << "step " << k;
  EXPECT_LT(errors[3], 2e-4);
  // --far-rule moment (no band edge): measured 5.10e-5 / 5.05e-5 / 5.02e-5
  // / 4.98e-5, 0.11 to 0.30 of the default's: the edge's ring of receivers
  // is gone, and what is left barely moves with N (the 4-point and moment
  // rules' own errors at the fixed tolerance). Asserted: below half the
  // default's at every N and below 6e-5 (18% over the largest measured).
  for (size_t k = 0; k < momentErrors.size(); ++k) {
    EXPECT_LT(momentErrors[k], 0.5 * errors[k]) << "N index " << k;
    EXPECT_LT(momentErrors[k], 6e-5) << "N index " << k;
  }
}

}  // namespace
}  // namespace radfmm
