#pragma once
// M2L of mlfmm (methods/mlfmm.hpp) between two nodes' Chebyshev grids: the
// tensor kernel T(d) = d d^T / r^4 of method.md (10) (pi and the signs are
// carried by P2M and L2P), d = y_b - x_a, source point minus target point,
//
//   x_a = c_T + h_T u_a,   y_b = c_S + h_S u_b   (u the unit grid, P points)
//   L_a += sum_b T(y_b - x_a) M_b, per channel (M_b, L_a: 3-vectors)
//
// so the operator of a pair depends only on (c_S - c_T, h_S, h_T), and, T
// being homogeneous of degree -2, on ((c_S - c_T) / h_T, h_S / h_T) up to
// the factor h_T^-2 (methods/m2l_offsets.hpp counts the distinct ones).
// Two forms of one operator: evaluated on the fly (mlfmm's apply under
// --m2l on-the-fly), and as a dense 3P x 3P matrix, what an operator
// precomputed per offset holds before its truncation (issue 11, part 5;
// tests/test_m2l_offsets.cpp checks they agree).
//
// Layout, as mlfmm's multipoles and locals: 9 columns of P values, column
// 3 ch + i the component i of channel ch. Viewed as a 3P x 3 column-major
// matrix, channel ch is column ch and row i P + a is component i at point a,
// so that L (3P x 3) += K (3P x 3P) M (3P x 3), K(i P + a, j P + b) =
// d_i d_j / r^4.

#include <Eigen/Core>

#include <array>
#include <vector>

#include "core/types.hpp"
#include "methods/chebyshev.hpp"

namespace radfmm {

// The unit grid's coordinates, one array per axis (#P each), in Real.
template <typename Real>
struct UnitGrid {
  const Real* x;
  const Real* y;
  const Real* z;
  int points;
};

// A basis' unit grid in Real, owning the three axes a UnitGrid views.
template <typename Real>
struct UnitAxes {
  std::array<std::vector<Real>, 3> axes;
  int points;
  explicit UnitAxes(const ChebyshevBasis& basis) : points(basis.points()) {
    for (int d = 0; d < 3; ++d) {
      for (int a = 0; a < points; ++a) axes[static_cast<size_t>(d)].push_back(static_cast<Real>(basis.unit(a, d)));
    }
  }
  UnitGrid<Real> view() const { return {axes[0].data(), axes[1].data(), axes[2].data(), points}; }
};

// l (9 P) += the M2L of m (9 P) from source (centre c_T + dc, half width hs)
// to target (half width ht), evaluated pair by pair in Real.
template <typename Real>
inline void m2lOnTheFly(const UnitGrid<Real>& u, const Vec3& dc, Real hs, Real ht,
                        const Real* __restrict m, Real* __restrict l) {
  const int points = u.points;
  const Real* __restrict ux = u.x;
  const Real* __restrict uy = u.y;
  const Real* __restrict uz = u.z;
  for (int a = 0; a < points; ++a) {
    const Real ox = static_cast<Real>(dc[0]) - ht * ux[a];
    const Real oy = static_cast<Real>(dc[1]) - ht * uy[a];
    const Real oz = static_cast<Real>(dc[2]) - ht * uz[a];
    Real l0 = 0, l1 = 0, l2 = 0, l3 = 0, l4 = 0, l5 = 0, l6 = 0, l7 = 0, l8 = 0;
#pragma omp simd reduction(+ : l0, l1, l2, l3, l4, l5, l6, l7, l8)
    for (int b = 0; b < points; ++b) {
      const Real dx = ox + hs * ux[b], dy = oy + hs * uy[b], dz = oz + hs * uz[b];
      const Real r2 = dx * dx + dy * dy + dz * dz;
      const Real inv = Real(1) / (r2 * r2);
      const Real s0 = (dx * m[b] + dy * m[points + b] + dz * m[2 * points + b]) * inv;
      const Real s1 = (dx * m[3 * points + b] + dy * m[4 * points + b] + dz * m[5 * points + b]) * inv;
      const Real s2 = (dx * m[6 * points + b] + dy * m[7 * points + b] + dz * m[8 * points + b]) * inv;
      l0 += dx * s0; l1 += dy * s0; l2 += dz * s0;
      l3 += dx * s1; l4 += dy * s1; l5 += dz * s1;
      l6 += dx * s2; l7 += dy * s2; l8 += dz * s2;
    }
    const Real sums[9] = {l0, l1, l2, l3, l4, l5, l6, l7, l8};
    for (int comp = 0; comp < 9; ++comp) l[comp * points + a] += sums[comp];
  }
}

// The same operator as a dense 3P x 3P matrix, in double (grid in double).
// Memory: 9 P^2 values (P = 125 at the default order 5: 140,625 values,
// 562.5 KB in float) per distinct offset. With a target normal nt, its
// P rows n_T . (row block): the scalar (n_T . d) d^T / r^4; with a source
// normal ns, its P columns (block) . n_S (a planar node's side,
// methods/planar_nodes.hpp).
inline Eigen::MatrixXd m2lMatrix(const UnitGrid<double>& u, const Vec3& dc, double hs, double ht,
                                 const Vec3* nt = nullptr, const Vec3* ns = nullptr) {
  const int p = u.points, ti = nt ? 1 : 3, sj = ns ? 1 : 3;
  Eigen::MatrixXd k(ti * p, sj * p);
  for (int b = 0; b < p; ++b) {
    for (int a = 0; a < p; ++a) {
      const Vec3 d(dc[0] + hs * u.x[b] - ht * u.x[a], dc[1] + hs * u.y[b] - ht * u.y[a],
                   dc[2] + hs * u.z[b] - ht * u.z[a]);
      const double inv = 1.0 / (d.squaredNorm() * d.squaredNorm());
      const double t[3] = {nt ? nt->dot(d) : d[0], d[1], d[2]};
      const double s[3] = {ns ? ns->dot(d) : d[0], d[1], d[2]};
      for (int i = 0; i < ti; ++i) {
        for (int j = 0; j < sj; ++j) k(i * p + a, j * p + b) = t[i] * s[j] * inv;
      }
    }
  }
  return k;
}

}  // namespace radfmm
