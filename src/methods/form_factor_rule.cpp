#include "methods/form_factor_rule.hpp"

#include "core/error.hpp"

namespace radfmm {

// Measured (README, "Exact near field"; tests/test_near_field.cpp): in a
// closed cube the largest row-sum error falls from 0.2 (point rule) to
// about 1e-2 at 2 sizes and 3e-3 at 4 sizes, and more slowly beyond, while
// the near pairs per receiver grow as threshold^2.
const double kDefaultPolygonThreshold = 4.0;

FormFactorRule parseFormFactorRule(const std::string& name) {
  if (name == "point") return FormFactorRule::Point;
  if (name == "polygon") return FormFactorRule::Polygon;
  throw InputError("--form-factor: '" + name + "' is not one of point, polygon");
}

const char* formFactorRuleName(FormFactorRule rule) {
  return rule == FormFactorRule::Point ? "point" : "polygon";
}

}  // namespace radfmm
