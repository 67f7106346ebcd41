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
//
// Beyond, the moment rule: the point kernel's Taylor expansion about the
// centroid c to second order, integrated over the triangle,
//
//   F_ij ~ A_j / pi * (K(c) + 1/2 H(c) : M),   M = (1/A) int (y - c)(y - c)^T dA,
//
// (H the kernel's Hessian in the source point y; the first-order term
// vanishes about the centroid). It is exact for kernels quadratic over the
// triangle, as a 3-point rule of degree 2 is, so its error falls as
// (size / distance)^3, but it costs one kernel evaluation and a few
// products instead of four: M lies in the source's plane (M n_j = 0), so
// with d = c - x, u = n_i . d, v = -n_j . d and r^2 = |d|^2
//
//   1/2 H : M = v / r^6 * (u (12 d.M.d / r^2 - 2 tr M) - 4 n_i.M.d).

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

// The triangle's second moment about its centroid, packed (xx, xy, xz, yy,
// yz, zz), and its trace: M = (1/12) sum_k (v_k - c)(v_k - c)^T (the
// 3-point rule at the edge midpoints, exact for quadratics).
inline void secondMoment(const double v[9], double m[6], double& trace) {
  double c[3], w[3][3];
  for (int d = 0; d < 3; ++d) c[d] = (v[d] + v[3 + d] + v[6 + d]) / 3.0;
  for (int k = 0; k < 3; ++k) {
    for (int d = 0; d < 3; ++d) w[k][d] = v[3 * k + d] - c[d];
  }
  const int pairs[6][2] = {{0, 0}, {0, 1}, {0, 2}, {1, 1}, {1, 2}, {2, 2}};
  for (int e = 0; e < 6; ++e) {
    double s = 0.0;
    for (int k = 0; k < 3; ++k) s += w[k][pairs[e][0]] * w[k][pairs[e][1]];
    m[e] = s / 12.0;
  }
  trace = m[0] + m[3] + m[5];
}

// The moment rule minus the point rule, 1/2 H : M, without A_j / pi:
// d = centroid - receiver, n_i the receiver's normal, n_j the source's, M
// (packed as secondMoment's, one scalar each: an array here kept GCC from
// vectorising the band's loop) and its trace. 0 where the point kernel is (either cosine
// <= 0 at the centroid, or coincident centres); branch-free so that it
// vectorises inside `#pragma omp simd` loops.
template <typename Real>
[[gnu::always_inline]] inline Real momentCorrection(Real dx, Real dy, Real dz, Real nix, Real niy,
                                                    Real niz, Real njx, Real njy, Real njz,
                                                    Real mxx, Real mxy, Real mxz, Real myy,
                                                    Real myz, Real mzz, Real trace) {
  const Real r2 = dx * dx + dy * dy + dz * dz;
  const Real u = nix * dx + niy * dy + niz * dz;
  const Real v = -(njx * dx + njy * dy + njz * dz);
  const Real mx = mxx * dx + mxy * dy + mxz * dz;
  const Real my = mxy * dx + myy * dy + myz * dz;
  const Real mz = mxz * dx + myz * dy + mzz * dz;
  const Real dmd = dx * mx + dy * my + dz * mz;
  const Real nmd = nix * mx + niy * my + niz * mz;
  const Real inv = r2 > kCoincidentSquaredDistance<Real> ? Real(1) / r2 : Real(0);
  const Real g = (v * inv) * (inv * inv) * (u * (Real(12) * dmd * inv - Real(2) * trace) - Real(4) * nmd);
  return (u > Real(0) && v > Real(0)) ? g : Real(0);
}

// The moment base's ramp (issue 11): an operator that adds the moment term
// to Eq. (2) for every pair (FarRule::Moment, or mlfmm carrying the band)
// weights it by momentRamp(r^2 / size_j^2): 0 closer than
// kMomentRampInner source sizes, 1 beyond kMomentRampOuter, linear in r^2
// between. The term grows as (size / r)^2 times the pair's factor, so at
// stacked facing surfaces (r far below the size) float would lose it all;
// every pair closer than kMomentRampOuter sizes is inside the exact radius
// (kMinExactRadius), where C replaces the base by the exact rule anyway
// (C subtracts the same ramped base). Continuous, so that a float loop and
// C in double agree to rounding wherever they put a pair.
constexpr double kMomentRampInner = 0.5;
constexpr double kMomentRampOuter = 1.0;
template <typename Real>
[[gnu::always_inline]] inline Real momentRamp(Real q) {
  constexpr double inner2 = kMomentRampInner * kMomentRampInner, outer2 = kMomentRampOuter * kMomentRampOuter;
  constexpr Real a = static_cast<Real>(1.0 / (outer2 - inner2)), b = static_cast<Real>(inner2 / (outer2 - inner2));
  const Real w = q * a - b;
  return w < Real(0) ? Real(0) : (w > Real(1) ? Real(1) : w);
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

// The moment rule for one pair, in double (the scalar reference for tests).
inline double momentFormFactor(const double x[3], const double n[3], const double v[9],
                               const double nj[3], double area) {
  double c[3], m[6], trace;
  for (int d = 0; d < 3; ++d) c[d] = (v[d] + v[3 + d] + v[6 + d]) / 3.0;
  secondMoment(v, m, trace);
  const double dx = c[0] - x[0], dy = c[1] - x[1], dz = c[2] - x[2];
  const double k = pointKernel(dx, dy, dz, n[0], n[1], n[2], nj[0], nj[1], nj[2]) +
                   momentCorrection(dx, dy, dz, n[0], n[1], n[2], nj[0], nj[1], nj[2], m[0], m[1],
                                    m[2], m[3], m[4], m[5], trace);
  return area * k * std::numbers::inv_pi;
}

}  // namespace radfmm
