#pragma once
// Options of the mlfmm visibility tests (test_visibility_mlfmm,
// test_visibility_blocks): the point rule, and small leaves with every
// facing, separated pair through the far field (the cost rule would sum
// most of them directly at these N), theta 0.5, exact mixed pairs: what differs from
// direct is then the interpolation and visibility alone.

#include "methods/form_factor_rule.hpp"
#include "methods/mlfmm.hpp"

namespace radfmm::testing {

// The separation the mlfmm tests' bounds were measured at (the default
// until it became kDefaultTheta = 0.6): they pin it so that each bound
// keeps its measurement
constexpr double kMeasuredTheta = 0.5;

inline FormFactorOptions pointRule() {
  FormFactorOptions o;
  o.rule = FormFactorRule::Point;
  return o;
}

inline MlfmmOptions smallTree(int leafSize) {
  MlfmmOptions o;
  o.leafSize = leafSize;
  o.theta = kMeasuredTheta;
  o.tensorCost = 1e-9;
  o.mixedTolerance = 0.0;
  return o;
}

}  // namespace radfmm::testing
