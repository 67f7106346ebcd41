#pragma once
// P2P under the moment rule from sources in one coordinate plane x_K = c
// with normal sign e_K (mlfmm's flat leaves whose normal is the axis',
// methods/in_plane_lists.hpp: each of scene B's walls but the bilinear one,
// and the light). A source's second moment lies in its plane (M n_j = 0,
// kernel/triangle_quadrature.hpp), so of the moment term's v = -n_j . d,
// M d, d . M d and n_i . M d only the in-plane components u < v remain:
// b = -sign d_K, three moment components a source instead of six, and
// about a fifth fewer products a pair than p2pGather4Rule's. The same
// terms as p2pGather4Rule<true> where the normal is exactly sign e_K and
// M's out-of-plane components exactly 0; a source whose normal is within
// the planar tolerance (2e-9 a component) of sign e_K moves its pairs by
// about that much relatively, far below float's rounding.

#include "kernel/cube_axes.hpp"
#include "kernel/p2p.hpp"

namespace radfmm {

// p2pGather4Rule<true>'s sums for sources in the plane x_K = c with normal
// sign e_K: out[k][c] for receiver rows i[k] of t.
template <int K, typename Real>
inline void p2pGather4InPlane(const PointCloud<Real>& t, const Index i[kGatherRows],
                              const PointCloud<Real>& s, const SourceWeights<Real>& w, Index j0,
                              Index j1, Real sign, Real out[kGatherRows][3]) {
  static_assert(K >= 0 && K < 3);
  constexpr int U = otherAxis(K, 0), V = otherAxis(K, 1);
  const Real* __restrict sx = s.x.data();
  const Real* __restrict sy = s.y.data();
  const Real* __restrict sz = s.z.data();
  const Real* __restrict muu = s.moment[packedMomentIndex(U, U)].data();
  const Real* __restrict muv = s.moment[packedMomentIndex(U, V)].data();
  const Real* __restrict mvv = s.moment[packedMomentIndex(V, V)].data();
  const Real* __restrict invSize2 = s.momentInvSize2.data();
  const Real* __restrict wr = w.r.data();
  const Real* __restrict wg = w.g.data();
  const Real* __restrict wb = w.b.data();
  Real p[kGatherRows][3], q[kGatherRows][3];
  for (int k = 0; k < kGatherRows; ++k) {
    const auto r = static_cast<size_t>(i[k]);
    p[k][0] = t.x[r], p[k][1] = t.y[r], p[k][2] = t.z[r];
    q[k][0] = t.nx[r], q[k][1] = t.ny[r], q[k][2] = t.nz[r];
  }
  // One pair: Eq. (2)'s kernel plus the ramped moment term, as pointKernel
  // and momentTerm compute them. Always inlined, as they are (kernel/p2p.hpp;
  // GNU's attribute: a [[...]] one after the parameters would apply to the
  // lambda's type, and GCC ignores it there)
  const auto pair = [&](int k, Index j) __attribute__((always_inline)) {
    const Real d[3] = {sx[j] - p[k][0], sy[j] - p[k][1], sz[j] - p[k][2]};
    const Real rr = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
    const Real a = q[k][0] * d[0] + q[k][1] * d[1] + q[k][2] * d[2];
    const Real b = -(sign * d[K]);
    const Real ca = a > Real(0) ? a : Real(0);
    const Real cb = b > Real(0) ? b : Real(0);
    const Real inv = rr > kCoincidentSquaredDistance<Real> ? Real(1) / rr : Real(0);
    const Real mu = muu[j] * d[U] + muv[j] * d[V];
    const Real mv = muv[j] * d[U] + mvv[j] * d[V];
    const Real dmd = d[U] * mu + d[V] * mv;
    const Real nmd = q[k][U] * mu + q[k][V] * mv;
    const Real trace = muu[j] + mvv[j];
    const Real g =
        (b * inv) * (inv * inv) * (a * (Real(12) * dmd * inv - Real(2) * trace) - Real(4) * nmd);
    const Real ramp = momentRamp(rr * invSize2[j]);
    return (ca * inv) * (cb * inv) + ramp * ((a > Real(0) && b > Real(0)) ? g : Real(0));
  };
  // The reduction as p2pGather4Rule's, written out again: passed to a shared
  // function template as a functor, both loops stopped vectorising (scene A's
  // P2P 0.35 -> 2.9 s in a trial build)
  Real r0 = 0, g0 = 0, b0 = 0, r1 = 0, g1 = 0, b1 = 0, r2 = 0, g2 = 0, b2 = 0, r3 = 0, g3 = 0,
       b3 = 0;
#pragma omp simd reduction(+ : r0, g0, b0, r1, g1, b1, r2, g2, b2, r3, g3, b3)
  for (Index j = j0; j < j1; ++j) {
    const Real k0 = pair(0, j), k1 = pair(1, j), k2 = pair(2, j), k3 = pair(3, j);
    r0 += k0 * wr[j], g0 += k0 * wg[j], b0 += k0 * wb[j];
    r1 += k1 * wr[j], g1 += k1 * wg[j], b1 += k1 * wb[j];
    r2 += k2 * wr[j], g2 += k2 * wg[j], b2 += k2 * wb[j];
    r3 += k3 * wr[j], g3 += k3 * wg[j], b3 += k3 * wb[j];
  }
  out[0][0] = r0, out[0][1] = g0, out[0][2] = b0;
  out[1][0] = r1, out[1][1] = g1, out[1][2] = b1;
  out[2][0] = r2, out[2][1] = g2, out[2][2] = b2;
  out[3][0] = r3, out[3][1] = g3, out[3][2] = b3;
}

// Sources of one P2P run: in a coordinate plane (axis 0, 1, 2, normal
// sign e_axis, with moments) or anywhere (axis -1, the general kernels)
struct SourcePlane {
  int axis = -1;
  double sign = 1.0;
};

// p2pGather4 for sources in `plane` (p2pGather4InPlane) or anywhere
template <typename Real>
inline void p2pGather4Of(SourcePlane plane, const PointCloud<Real>& t, const Index i[kGatherRows],
                         const PointCloud<Real>& s, const SourceWeights<Real>& w, Index j0,
                         Index j1, Real out[kGatherRows][3]) {
  const auto sign = static_cast<Real>(plane.sign);
  switch (plane.axis) {
    case 0:
      return p2pGather4InPlane<0>(t, i, s, w, j0, j1, sign, out);
    case 1:
      return p2pGather4InPlane<1>(t, i, s, w, j0, j1, sign, out);
    case 2:
      return p2pGather4InPlane<2>(t, i, s, w, j0, j1, sign, out);
    default:
      return p2pGather4(t, i, s, w, j0, j1, out);
  }
}

}  // namespace radfmm
