#include "methods/near_rule.hpp"

#include "kernel/form_factor.hpp"
#include "kernel/polygon_form_factor.hpp"
#include "kernel/triangle_quadrature.hpp"
#include "methods/near_band.hpp"

namespace radfmm {

NearRule::NearRule(const FormFactorOptions& options)
    : radii(nearRadii(options)), fine(nearFineRadius(options)), mid(nearMomentRadius(options)),
      momentFar(momentBase(options)) {}

double NearRule::band(const double x[3], const double n[3], const double v[9], const double nj[3],
                      double area, double size, double r2) const {
  const double s2 = size * size;
  if (r2 < fine * fine * s2) return quadratureFormFactor(x, n, v, nj, area);
  if (r2 < mid * mid * s2) return outerQuadratureFormFactor(x, n, v, nj, area);
  return momentFormFactor(x, n, v, nj, area);
}

double NearRule::formFactor(const double x[3], const double n[3], const double v[9],
                            const double c[3], const double nj[3], double area, double size,
                            bool exactPair) const {
  if (exactPair) return polygonFormFactor(x, n, v);
  const double dx = c[0] - x[0], dy = c[1] - x[1], dz = c[2] - x[2];
  const double r2 = dx * dx + dy * dy + dz * dz;
  const double outer = reach(size);
  if (radii.band > radii.exact && r2 < outer * outer) return band(x, n, v, nj, area, size, r2);
  return momentFar ? momentFormFactor(x, n, v, nj, area) : pointFormFactor(x, n, c, nj, area);
}

}  // namespace radfmm
