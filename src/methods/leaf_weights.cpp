#include "methods/leaf_weights.hpp"

#include "kernel/cube_axes.hpp"

namespace radfmm {

namespace {

// One axis' 1-D weights and derivatives of every row: w(m)[r]
template <typename Real>
struct AxisWeights {
  Real *w, *d, *dd;
  Index n;
  const Real* wAt(int m) const { return w + m * n; }
  const Real* dAt(int m) const { return d + m * n; }
  const Real* ddAt(int m) const { return dd + m * n; }
};

}  // namespace

template <typename Real>
void leafRowWeights(const ChebyshevBasis& basis, const LeafRows<Real>& rows, int flatAxis,
                    std::vector<Real>& scratch, LeafWeightMatrix<Real>& out) {
  const int p = basis.order(), q = p * p;
  const Index n = rows.rows();
  const bool moments = rows.moments;
  const auto block = static_cast<size_t>(p * n);
  scratch.resize(9 * block + (moments ? 3 * static_cast<size_t>(n) : 0));
  AxisWeights<Real> ax[3];
  for (int k = 0; k < 3; ++k) {
    Real* base = scratch.data() + 3 * static_cast<size_t>(k) * block;
    ax[k] = {base, base + block, base + 2 * block, n};
    // The shared coordinate's weights are expandFlat's and contractFlat's
    if (k == flatAxis) continue;
    basis.weightsOfPoints(rows.xi[static_cast<size_t>(k)].data(), n, n, ax[k].w,
                          moments ? ax[k].d : nullptr, moments ? ax[k].dd : nullptr);
  }
  const auto m = [&](int i, int j) {
    return rows.m[static_cast<size_t>(packedMomentIndex(i, j))].data();
  };
  if (flatAxis >= 0) {
    const int k = flatAxis, u = otherAxis(k, 0), v = otherAxis(k, 1);
    const Real* __restrict muu = m(u, u), * __restrict mvv = m(v, v), * __restrict muv = m(u, v);
    const Real* __restrict mkk = m(k, k), * __restrict muk = m(u, k), * __restrict mvk = m(v, k);
    out.resize(n, moments ? 3 * q : q);
    for (int au = 0; au < p; ++au) {
      for (int av = 0; av < p; ++av) {
        const int e = au * p + av;
        const Real* __restrict wu = ax[u].wAt(au);
        const Real* __restrict wv = ax[v].wAt(av);
        Real* __restrict a = out.col(e).data();
        if (!moments) {
#pragma omp simd
          for (Index r = 0; r < n; ++r) a[r] = wu[r] * wv[r];
          continue;
        }
        const Real* __restrict du = ax[u].dAt(au);
        const Real* __restrict ddu = ax[u].ddAt(au);
        const Real* __restrict dv = ax[v].dAt(av);
        const Real* __restrict ddv = ax[v].ddAt(av);
        Real* __restrict b = out.col(q + e).data();
        Real* __restrict c = out.col(2 * q + e).data();
#pragma omp simd
        for (Index r = 0; r < n; ++r) {
          a[r] = wu[r] * wv[r] + muu[r] * ddu[r] * wv[r] + mvv[r] * wu[r] * ddv[r] +
                 2 * muv[r] * du[r] * dv[r];
          b[r] = mkk[r] * wu[r] * wv[r];
          c[r] = 2 * (muk[r] * du[r] * wv[r] + mvk[r] * wu[r] * dv[r]);
        }
      }
    }
    return;
  }
  out.resize(n, basis.points());
  const Real* __restrict m0 = m(0, 0), * __restrict m1 = m(0, 1), * __restrict m2 = m(0, 2);
  const Real* __restrict m3 = m(1, 1), * __restrict m4 = m(1, 2), * __restrict m5 = m(2, 2);
  // With moments: cubeWeights' (ax, ay) factors a, b, c, per row
  Real* __restrict fa = moments ? scratch.data() + 9 * block : nullptr;
  Real* __restrict fb = moments ? fa + n : nullptr;
  Real* __restrict fc = moments ? fb + n : nullptr;
  for (int i = 0; i < p; ++i) {
    for (int j = 0; j < p; ++j) {
      const Real* __restrict wx = ax[0].wAt(i);
      const Real* __restrict wy = ax[1].wAt(j);
      if (!moments) {
        for (int l = 0; l < p; ++l) {
          const Real* __restrict wz = ax[2].wAt(l);
          Real* __restrict o = out.col((i * p + j) * p + l).data();
#pragma omp simd
          for (Index r = 0; r < n; ++r) o[r] = wx[r] * wy[r] * wz[r];
        }
        continue;
      }
      const Real* __restrict dx = ax[0].dAt(i);
      const Real* __restrict ddx = ax[0].ddAt(i);
      const Real* __restrict dy = ax[1].dAt(j);
      const Real* __restrict ddy = ax[1].ddAt(j);
#pragma omp simd
      for (Index r = 0; r < n; ++r) {
        fa[r] = wx[r] * wy[r] + m0[r] * ddx[r] * wy[r] + m3[r] * wx[r] * ddy[r] +
                2 * m1[r] * dx[r] * dy[r];
        fb[r] = m5[r] * wx[r] * wy[r];
        fc[r] = 2 * (m2[r] * dx[r] * wy[r] + m4[r] * wx[r] * dy[r]);
      }
      for (int l = 0; l < p; ++l) {
        const Real* __restrict wz = ax[2].wAt(l);
        const Real* __restrict dz = ax[2].dAt(l);
        const Real* __restrict ddz = ax[2].ddAt(l);
        Real* __restrict o = out.col((i * p + j) * p + l).data();
#pragma omp simd
        for (Index r = 0; r < n; ++r) o[r] = fa[r] * wz[r] + fb[r] * ddz[r] + fc[r] * dz[r];
      }
    }
  }
}

template void leafRowWeights(const ChebyshevBasis&, const LeafRows<float>&, int,
                             std::vector<float>&, LeafWeightMatrix<float>&);
template void leafRowWeights(const ChebyshevBasis&, const LeafRows<double>&, int,
                             std::vector<double>&, LeafWeightMatrix<double>&);

}  // namespace radfmm
