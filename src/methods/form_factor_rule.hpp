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
// `solve` defaults to polygon: at the default threshold its row sums stay
// within about 1.5e-3 of 1 in closed rooms (the far pairs' point-rule
// error; measured in tests/test_near_field.cpp and experiments/energy.sh),
// so Jacobi converges for rho up to about 0.998 where the point rule needs
// rho below 1/1.2 near concave edges; `threshold = inf` makes every pair
// exact (row sums 1, any rho < 1). The cost is in the README. The
// experiments that reproduce the seed say `point` in their files.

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

// The options from their CLI spellings: an InputError naming
// --form-factor or --polygon-threshold (which must be > 0; inf allowed).
FormFactorOptions parseFormFactorOptions(const std::string& rule, double threshold);

}  // namespace radfmm
