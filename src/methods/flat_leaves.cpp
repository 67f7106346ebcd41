#include "methods/flat_leaves.hpp"

#include <algorithm>
#include <cmath>

#include "kernel/cube_axes.hpp"

namespace radfmm {

namespace {

// Point a of (a_u, a_v, a_k): a = (a_x p + a_y) p + a_z
int pointOf(int k, int p, int au, int av, int ak) {
  int c[3];
  c[otherAxis(k, 0)] = au, c[otherAxis(k, 1)] = av, c[k] = ak;
  return (c[0] * p + c[1]) * p + c[2];
}

}  // namespace

Index FlatLeaves::count() const {
  return static_cast<Index>(std::count_if(axis.begin(), axis.end(), [](signed char a) { return a >= 0; }));
}

template <typename Real>
FlatLeaves flatLeaves(const BoxTree& tree, const PlanarNodes& planar, const Real* x, const Real* y, const Real* z) {
  FlatLeaves out;
  const auto nodes = static_cast<size_t>(tree.nodes());
  out.axis.assign(nodes, -1);
  out.xi.assign(nodes, 0.0);
  if (planar.empty()) return out;
  const Real* coords[3] = {x, y, z};
  for (size_t u = 0; u < nodes; ++u) {
    if (!planar.planar[u] || !tree.isLeaf(static_cast<int>(u))) continue;
    const auto begin = static_cast<size_t>(tree.patchBegin[u]), end = static_cast<size_t>(tree.patchEnd[u]);
    const double inv = 1.0 / tree.halfWidth[u];
    // xi_k as leafWeights computes it, in double
    const auto xiOf = [&](int k, size_t i) {
      return std::clamp((static_cast<double>(coords[k][i]) - tree.centre[u][k]) * inv, -1.0, 1.0);
    };
    for (int k = 0; k < 3; ++k) {
      const double first = xiOf(k, begin);
      bool shared = true;
      for (auto i = begin + 1; shared && i < end; ++i) shared = std::abs(xiOf(k, i) - first) <= kFlatTolerance;
      if (!shared) continue;
      out.axis[u] = static_cast<signed char>(k);
      out.xi[u] = first;
      break;
    }
  }
  return out;
}

template <typename Real>
void flatRowWeights(const ChebyshevBasis& basis, int k, const Real xi[3], const Real* m, Real* out) {
  const int p = basis.order(), u = otherAxis(k, 0), v = otherAxis(k, 1);
  Real w[2][kMaxChebyshevOrder], d[2][kMaxChebyshevOrder], dd[2][kMaxChebyshevOrder];
  if (!m) {
    basis.weights(xi[u], w[0]);
    basis.weights(xi[v], w[1]);
    for (int au = 0; au < p; ++au) {
      for (int av = 0; av < p; ++av) out[au * p + av] = w[0][au] * w[1][av];
    }
    return;
  }
  basis.weightsAndDerivatives(xi[u], w[0], d[0], dd[0]);
  basis.weightsAndDerivatives(xi[v], w[1], d[1], dd[1]);
  const Real muu = m[packedMomentIndex(u, u)], mvv = m[packedMomentIndex(v, v)],
             muv = m[packedMomentIndex(u, v)];
  const Real mkk = m[packedMomentIndex(k, k)], muk = m[packedMomentIndex(u, k)],
             mvk = m[packedMomentIndex(v, k)];
  const int q = p * p;
  for (int au = 0; au < p; ++au) {
    for (int av = 0; av < p; ++av) {
      const Real wu = w[0][au], du = d[0][au], ddu = dd[0][au], wv = w[1][av], dv = d[1][av], ddv = dd[1][av];
      const int e = au * p + av;
      out[e] = wu * wv + muu * ddu * wv + mvv * wu * ddv + 2 * muv * du * dv;
      out[q + e] = mkk * wu * wv;
      out[2 * q + e] = 2 * (muk * du * wv + mvk * wu * dv);
    }
  }
}

template <typename Real>
void expandFlat(const ChebyshevBasis& basis, int k, double xik, bool moments,
                const Eigen::Ref<const Eigen::Matrix<Real, Eigen::Dynamic, Eigen::Dynamic>>& sums,
                Eigen::Ref<Eigen::Matrix<Real, Eigen::Dynamic, Eigen::Dynamic>> out) {
  const int p = basis.order(), q = p * p;
  // w_k, d_k, dd_k at the shared xi_k
  Real f[3][kMaxChebyshevOrder];
  basis.weightsAndDerivatives(static_cast<Real>(xik), f[0], f[1], f[2]);
  const Real *w = f[0], *d = f[1], *dd = f[2];
  for (Index c = 0; c < out.cols(); ++c) {
    for (int au = 0; au < p; ++au) {
      for (int av = 0; av < p; ++av) {
        const int e = au * p + av;
        const Real a = sums(e, c), b = moments ? sums(q + e, c) : Real(0), cc = moments ? sums(2 * q + e, c) : Real(0);
        for (int ak = 0; ak < p; ++ak) out(pointOf(k, p, au, av, ak), c) = a * w[ak] + b * dd[ak] + cc * d[ak];
      }
    }
  }
}

template <typename Real>
void contractFlat(const ChebyshevBasis& basis, int k, double xik,
                  const Eigen::Ref<const Eigen::Matrix<Real, Eigen::Dynamic, Eigen::Dynamic>>& local,
                  Eigen::Ref<Eigen::Matrix<Real, Eigen::Dynamic, Eigen::Dynamic>> out) {
  const int p = basis.order();
  Real w[kMaxChebyshevOrder];
  basis.weights(static_cast<Real>(xik), w);
  for (Index c = 0; c < local.cols(); ++c) {
    for (int au = 0; au < p; ++au) {
      for (int av = 0; av < p; ++av) {
        Real s = 0;
        for (int ak = 0; ak < p; ++ak) s += w[ak] * local(pointOf(k, p, au, av, ak), c);
        out(au * p + av, c) = s;
      }
    }
  }
}

template FlatLeaves flatLeaves(const BoxTree&, const PlanarNodes&, const float*, const float*, const float*);
template FlatLeaves flatLeaves(const BoxTree&, const PlanarNodes&, const double*, const double*, const double*);
template void flatRowWeights(const ChebyshevBasis&, int, const float[3], const float*, float*);
template void flatRowWeights(const ChebyshevBasis&, int, const double[3], const double*, double*);
template void expandFlat(const ChebyshevBasis&, int, double, bool,
                         const Eigen::Ref<const Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic>>&,
                         Eigen::Ref<Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic>>);
template void expandFlat(const ChebyshevBasis&, int, double, bool,
                         const Eigen::Ref<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic>>&,
                         Eigen::Ref<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic>>);
template void contractFlat(const ChebyshevBasis&, int, double,
                           const Eigen::Ref<const Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic>>&,
                           Eigen::Ref<Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic>>);
template void contractFlat(const ChebyshevBasis&, int, double,
                           const Eigen::Ref<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic>>&,
                           Eigen::Ref<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic>>);

}  // namespace radfmm
