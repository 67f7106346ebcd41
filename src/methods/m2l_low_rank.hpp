#pragma once
// A truncated factorisation K ~ L R (L: m x r, R: r x n) of one M2L
// operator (methods/m2l_per_offset.hpp) to a relative tolerance, by a
// randomised range finder (Halko, Martinsson & Tropp 2011, algorithms 4.1
// and 5.1) checked against K itself:
//
//   Y = K W (W: n x l random signs), Q = an orthonormal basis of Y,
//   E = K - Q Q^T K, l doubled from 64 (firstSamples) until |E|_F <= tol s_0 / 2,
//   B = Q^T K = U S V^T (l x n, small), kept where s_i > tol s_0,
//   L = Q U_r S_r, R = V_r^T
//
// so |K - L R|_2 <= |E|_F + s_r+1(B) <= 1.5 tol s_0 (s_0 of B, which
// approximates K's largest singular value from below; the check uses a
// lower bound on it). For tol >= 1e-5 (the default), U and S come from the eigenpairs of
// B B^T instead, L = Q U_r, R = U_r^T B (the same product, at a tenth of the
// SVD's cost; its cut lowered by the Gram matrix's rounding, so that the
// bound stands), and |E|_F from |K|_F^2 - |B|_F^2 where its rounding cannot
// change the test (m2l_low_rank.cpp). Most of scene B's M2L keys at order 5 (K 375 x 375)
// have rank ~41-45 at 1e-7: l = 64 samples cost ~7 ms against a full SVD's
// 55 ms (1 thread); the nearest keys (rank 120-150) reach the full SVD
// (when 2 l would exceed min(m, n): the same bound, exactly).

#include <Eigen/Core>

#include <cstdint>

namespace radfmm {

struct LowRank {
  Eigen::MatrixXd left;   // m x r: Q U_r S_r (the SVD's), or Q U_r (the Gram path's, orthonormal)
  Eigen::MatrixXd right;  // r x n: V_r^T, or U_r^T B = S_r V_r^T
  Eigen::Index samples = 0;  // columns of the final sketch (min(m, n): the full SVD)
  // |K - Q Q^T K|_F / s_0 of the accepted sketch (0 for the full SVD); from
  // the squared norms' difference, only to about 3e-6 |K|_F / s_0
  double residual = 0.0;
  bool jacobi = false;       // the SVD fell back to Jacobi's (m2l_low_rank.cpp)
};

// tolerance in (0, 1); seed fixes the random signs, so that a key's
// factorisation does not depend on which thread makes it.
// firstSamples: the first sketch's columns (doubled from there); the
// default suits 3P x 3P keys at order 5.
constexpr Eigen::Index kFirstSamples = 64;  // rank ~45 at 1e-7 on the keys of order 5 (note9)
LowRank lowRank(const Eigen::MatrixXd& k, double tolerance, std::uint64_t seed,
                Eigen::Index firstSamples = kFirstSamples);

}  // namespace radfmm
