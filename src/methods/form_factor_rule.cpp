#include "methods/form_factor_rule.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "core/error.hpp"

namespace radfmm {

// Measured (experiments/energy.sh's threshold sweep; tests/test_near_field.cpp):
// in a closed cube at N = 768 the largest row sum is 1.20 with the point
// rule, 1.0136, 1.0052, 1.0011 and 1.00001 at thresholds 1, 2, 4 and 8.
const double kDefaultPolygonThreshold = 4.0;

// Measured by tests/test_triangle_quadrature.cpp (largest over 500 random
// non-sliver triangles per distance, both cosines >= 0.2): point rule
// C = 0.39-0.53 at d = 2-32 sizes; the 6-point rule C = 0.004-0.008.
const double kPointErrorConstant = 0.55;
const double kBandErrorConstant = 0.01;
// 2.1, not 2: a radius at which a regular grid has centre pairs (2 longest
// edges is a diagonal neighbour's distance) puts pairs on the boundary
// between C and the band, where rounding (world against kernel frame)
// decides the side; no two centroids of a regular quad grid are 2.1
// longest edges apart.
const double kMinExactRadius = 2.1;

// Chosen by measurement (tests/test_near_tol.cpp, experiments/closed_forms.sh,
// direct on scene B at N = 20,000, loaded runs): at 1e-2 every closed
// form is within 0.079% at 512 triangles per plate and the closed cube's
// furnace within 0.049% at N = 3,072, for a direct apply 1.41x the point
// rule's on a quiet machine with methods/near_band's per-receiver block
// lists and the band growing as below (38.1 million band pairs; 2.0x with
// the first traversal and 8.9 million; issue 15's target is 1.5x). With that
// first traversal 3e-3 gave 0.082% / 0.0035% for 2.9x, 1e-3 0.082% /
// 0.0025% for 6.3x (120 million band pairs).
const double kDefaultNearTol = 1e-2;

// Measured (closed cube furnace, direct, largest error over patches at
// N = 3,072 / 6,912 / 12,288 / 27,648): with the band's radius fixed in
// sizes 4.9e-4 / 6.7e-4 / 4.8e-4 / 3.7e-4: the largest error sits on the
// ring of receivers whose distance to the adjacent wall is the band's
// radius (0.2 of the side at 27,648), where the point rule meets a large
// share of the row at its modelled error near-tol; that configuration is
// the same in units of sizes at every N, so the error stalls. Growing the
// radius as size^(-1/3) below kBandGrowthLength: 4.9e-4 / 6.1e-4 / 3.9e-4 /
// 2.2e-4 (size^(-1/2): 4.9e-4 / 5.0e-4 / 3.6e-4 / 1.9e-4 for 3.2x the band
// pairs of scene B at N = 20,000 instead of 2.2x). The rise from 3,072 to
// 6,912 is the band ceasing to span a face's centre to its neighbours
// (0.5 of the side); beyond, the error falls with N. With the moment rule
// in the band's outer part (methods/near_band), size^(-2/3): 4.85e-4 /
// 3.68e-4 / 3.10e-4 / 1.64e-4, falling at every step (5.7e-5 at 768), for
// a direct apply on scene B at N = 20,000 of 1.34-1.47x the point rule's
// (loaded runs, bench directApplyRatioB; 1.27-1.31x with size^(-1/3));
// L = 0.22 fell faster (3.7e-4 at 3,072, 1.4e-4 at 27,648) for 1.69x, over
// issue 15's 1.5x. 0.18 frame units is a source's size in a closed cube of
// 3,072 triangles, so smaller scenes keep the fixed radius.
const double kBandGrowthLength = 0.18;
const double kBandGrowthExponent = 2.0 / 3.0;

NearRadii nearRadii(const FormFactorOptions& o) {
  if (o.threshold > 0.0) return {o.threshold, o.threshold};
  const double band = std::sqrt(kPointErrorConstant / o.nearTol);
  const double exact = std::max(kMinExactRadius, std::pow(kBandErrorConstant / o.nearTol, 0.2));
  if (exact >= band) return NearRadii{band, band};
  NearRadii r{exact, band};
  r.growthLength = kBandGrowthLength;
  r.growthExponent = kBandGrowthExponent;
  return r;
}

bool hasBandEdge(const FormFactorOptions& o) {
  if (o.rule != FormFactorRule::Polygon || o.threshold > 0.0 || momentBase(o)) return false;
  const NearRadii radii = nearRadii(o);
  return radii.band > radii.exact;
}

double NearRadii::bandAt(double size) const {
  if (!(growthExponent > 0.0) || !(size < growthLength)) return band;
  return band * std::pow(growthLength / size, growthExponent);
}

FormFactorRule parseFormFactorRule(const std::string& name) {
  if (name == "point") return FormFactorRule::Point;
  if (name == "polygon") return FormFactorRule::Polygon;
  throw InputError("--form-factor: '" + name + "' is not one of point, polygon");
}

FarRule parseFarRule(const std::string& name) {
  if (name == "point") return FarRule::Point;
  if (name == "moment") return FarRule::Moment;
  throw InputError("--far-rule: '" + name + "' is not one of point, moment");
}

const char* farRuleName(FarRule rule) { return rule == FarRule::Point ? "point" : "moment"; }

void checkFarRule(const FormFactorOptions& o) {
  if (o.farRule != FarRule::Moment) return;
  if (o.rule != FormFactorRule::Polygon) throw InputError("--far-rule moment applies to --form-factor polygon");
  if (o.threshold > 0.0) throw InputError("--far-rule moment applies to the --near-tol rule, not --polygon-threshold");
  const NearRadii radii = nearRadii(o);
  if (!(radii.band > radii.exact)) {
    throw InputError(fmt::format("--far-rule moment: --near-tol {} leaves no quadrature band (every "
                                 "pair beyond the exact radius takes Eq. (2))",
                                 o.nearTol));
  }
}

FormFactorOptions parseFormFactorOptions(const std::string& rule, double threshold,
                                         double nearTol, const std::string& farRule) {
  FormFactorOptions o;
  o.rule = parseFormFactorRule(rule);
  if (!std::isnan(threshold) && threshold != 0.0) {
    if (!(threshold > 0.0)) {
      throw InputError("--polygon-threshold must be > 0 source sizes (inf: every pair exact)");
    }
    o.threshold = threshold;
  }
  if (!(nearTol > 0.0 && nearTol < 1.0)) {
    throw InputError(fmt::format("--near-tol must be in (0, 1), got {}", nearTol));
  }
  o.nearTol = nearTol;
  o.farRule = parseFarRule(farRule);
  checkFarRule(o);
  return o;
}

const char* formFactorRuleName(FormFactorRule rule) {
  return rule == FormFactorRule::Point ? "point" : "polygon";
}

}  // namespace radfmm
