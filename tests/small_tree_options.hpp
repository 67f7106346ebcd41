#pragma once
// Options of the mlfmm visibility tests (test_visibility_mlfmm,
// test_visibility_blocks): the point rule, and small leaves with every
// facing, separated pair through the far field (the cost rule would sum
// most of them directly at these N), exact mixed pairs: what differs from
// direct is then the interpolation and visibility alone.

#include "methods/form_factor_rule.hpp"
#include "methods/mlfmm.hpp"

namespace radfmm::testing {

inline FormFactorOptions pointRule() {
  FormFactorOptions o;
  o.rule = FormFactorRule::Point;
  return o;
}

inline MlfmmOptions smallTree(int leafSize) {
  MlfmmOptions o;
  o.leafSize = leafSize;
  o.tensorCost = 1e-9;
  o.mixedTolerance = 0.0;
  return o;
}

}  // namespace radfmm::testing
