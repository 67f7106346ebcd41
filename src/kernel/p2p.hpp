#pragma once
// P2P: the direct gather of Eq. (2) from a range of sources to one receiver,
// three colour channels at once. The inner loop is the hot loop of the whole
// project (the direct method, every near field); it vectorises with
// `omp simd` over sources on structure-of-arrays data.

#include "kernel/form_factor.hpp"
#include "kernel/point_cloud.hpp"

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

// Returns sum_{j in [j0, j1)} g_ij w_c[j] for c = r, g, b into out[3], where
// g_ij is pointKernel for receiver (x, n). The receiver itself may lie in the
// range: its zero distance contributes 0 (kCoincidentSquaredDistance).
template <typename Real>
inline void p2pGather(Real xi, Real yi, Real zi, Real nxi, Real nyi, Real nzi,
                      const PointCloud<Real>& s, const SourceWeights<Real>& w, Index j0, Index j1,
                      Real out[3]) {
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
    const Real g = pointKernel(sx[j] - xi, sy[j] - yi, sz[j] - zi, nxi, nyi, nzi, snx[j], sny[j],
                               snz[j]);
    accR += g * wr[j];
    accG += g * wg[j];
    accB += g * wb[j];
  }
  out[0] = accR;
  out[1] = accG;
  out[2] = accB;
}

}  // namespace radfmm
