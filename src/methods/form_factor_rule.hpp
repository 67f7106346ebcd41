#pragma once
// Which form factor a run uses (issue 4; method.md, section 1):
//
//   point    Eq. (2), centre to centre, for every pair: the seed's rule, kept
//            to reproduce it. It overestimates close facing pairs across
//            concave edges (row sums up to 1.2-1.35 in a closed cube).
//   polygon  the exact point-to-triangle factor (kernel/polygon_form_factor)
//            for pairs closer than `threshold` source sizes, Eq. (2) beyond,
//            where it converges to the exact factor as (size / distance)^2.
//
// `solve` defaults to polygon: its row sums do not exceed 1 (up to the far
// pairs' point-rule error), so Jacobi converges for every rho < 1, at the
// cost measured in the README. The experiments that reproduce the seed say
// `point` in their files.

#include <string>

namespace radfmm {

enum class FormFactorRule { Point, Polygon };

FormFactorRule parseFormFactorRule(const std::string& name);  // "point" | "polygon"
const char* formFactorRuleName(FormFactorRule rule);

// The default threshold, in units of the source triangle's size (its
// longest edge), chosen by measurement (tests/test_near_field.cpp and
// the README): see kDefaultPolygonThreshold's comment in the .cpp.
extern const double kDefaultPolygonThreshold;

struct FormFactorOptions {
  FormFactorRule rule = FormFactorRule::Polygon;
  // Pairs with |c_i - c_j| < threshold * size_j use the closed form;
  // infinity makes every pair exact (O(N^2) memory: for small tests).
  double threshold = kDefaultPolygonThreshold;
};

}  // namespace radfmm
