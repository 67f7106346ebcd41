#pragma once
// The middle band's rule (issue 15): the point kernel of Eq. (2) integrated
// over the source triangle by a symmetric quadrature instead of sampled at
// its centre,
//
//   F_ij ~ A_j / pi * sum_k w_k cos_i cos_j / r_k^2,   r_k = |q_jk - c_i|,
//
// with the receiver still a point (its centre; the exact factor is from
// that point too, so the band converges to the exact rule, not to an area
// average). The rule is Dunavant's 6-point rule of degree 4 (positive
// weights, points inside the triangle): exact for polynomials of degree 4
// over the triangle, so its error falls as (size / distance)^5 where the
// point rule's (degree 1) falls as (size / distance)^2
// (tests/test_triangle_quadrature.cpp measures both constants).
//
// The outer part of the band, where a cheaper rule already meets the
// tolerance, uses Strang and Fix's 4-point rule of degree 3: the centroid
// (weight -27/48) and 3 interior points (25/48 each). The centroid's kernel
// is the point rule's, which the band evaluates anyway to subtract it, so
// the rule costs 3 new evaluations per pair, as a 3-point rule of degree 2
// would, with one order more: its error falls as (size / distance)^4.

#include <array>

#include "kernel/form_factor.hpp"

namespace radfmm {

inline constexpr int kBandPoints = 6;

// Barycentric coordinates (l0, l1, l2) and weights (summing to 1).
struct BandPoint {
  double l0, l1, l2, w;
};

inline constexpr std::array<BandPoint, kBandPoints> kBandRule = {{
    {0.108103018168070, 0.445948490915965, 0.445948490915965, 0.223381589678011},
    {0.445948490915965, 0.108103018168070, 0.445948490915965, 0.223381589678011},
    {0.445948490915965, 0.445948490915965, 0.108103018168070, 0.223381589678011},
    {0.816847572980459, 0.091576213509771, 0.091576213509771, 0.109951743655322},
    {0.091576213509771, 0.816847572980459, 0.091576213509771, 0.109951743655322},
    {0.091576213509771, 0.091576213509771, 0.816847572980459, 0.109951743655322},
}};

inline constexpr int kOuterPoints = 3;
inline constexpr double kOuterCentreWeight = -27.0 / 48.0;
inline constexpr double kOuterWeight = 25.0 / 48.0;
inline constexpr std::array<BandPoint, kOuterPoints> kOuterRule = {{
    {0.6, 0.2, 0.2, kOuterWeight},
    {0.2, 0.6, 0.2, kOuterWeight},
    {0.2, 0.2, 0.6, kOuterWeight},
}};

// The quadrature point k of triangle v (9 numbers: v0, v1, v2) into q[3].
inline void rulePoint(const BandPoint& p, const double v[9], double q[3]) {
  for (int d = 0; d < 3; ++d) q[d] = p.l0 * v[d] + p.l1 * v[3 + d] + p.l2 * v[6 + d];
}
inline void bandPoint(const double v[9], int k, double q[3]) {
  rulePoint(kBandRule[static_cast<size_t>(k)], v, q);
}
inline void outerPoint(const double v[9], int k, double q[3]) {
  rulePoint(kOuterRule[static_cast<size_t>(k)], v, q);
}

// The band rule for one pair, in double: receiver point x, normal n; source
// triangle v with unit normal nj and area. The scalar reference for tests.
inline double quadratureFormFactor(const double x[3], const double n[3], const double v[9],
                                   const double nj[3], double area) {
  double sum = 0.0;
  for (int k = 0; k < kBandPoints; ++k) {
    double q[3];
    bandPoint(v, k, q);
    sum += kBandRule[static_cast<size_t>(k)].w *
           pointKernel(q[0] - x[0], q[1] - x[1], q[2] - x[2], n[0], n[1], n[2], nj[0], nj[1],
                       nj[2]);
  }
  return area * sum * std::numbers::inv_pi;
}

// The outer rule for one pair, in double (the scalar reference for tests).
inline double outerQuadratureFormFactor(const double x[3], const double n[3], const double v[9],
                                        const double nj[3], double area) {
  double sum = 0.0, c[3];
  for (int d = 0; d < 3; ++d) c[d] = (v[d] + v[3 + d] + v[6 + d]) / 3.0;
  for (int k = 0; k < kOuterPoints; ++k) {
    double q[3];
    outerPoint(v, k, q);
    sum += kOuterWeight *
           pointKernel(q[0] - x[0], q[1] - x[1], q[2] - x[2], n[0], n[1], n[2], nj[0], nj[1],
                       nj[2]);
  }
  sum += kOuterCentreWeight * pointKernel(c[0] - x[0], c[1] - x[1], c[2] - x[2], n[0], n[1],
                                          n[2], nj[0], nj[1], nj[2]);
  return area * sum * std::numbers::inv_pi;
}

}  // namespace radfmm
