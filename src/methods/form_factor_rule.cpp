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
// direct on scene B at N = 20,000, one loaded run): at 1e-2 every closed
// form is within 0.079% at 512 triangles per plate and the closed cube's
// furnace within 0.049% at N = 3,072, for a direct apply 1.9x the point
// rule's with the 6-point rule over the band (8.3 million band pairs) and
// 1.6-1.7x with the 4-point outer rule of methods/near_band beyond the
// exact radius (issue 15's target is 1.5x); 3e-3 gives 0.082% / 0.0035% for 2.9x,
// 1e-3 0.082% / 0.0025% for 6.3x (120 million band pairs).
const double kDefaultNearTol = 1e-2;

NearRadii nearRadii(const FormFactorOptions& o) {
  if (o.threshold > 0.0) return {o.threshold, o.threshold};
  const double band = std::sqrt(kPointErrorConstant / o.nearTol);
  const double exact = std::max(kMinExactRadius, std::pow(kBandErrorConstant / o.nearTol, 0.2));
  return exact >= band ? NearRadii{band, band} : NearRadii{exact, band};
}

FormFactorRule parseFormFactorRule(const std::string& name) {
  if (name == "point") return FormFactorRule::Point;
  if (name == "polygon") return FormFactorRule::Polygon;
  throw InputError("--form-factor: '" + name + "' is not one of point, polygon");
}

FormFactorOptions parseFormFactorOptions(const std::string& rule, double threshold,
                                         double nearTol) {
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
  return o;
}

const char* formFactorRuleName(FormFactorRule rule) {
  return rule == FormFactorRule::Point ? "point" : "polygon";
}

}  // namespace radfmm
