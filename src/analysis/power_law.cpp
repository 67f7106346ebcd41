#include "analysis/power_law.hpp"

#include <array>
#include <cmath>
#include <stdexcept>

namespace radfmm {

double studentT975(int dof) {
  // Tabulated (any statistics table); beyond 30 the normal 1.96 is within 2%.
  static constexpr std::array<double, 30> table = {
      12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228,
      2.201,  2.179, 2.160, 2.145, 2.131, 2.120, 2.110, 2.101, 2.093, 2.086,
      2.080,  2.074, 2.069, 2.064, 2.060, 2.056, 2.052, 2.048, 2.045, 2.042};
  if (dof < 1) return INFINITY;
  return dof <= 30 ? table[static_cast<size_t>(dof - 1)] : 1.96;
}

PowerLawFit fitPowerLaw(const std::vector<double>& x, const std::vector<double>& y) {
  if (x.size() != y.size() || x.size() < 2) {
    throw std::invalid_argument("fitPowerLaw: need at least 2 (N, t) points");
  }
  const auto n = static_cast<double>(x.size());
  double mx = 0.0, my = 0.0;
  for (size_t k = 0; k < x.size(); ++k) {
    mx += std::log(x[k]);
    my += std::log(y[k]);
  }
  mx /= n;
  my /= n;
  double sxx = 0.0, sxy = 0.0;
  for (size_t k = 0; k < x.size(); ++k) {
    const double dx = std::log(x[k]) - mx;
    sxx += dx * dx;
    sxy += dx * (std::log(y[k]) - my);
  }
  PowerLawFit fit;
  fit.points = static_cast<int>(x.size());
  fit.exponent = sxy / sxx;
  fit.prefactor = std::exp(my - fit.exponent * mx);
  double ssr = 0.0;
  for (size_t k = 0; k < x.size(); ++k) {
    const double r = std::log(y[k]) - (my + fit.exponent * (std::log(x[k]) - mx));
    ssr += r * r;
  }
  const int dof = fit.points - 2;
  fit.halfWidth95 = dof > 0 ? studentT975(dof) * std::sqrt(ssr / dof / sxx) : INFINITY;
  return fit;
}

}  // namespace radfmm
