#pragma once
// The point-to-point form factor, Eq. (2) of method.md:
//
//   d = c_j - c_i,  F_ij = A_j * max(0, n_i.d) * max(0, -n_j.d) / (pi * |d|^4)
//
// This header is the one pair kernel every method evaluates, the direct sum,
// the near field of the fast methods and the proxy/check fits alike, so a
// change of form factor for close pairs happens here and nowhere else.

#include <numbers>

namespace radfmm {

// Coincident centres (|d|^2 below this, in kernel-frame units where the
// scene spans [-1, 1]) contribute nothing: the point rule has no meaningful
// value there, and 0/0 must never reach a radiosity. In double the threshold
// is far below any representable triangle size; in float it also keeps
// 1/|d|^2 finite.
template <typename Real>
constexpr Real kCoincidentSquaredDistance = Real(1e-30);

// The geometric part of Eq. (2), cos_i cos_j / r^2 = max(0, n_i.d) max(0, -n_j.d) / r^4,
// without A_j / pi (folded into the source weights by the callers).
// Written as (a / r^2) (b / r^2) so that neither factor under- or overflows
// in float for any pair of distinct centres in the kernel frame; branch-free
// so that it vectorises inside `#pragma omp simd` loops.
template <typename Real>
[[gnu::always_inline]] inline Real pointKernel(Real dx, Real dy, Real dz, Real nix, Real niy,
                                               Real niz, Real njx, Real njy, Real njz) {
  const Real r2 = dx * dx + dy * dy + dz * dz;
  const Real a = nix * dx + niy * dy + niz * dz;     // receiver faces the source: a > 0
  const Real b = -(njx * dx + njy * dy + njz * dz);  // source faces the receiver: b > 0
  const Real ca = a > Real(0) ? a : Real(0);
  const Real cb = b > Real(0) ? b : Real(0);
  const Real invR2 = r2 > kCoincidentSquaredDistance<Real> ? Real(1) / r2 : Real(0);
  return (ca * invR2) * (cb * invR2);
}

// The whole of Eq. (2) for one pair, in double: the scalar reference that
// tests and the fits use.
inline double pointFormFactor(const double ci[3], const double ni[3], const double cj[3],
                              const double nj[3], double areaJ) {
  const double g = pointKernel(cj[0] - ci[0], cj[1] - ci[1], cj[2] - ci[2], ni[0], ni[1], ni[2],
                               nj[0], nj[1], nj[2]);
  return areaJ * g * std::numbers::inv_pi;
}

}  // namespace radfmm
