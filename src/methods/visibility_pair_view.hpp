#pragma once
// What the visibility correction's pair tests read of the patches
// (visibility_correction.cpp, which decides and wraps, and
// visibility_correction_matrix.cpp, which builds C), and whether a pair can
// exchange light under the run's rule. Included by those two files only.

#include <Eigen/Core>
#include <algorithm>
#include <limits>

#include "methods/form_factor_rule.hpp"
#include "scene/patches.hpp"

namespace radfmm {

struct PatchView {
  const Patches& p;
  Eigen::VectorXd sizes;  // longest edge (near_field_correction.hpp's triangleSizes)
  double size(Index j) const { return sizes(j); }
  void centre(Index i, double c[3]) const {
    for (int d = 0; d < 3; ++d) c[d] = p.centre(i, d);
  }
  void normal(Index i, double n[3]) const {
    for (int d = 0; d < 3; ++d) n[d] = p.normal(i, d);
  }
  void vertices(Index i, double v[9]) const {
    for (int m = 0; m < 9; ++m) v[m] = p.vertices(i, m);
  }
  // Largest height of j's vertices over i's tangent plane.
  double heightOver(Index i, Index j) const {
    double h = -std::numeric_limits<double>::infinity();
    for (int c = 0; c < 3; ++c) {
      double s = 0.0;
      for (int d = 0; d < 3; ++d) s += p.normal(i, d) * (p.vertices(j, 3 * c + d) - p.centre(i, d));
      h = std::max(h, s);
    }
    return h;
  }
  double centreHeightOver(Index i, Index j) const {
    double s = 0.0;
    for (int d = 0; d < 3; ++d) s += p.normal(i, d) * (p.centre(j, d) - p.centre(i, d));
    return s;
  }
};

// Whether F_ij of the rule can be positive: Eq. (2) needs both centres in
// front of each other; the exact factor needs c_i in front of T_j's plane
// and some vertex of T_j in front of c_i's.
inline bool mayExchange(const PatchView& v, FormFactorRule rule, Index i, Index j) {
  if (rule == FormFactorRule::Point) {
    return v.centreHeightOver(i, j) > 0.0 && v.centreHeightOver(j, i) > 0.0;
  }
  return v.centreHeightOver(j, i) > 0.0 && v.heightOver(i, j) > 0.0;
}

}  // namespace radfmm
