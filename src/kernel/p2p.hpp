#pragma once
// P2P: the direct gather of Eq. (2) from a range of sources to one receiver,
// three colour channels at once. The inner loop is the hot loop of the whole
// project (the direct method, every near field); it vectorises with
// `omp simd` over sources on structure-of-arrays data.

#include "kernel/form_factor.hpp"
#include "kernel/point_cloud.hpp"
#include "kernel/triangle_quadrature.hpp"

namespace radfmm {

// The longest run of sources one p2pGather sums in Real: callers add each
// block's partial sum in double, which bounds float's accumulation error by
// the block length, not by N (1024 floats x 9 arrays also stay in L2).
constexpr Index kSourceBlock = 1024;

// Source weights of one apply: w_c[j] = A_j / (pi s^2) * x_c[j] per channel.
template <typename Real>
struct SourceWeights {
  std::vector<Real> r, g, b;
};

// Fills w from source values x (#sources by 3, rows in the cloud's order).
template <typename Real, typename Values>
void setWeights(const PointCloud<Real>& cloud, const Values& x, SourceWeights<Real>& w) {
  const Index n = cloud.size();
  w.r.resize(static_cast<size_t>(n));
  w.g.resize(static_cast<size_t>(n));
  w.b.resize(static_cast<size_t>(n));
  for (Index j = 0; j < n; ++j) {
    const auto k = static_cast<size_t>(j);
    const double a = cloud.areaOverPi[k];
    w.r[k] = static_cast<Real>(a * x(j, 0));
    w.g[k] = static_cast<Real>(a * x(j, 1));
    w.b[k] = static_cast<Real>(a * x(j, 2));
  }
}

// The moment arrays of a cloud (PointCloud::moment, null without) for the
// pair loops' momentTerm.
template <typename Real>
struct MomentArrays {
  const Real* __restrict xx = nullptr;
  const Real* __restrict xy = nullptr;
  const Real* __restrict xz = nullptr;
  const Real* __restrict yy = nullptr;
  const Real* __restrict yz = nullptr;
  const Real* __restrict zz = nullptr;
  const Real* __restrict invSize2 = nullptr;  // the ramp's 1 / size^2
  explicit MomentArrays(const PointCloud<Real>& s) {
    if (!s.hasMoments()) return;
    xx = s.moment[0].data(), xy = s.moment[1].data(), xz = s.moment[2].data();
    yy = s.moment[3].data(), yz = s.moment[4].data(), zz = s.moment[5].data();
    invSize2 = s.momentInvSize2.data();
  }
};

// The moment rule's term of source j (1/2 H : M, kernel/triangle_quadrature's
// momentCorrection) times its ramp (momentRamp), for pair loops whose
// sources have moments. Always inlined: a pair loop that calls it out of
// line does not vectorise (GCC's inliner left it out of line once mlfmm's
// passes moved to their own file, and B's P2P at 1e6 went from 0.20 to
// 1.96 s).
template <typename Real>
[[gnu::always_inline]] inline Real momentTerm(Real dx, Real dy, Real dz, Real nix, Real niy,
                                              Real niz, Real njx, Real njy, Real njz,
                                              const MomentArrays<Real>& m, Index j) {
  const Real ramp = momentRamp((dx * dx + dy * dy + dz * dz) * m.invSize2[j]);
  return ramp * momentCorrection(dx, dy, dz, nix, niy, niz, njx, njy, njz, m.xx[j], m.xy[j], m.xz[j], m.yy[j],
                                 m.yz[j], m.zz[j], m.xx[j] + m.yy[j] + m.zz[j]);
}

template <bool Moments, typename Real>
inline void p2pGatherRule(Real xi, Real yi, Real zi, Real nxi, Real nyi, Real nzi,
                          const PointCloud<Real>& s, const SourceWeights<Real>& w, Index j0, Index j1,
                          Real out[3]) {
  const MomentArrays<Real> m(s);  // read only when Moments
  const Real* __restrict sx = s.x.data();
  const Real* __restrict sy = s.y.data();
  const Real* __restrict sz = s.z.data();
  const Real* __restrict snx = s.nx.data();
  const Real* __restrict sny = s.ny.data();
  const Real* __restrict snz = s.nz.data();
  const Real* __restrict wr = w.r.data();
  const Real* __restrict wg = w.g.data();
  const Real* __restrict wb = w.b.data();
  Real accR = 0, accG = 0, accB = 0;
#pragma omp simd reduction(+ : accR, accG, accB)
  for (Index j = j0; j < j1; ++j) {
    const Real dx = sx[j] - xi, dy = sy[j] - yi, dz = sz[j] - zi;
    Real g = pointKernel(dx, dy, dz, nxi, nyi, nzi, snx[j], sny[j], snz[j]);
    if constexpr (Moments) g += momentTerm(dx, dy, dz, nxi, nyi, nzi, snx[j], sny[j], snz[j], m, j);
    accR += g * wr[j];
    accG += g * wg[j];
    accB += g * wb[j];
  }
  out[0] = accR;
  out[1] = accG;
  out[2] = accB;
}

// Returns sum_{j in [j0, j1)} g_ij w_c[j] for c = r, g, b into out[3], where
// g_ij is pointKernel for receiver (x, n) (with the moment rule's term when
// the sources have moments). The receiver itself may lie in the
// range: its zero distance contributes 0 (kCoincidentSquaredDistance).
template <typename Real>
inline void p2pGather(Real xi, Real yi, Real zi, Real nxi, Real nyi, Real nzi,
                      const PointCloud<Real>& s, const SourceWeights<Real>& w, Index j0, Index j1,
                      Real out[3]) {
  if (s.hasMoments()) {
    p2pGatherRule<true>(xi, yi, zi, nxi, nyi, nzi, s, w, j0, j1, out);
  } else {
    p2pGatherRule<false>(xi, yi, zi, nxi, nyi, nzi, s, w, j0, j1, out);
  }
}

// The gathers of kGatherRows receivers (rows i[0..3] of `t`) from one
// range at once: each source's data is loaded once for the four. On the
// box methods' short ranges (a node's list) this was a fifth faster than
// four calls of p2pGather (README, "Fast methods"); on the direct method's
// ranges of kSourceBlock sources it gains nothing, so direct keeps
// p2pGather. Since session 17 a list of several ranges is packed into one
// run per tile of 8 rows or more (methods/fmm_passes.hpp, gatherRanges),
// and there too p2pGather4 is the faster: mlfmm's P2P at N = 1e6 took
// 4.60 s on scene A against 5.80 s one row at a time, 0.276 s on B against
// 0.296 s (quiet machine, one run each, a build with a switch not kept).
// out[k][c]: receiver k's sum for channel c, the same terms as p2pGather's,
// summed in a vector order of their own.
constexpr int kGatherRows = 4;

template <bool Moments, typename Real>
inline void p2pGather4Rule(const PointCloud<Real>& t, const Index i[kGatherRows], const PointCloud<Real>& s,
                           const SourceWeights<Real>& w, Index j0, Index j1, Real out[kGatherRows][3]) {
  const MomentArrays<Real> m(s);  // read only when Moments
  const Real* __restrict sx = s.x.data();
  const Real* __restrict sy = s.y.data();
  const Real* __restrict sz = s.z.data();
  const Real* __restrict snx = s.nx.data();
  const Real* __restrict sny = s.ny.data();
  const Real* __restrict snz = s.nz.data();
  const Real* __restrict wr = w.r.data();
  const Real* __restrict wg = w.g.data();
  const Real* __restrict wb = w.b.data();
  Real px[kGatherRows], py[kGatherRows], pz[kGatherRows], qx[kGatherRows], qy[kGatherRows], qz[kGatherRows];
  for (int k = 0; k < kGatherRows; ++k) {
    const auto u = static_cast<size_t>(i[k]);
    px[k] = t.x[u], py[k] = t.y[u], pz[k] = t.z[u], qx[k] = t.nx[u], qy[k] = t.ny[u], qz[k] = t.nz[u];
  }
  Real r0 = 0, g0 = 0, b0 = 0, r1 = 0, g1 = 0, b1 = 0, r2 = 0, g2 = 0, b2 = 0, r3 = 0, g3 = 0, b3 = 0;
#pragma omp simd reduction(+ : r0, g0, b0, r1, g1, b1, r2, g2, b2, r3, g3, b3)
  for (Index j = j0; j < j1; ++j) {
    Real k0 = pointKernel(sx[j] - px[0], sy[j] - py[0], sz[j] - pz[0], qx[0], qy[0], qz[0], snx[j], sny[j], snz[j]);
    Real k1 = pointKernel(sx[j] - px[1], sy[j] - py[1], sz[j] - pz[1], qx[1], qy[1], qz[1], snx[j], sny[j], snz[j]);
    Real k2 = pointKernel(sx[j] - px[2], sy[j] - py[2], sz[j] - pz[2], qx[2], qy[2], qz[2], snx[j], sny[j], snz[j]);
    Real k3 = pointKernel(sx[j] - px[3], sy[j] - py[3], sz[j] - pz[3], qx[3], qy[3], qz[3], snx[j], sny[j], snz[j]);
    if constexpr (Moments) {
      k0 += momentTerm(sx[j] - px[0], sy[j] - py[0], sz[j] - pz[0], qx[0], qy[0], qz[0], snx[j], sny[j], snz[j], m, j);
      k1 += momentTerm(sx[j] - px[1], sy[j] - py[1], sz[j] - pz[1], qx[1], qy[1], qz[1], snx[j], sny[j], snz[j], m, j);
      k2 += momentTerm(sx[j] - px[2], sy[j] - py[2], sz[j] - pz[2], qx[2], qy[2], qz[2], snx[j], sny[j], snz[j], m, j);
      k3 += momentTerm(sx[j] - px[3], sy[j] - py[3], sz[j] - pz[3], qx[3], qy[3], qz[3], snx[j], sny[j], snz[j], m, j);
    }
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

template <typename Real>
inline void p2pGather4(const PointCloud<Real>& t, const Index i[kGatherRows], const PointCloud<Real>& s,
                       const SourceWeights<Real>& w, Index j0, Index j1, Real out[kGatherRows][3]) {
  if (s.hasMoments()) {
    p2pGather4Rule<true>(t, i, s, w, j0, j1, out);
  } else {
    p2pGather4Rule<false>(t, i, s, w, j0, j1, out);
  }
}

}  // namespace radfmm
