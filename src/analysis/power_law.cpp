#include "analysis/power_law.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace radfmm {

double studentT975(int dof) {
  // Tabulated (any statistics table) to 30; beyond, the Cornish-Fisher
  // expansion about the normal's z (within 1e-4 of the table's 2.042 at
  // 30, where the normal's 1.96 would be 4% short).
  static constexpr std::array<double, 30> table = {
      12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228,
      2.201,  2.179, 2.160, 2.145, 2.131, 2.120, 2.110, 2.101, 2.093, 2.086,
      2.080,  2.074, 2.069, 2.064, 2.060, 2.056, 2.052, 2.048, 2.045, 2.042};
  if (dof < 1) return INFINITY;
  if (dof <= 30) return table[static_cast<size_t>(dof - 1)];
  const double z = 1.959964, v = dof, z3 = z * z * z;
  return z + (z3 + z) / (4.0 * v) + (5.0 * z3 * z * z + 16.0 * z3 + 3.0 * z) / (96.0 * v * v);
}

double logMedianError(double q1, double q3, int n) {
  if (n < 2 || !(q1 > 0.0) || !(q3 >= q1)) return std::numeric_limits<double>::quiet_NaN();
  const double sigma = (std::log(q3) - std::log(q1)) / 1.349;
  return std::max(kMinLogError, 1.253 * sigma / std::sqrt(static_cast<double>(n)));
}

PowerLawFit fitPowerLaw(const std::vector<double>& x, const std::vector<double>& y,
                        const std::vector<double>& logError) {
  if (x.size() != y.size() || x.size() < 2) {
    throw std::invalid_argument("fitPowerLaw: need at least 2 (N, t) points");
  }
  if (!logError.empty() && logError.size() != x.size()) {
    throw std::invalid_argument("fitPowerLaw: one log error per point");
  }
  std::vector<double> w(x.size(), 1.0);
  double largestKnown = 0.0;
  for (double e : logError) {
    if (!std::isnan(e)) largestKnown = std::max(largestKnown, e);
  }
  if (largestKnown > 0.0) {
    for (size_t k = 0; k < logError.size(); ++k) {
      const double e = std::isnan(logError[k]) ? largestKnown : logError[k];
      const double s = std::max(kMinLogError, e);
      w[k] = 1.0 / (s * s);
    }
  }
  double sw = 0.0, mx = 0.0, my = 0.0;
  for (size_t k = 0; k < x.size(); ++k) {
    sw += w[k];
    mx += w[k] * std::log(x[k]);
    my += w[k] * std::log(y[k]);
  }
  mx /= sw;
  my /= sw;
  double sxx = 0.0, sxy = 0.0;
  for (size_t k = 0; k < x.size(); ++k) {
    const double dx = std::log(x[k]) - mx;
    sxx += w[k] * dx * dx;
    sxy += w[k] * dx * (std::log(y[k]) - my);
  }
  PowerLawFit fit;
  fit.points = static_cast<int>(x.size());
  fit.exponent = sxy / sxx;
  fit.prefactor = std::exp(my - fit.exponent * mx);
  double chi2 = 0.0;
  for (size_t k = 0; k < x.size(); ++k) {
    const double r = std::log(y[k]) - (my + fit.exponent * (std::log(x[k]) - mx));
    chi2 += w[k] * r * r;
  }
  fit.chi2 = chi2;
  const int dof = fit.points - 2;
  // Weighted by measured errors, the residuals may only widen the
  // interval: a fit that happens to scatter less than its errors say
  // (chi^2 / dof < 1, likely with 4-8 points) keeps the errors' width.
  // Unweighted, the residuals are the only scale there is.
  const double scale = largestKnown > 0.0 ? std::max(1.0, chi2 / dof) : chi2 / dof;
  fit.halfWidth95 = dof > 0 ? studentT975(dof) * std::sqrt(scale / sxx) : INFINITY;
  return fit;
}

size_t fitRangeStart(size_t sizes) {
  const size_t use = std::min(sizes, std::max<size_t>(kMinFitPoints, (sizes + 1) / 2));
  return sizes - use;
}

double chiSquare95(int dof) {
  if (dof < 1) return INFINITY;
  const double k = dof, z = 1.6449;  // the normal's 95% quantile
  const double c = 1.0 - 2.0 / (9.0 * k) + z * std::sqrt(2.0 / (9.0 * k));
  return k * c * c * c;
}

double chiSquareMedianOverDof(int dof) {
  if (dof < 1) throw std::invalid_argument("chiSquareMedianOverDof: at least 1 degree of freedom");
  const double c = 1.0 - 2.0 / (9.0 * dof);
  return c * c * c;
}

bool powerLawRejected(const PowerLawFit& fit) { return fit.chi2 > chiSquare95(fit.points - 2); }

std::string verdict(const PowerLawFit& fit, double expected) {
  if (fit.exponent - fit.halfWidth95 > expected) return "steeper";
  if (fit.exponent + fit.halfWidth95 < expected) return "shallower";
  if (fit.points >= kMinFitPoints && powerLawRejected(fit)) return "curved";
  if (2.0 * fit.halfWidth95 <= kDecidedWidth && fit.points >= kMinFitPoints) return "consistent";
  return "undecided";
}

}  // namespace radfmm
