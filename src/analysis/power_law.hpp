#pragma once
// Timing exponents: t = c N^b fitted by least squares on log t against
// log N, with a 95% confidence interval for b from Student's t.

#include <vector>

namespace radfmm {

struct PowerLawFit {
  double exponent = 0.0;   // b
  double halfWidth95 = 0.0;  // b +- this is the 95% interval (inf with 2 points)
  double prefactor = 0.0;  // c
  int points = 0;
};

// x: N, y: t, both > 0, at least 2 points.
PowerLawFit fitPowerLaw(const std::vector<double>& x, const std::vector<double>& y);

// Two-sided 97.5% quantile of Student's t with `dof` degrees of freedom.
double studentT975(int dof);

}  // namespace radfmm
