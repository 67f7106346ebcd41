#include "methods/form_factor_rule.hpp"

#include "core/error.hpp"

namespace radfmm {

// Measured (experiments/energy.sh's threshold sweep, the report's
// "exact near field" section; tests/test_near_field.cpp): in a closed cube
// at N = 768 the largest row sum is 1.20 with the point rule, 1.0136,
// 1.0052, 1.0011 and 1.00001 at thresholds 1, 2, 4 and 8, for 2, 20, 138
// and 632 stored pairs per receiver: 4 keeps the row-sum error below a
// third of the seed's 1/255 at a fifth of 8's pairs.
const double kDefaultPolygonThreshold = 4.0;

FormFactorRule parseFormFactorRule(const std::string& name) {
  if (name == "point") return FormFactorRule::Point;
  if (name == "polygon") return FormFactorRule::Polygon;
  throw InputError("--form-factor: '" + name + "' is not one of point, polygon");
}

FormFactorOptions parseFormFactorOptions(const std::string& rule, double threshold) {
  FormFactorOptions o;
  o.rule = parseFormFactorRule(rule);
  if (!(threshold > 0.0)) {
    throw InputError("--polygon-threshold must be > 0 source sizes (inf: every pair exact)");
  }
  o.threshold = threshold;
  return o;
}

const char* formFactorRuleName(FormFactorRule rule) {
  return rule == FormFactorRule::Point ? "point" : "polygon";
}

}  // namespace radfmm
