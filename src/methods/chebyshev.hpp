#pragma once
// Chebyshev interpolation in a cube, the basis of the black-box FMM (Fong and
// Darve 2009) that mlfmm uses for the smooth kernel (10) of method.md,
// section 5: T(d) = d d^T / (pi r^4) is not harmonic, so the KIFMM check
// surface argument does not hold for it, while interpolation needs only
// smoothness. With p Chebyshev points per axis, x_m = cos((2m + 1) pi / 2p),
// the interpolating weight of point m at x in [-1, 1] is
//
//   S_p(x_m, x) = 1/p + (2/p) sum_{k=1}^{p-1} T_k(x_m) T_k(x),
//
// and in the cube the product of the three axes' weights (P = p^3 points,
// point a = (ax p + ay) p + az).

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <vector>

#include "core/types.hpp"

namespace radfmm {

// The most points per axis (p^6 M2L evaluations per far pair: beyond 10 it
// is never cheaper)
constexpr int kMaxChebyshevOrder = 10;

class ChebyshevBasis {
 public:
  explicit ChebyshevBasis(int p);  // 1 <= p <= kMaxChebyshevOrder

  int order() const { return p_; }
  int points() const { return p_ * p_ * p_; }
  const std::vector<double>& nodes() const { return nodes_; }  // the p points in [-1, 1]

  // out[m] = S_p(x_m, x) for m < p; x in [-1, 1] (no libm: a recurrence).
  template <typename Real>
  void weights(Real x, Real* out) const {
    Real tPrev = 1, t = x;  // T_0(x), T_1(x)
    for (int m = 0; m < p_; ++m) out[m] = Real(1) / Real(p_);
    for (int k = 1; k < p_; ++k) {
      for (int m = 0; m < p_; ++m) {
        out[m] += Real(2) / Real(p_) * static_cast<Real>(tAtNode_[static_cast<size_t>(m * p_ + k)]) * t;
      }
      const Real next = 2 * x * t - tPrev;
      tPrev = t;
      t = next;
    }
  }

  // The weights and their first and second derivatives in x: out[m],
  // d[m], dd[m] for m < p (T_k' and T_k'' by the recurrence's derivatives:
  // T'_{k+1} = 2 T_k + 2x T'_k - T'_{k-1}, T''_{k+1} = 4 T'_k + 2x T''_k - T''_{k-1}).
  template <typename Real>
  void weightsAndDerivatives(Real x, Real* out, Real* d, Real* dd) const {
    Real tPrev = 1, t = x, dPrev = 0, dt = 1, ddPrev = 0, ddt = 0;  // T_0, T_1 and derivatives
    for (int m = 0; m < p_; ++m) out[m] = Real(1) / Real(p_), d[m] = 0, dd[m] = 0;
    for (int k = 1; k < p_; ++k) {
      for (int m = 0; m < p_; ++m) {
        const Real c = Real(2) / Real(p_) * static_cast<Real>(tAtNode_[static_cast<size_t>(m * p_ + k)]);
        out[m] += c * t;
        d[m] += c * dt;
        dd[m] += c * ddt;
      }
      const Real next = 2 * x * t - tPrev, dNext = 2 * t + 2 * x * dt - dPrev,
                 ddNext = 4 * dt + 2 * x * ddt - ddPrev;
      tPrev = t, t = next;
      dPrev = dt, dt = dNext;
      ddPrev = ddt, ddt = ddNext;
    }
  }

  // weights (and, where d and dd are not null, weightsAndDerivatives) of
  // n points x[r] at once, vectorised over the points: w[m * stride + r]
  // for m < p, r < n (stride >= n), d and dd likewise. The same products
  // and sums as one point's, point by point.
  template <typename Real>
  void weightsOfPoints(const Real* x, Index n, Index stride, Real* w, Real* d, Real* dd) const {
    constexpr Index kBlock = 64;  // the recurrence's values of a block of points, on the stack
    const bool derivatives = d != nullptr;
    for (Index b0 = 0; b0 < n; b0 += kBlock) {
      const Index nb = std::min(kBlock, n - b0);
      Real t[kBlock], tPrev[kBlock], dt[kBlock], dPrev[kBlock], ddt[kBlock], ddPrev[kBlock];
      for (Index r = 0; r < nb; ++r) {
        t[r] = x[b0 + r], tPrev[r] = 1, dt[r] = 1, dPrev[r] = 0, ddt[r] = 0, ddPrev[r] = 0;
      }
      for (int m = 0; m < p_; ++m) {
        Real* wm = w + m * stride + b0;
        for (Index r = 0; r < nb; ++r) wm[r] = Real(1) / Real(p_);
        if (derivatives) {
          std::fill_n(d + m * stride + b0, nb, Real(0));
          std::fill_n(dd + m * stride + b0, nb, Real(0));
        }
      }
      for (int k = 1; k < p_; ++k) {
        for (int m = 0; m < p_; ++m) {
          const Real c =
              Real(2) / Real(p_) * static_cast<Real>(tAtNode_[static_cast<size_t>(m * p_ + k)]);
          Real* __restrict wm = w + m * stride + b0;
#pragma omp simd
          for (Index r = 0; r < nb; ++r) wm[r] += c * t[r];
          if (derivatives) {
            Real* __restrict dm = d + m * stride + b0;
            Real* __restrict ddm = dd + m * stride + b0;
#pragma omp simd
            for (Index r = 0; r < nb; ++r) {
              dm[r] += c * dt[r];
              ddm[r] += c * ddt[r];
            }
          }
        }
#pragma omp simd
        for (Index r = 0; r < nb; ++r) {
          const Real xr = x[b0 + r];
          const Real next = 2 * xr * t[r] - tPrev[r], dNext = 2 * t[r] + 2 * xr * dt[r] - dPrev[r],
                     ddNext = 4 * dt[r] + 2 * xr * ddt[r] - ddPrev[r];
          tPrev[r] = t[r], t[r] = next;
          dPrev[r] = dt[r], dt[r] = dNext;
          ddPrev[r] = ddt[r], ddt[r] = ddNext;
        }
      }
    }
  }

  // The weights of all P points of the cube at xi (3 coordinates in
  // [-1, 1]) into out[P]: S_a = S(x_ax, xi_x) S(x_ay, xi_y) S(x_az, xi_z),
  // a = (ax p + ay) p + az. With m (6 numbers, packed xx, xy, xz, yy, yz,
  // zz: half a second moment in the cube's units, M / (2 h^2)) each weight
  // gains m : Hess S_a, the moment rule applied to the interpolant; null
  // for point sources. One point: mlfmm makes a leaf's rows at once
  // (methods/leaf_weights.hpp), checked against this.
  template <typename Real>
  void cubeWeights(const Real xi[3], const Real* m, Real* out) const {
    const int p = p_;
    Real w[3][kMaxChebyshevOrder], d[3][kMaxChebyshevOrder], dd[3][kMaxChebyshevOrder];
    for (int k = 0; k < 3; ++k) {
      if (m) {
        weightsAndDerivatives(xi[k], w[k], d[k], dd[k]);
      } else {
        weights(xi[k], w[k]);
      }
    }
    if (!m) {
      for (int ax = 0; ax < p; ++ax) {
        for (int ay = 0; ay < p; ++ay) {
          const Real wxy = w[0][ax] * w[1][ay];
          for (int az = 0; az < p; ++az) out[(ax * p + ay) * p + az] = wxy * w[2][az];
        }
      }
      return;
    }
    // S_a + m : Hess S_a grouped by the z axis' factors, a w_z + b dd_z +
    // c d_z with a, b, c per (ax, ay): three multiply-adds a weight instead
    // of seven products
    for (int ax = 0; ax < p; ++ax) {
      for (int ay = 0; ay < p; ++ay) {
        const Real wx = w[0][ax], dx = d[0][ax], ddx = dd[0][ax], wy = w[1][ay], dy = d[1][ay], ddy = dd[1][ay];
        const Real a = wx * wy + m[0] * ddx * wy + m[3] * wx * ddy + 2 * m[1] * dx * dy;
        const Real b = m[5] * wx * wy;
        const Real c = 2 * (m[2] * dx * wy + m[4] * wx * dy);
        Real* row = out + (ax * p + ay) * p;
        for (int az = 0; az < p; ++az) row[az] = a * w[2][az] + b * dd[2][az] + c * d[2][az];
      }
    }
  }

  // The unit grid: coordinate d (0, 1, 2) of point a, in [-1, 1].
  double unit(int a, int d) const { return unitGrid_[static_cast<size_t>(3 * a + d)]; }

  // M2M of octant o (bit 2: +x half, bit 1: +y, bit 0: +z, as octree.cpp):
  // (a, b) = S_a at the child's point b in the parent's frame, (xi_b + s) / 2
  // with s = +-1 per axis: parent multipole += M2M(o) child multipole, child
  // local += M2M(o)^T parent local. The same for every level and node (the
  // weights are dimensionless), so computed once.
  const Eigen::MatrixXd& childToParent(int octant) const { return childToParent_[static_cast<size_t>(octant)]; }

 private:
  int p_;
  std::vector<double> nodes_;
  std::vector<double> tAtNode_;   // T_k(x_m), m * p + k
  std::vector<double> unitGrid_;  // 3 per point
  std::array<Eigen::MatrixXd, 8> childToParent_;
};

}  // namespace radfmm
