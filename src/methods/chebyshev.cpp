#include "methods/chebyshev.hpp"

#include <cmath>
#include <numbers>
#include <string>

#include "core/error.hpp"

namespace radfmm {

ChebyshevBasis::ChebyshevBasis(int p) : p_(p) {
  if (p < 1 || p > kMaxChebyshevOrder) {
    throw InputError("Chebyshev order must be in [1, " + std::to_string(kMaxChebyshevOrder) + "]");
  }
  const auto n = static_cast<size_t>(p);
  nodes_.resize(n);
  for (int m = 0; m < p; ++m) nodes_[static_cast<size_t>(m)] = std::cos((2 * m + 1) * std::numbers::pi / (2 * p));
  tAtNode_.resize(n * n);
  for (int m = 0; m < p; ++m) {
    for (int k = 0; k < p; ++k) tAtNode_[static_cast<size_t>(m * p + k)] = std::cos(k * (2 * m + 1) * std::numbers::pi / (2 * p));
  }
  const int points = p * p * p;
  unitGrid_.resize(3 * static_cast<size_t>(points));
  for (int a = 0; a < points; ++a) {
    const int idx[3] = {a / (p * p), (a / p) % p, a % p};
    for (int d = 0; d < 3; ++d) unitGrid_[static_cast<size_t>(3 * a + d)] = nodes_[static_cast<size_t>(idx[d])];
  }
  std::vector<double> w(3 * n);
  for (int o = 0; o < 8; ++o) {
    const double s[3] = {(o >> 2) & 1 ? 1.0 : -1.0, (o >> 1) & 1 ? 1.0 : -1.0, o & 1 ? 1.0 : -1.0};
    Eigen::MatrixXd& m = childToParent_[static_cast<size_t>(o)];
    m.resize(points, points);
    for (int b = 0; b < points; ++b) {
      for (int d = 0; d < 3; ++d) weights(0.5 * (unit(b, d) + s[d]), w.data() + d * p);
      for (int a = 0; a < points; ++a) {
        m(a, b) = w[static_cast<size_t>(a / (p * p))] * w[static_cast<size_t>(p + (a / p) % p)] *
                  w[static_cast<size_t>(2 * p + a % p)];
      }
    }
  }
}

}  // namespace radfmm
