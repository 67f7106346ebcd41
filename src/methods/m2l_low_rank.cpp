#include "methods/m2l_low_rank.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/QR>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

namespace radfmm {
namespace {

// A thin SVD, by divide and conquer where it reproduces a (Eigen 3.4's
// BDCSVD does not always: a planar M2L key at order 3, 27 x 27 with paired
// and zero singular values, came back with |a - U S V^T|_F = 1.2e-3 |a|_F),
// else by Jacobi rotations. The check costs one product, a fraction of the
// SVD's own.
struct Svd {
  Eigen::MatrixXd u, v;
  Eigen::VectorXd s;
  bool fellBack = false;  // Jacobi's
  // tolerance: the truncation's; the check is a tenth of it, at most 1e-11
  // (far above double's rounding of a product of this size, 1e-14-ish)
  Svd(const Eigen::MatrixXd& a, double tolerance) {
    const Eigen::BDCSVD<Eigen::MatrixXd> fast(a, Eigen::ComputeThinU | Eigen::ComputeThinV);
    u = fast.matrixU(), v = fast.matrixV(), s = fast.singularValues();
    const double check = std::min(1e-11, 0.1 * tolerance);
    if ((a - u * s.asDiagonal() * v.transpose()).norm() <= check * a.norm()) return;
    const Eigen::JacobiSVD<Eigen::MatrixXd> sure(a, Eigen::ComputeThinU | Eigen::ComputeThinV);
    u = sure.matrixU(), v = sure.matrixV(), s = sure.singularValues();
    fellBack = true;
  }
  const Eigen::VectorXd& singularValues() const { return s; }
  const Eigen::MatrixXd& matrixU() const { return u; }
  const Eigen::MatrixXd& matrixV() const { return v; }
};

// Keeps s_i > tolerance s_0 of B = U S V^T; L = basis U_r S_r.
void truncate(const Eigen::MatrixXd& basis, const Svd& svd, double tolerance, LowRank& out) {
  const Eigen::VectorXd& s = svd.singularValues();
  Eigen::Index rank = 0;
  while (rank < s.size() && s[rank] > tolerance * s[0]) ++rank;
  out.left = basis * (svd.matrixU().leftCols(rank) * s.head(rank).asDiagonal());
  out.right = svd.matrixV().leftCols(rank).transpose();
}

// B = Q^T K (l x n, l small) truncated from the eigenpairs of its Gram
// matrix, B B^T = U S^2 U^T (l x l): L = Q U_r, R = U_r^T B, the product
// Q U_r S_r V_r^T that B's SVD gives, without the SVD (its
// bidiagonalisation of the wide B was half of scene B's M2L setup at 1e6,
// 1.3 of 2.6 thread-seconds). The computed Gram matrix and its eigenvalues
// are off from the exact ones by at most about (n + l) eps |B|_F^2 (the
// products' rounding and the solver's backward error), so the cut on them
// is lowered by twice that, kGramRounding (n + l) |B|_F^2: every discarded
// eigenvalue of the exact B B^T is then below tol^2 s_0^2, and
// |B - U_r U_r^T B|_2 <= tol s_0 as with the SVD's cut. The lowering is
// 1e-3 of the cut at tol = kGramTolerance (the default) and |B|_F^2 ~
// 1.5 s_0^2, but 7% at 1e-6 (a rank or two more): below kGramTolerance, the
// SVD. Returns sqrt of the largest eigenvalue, s_0.
constexpr double kGramTolerance = 1e-5;
constexpr double kGramRounding = 2.0 * std::numeric_limits<double>::epsilon();

double truncateByGram(const Eigen::MatrixXd& q, const Eigen::MatrixXd& b, double tolerance,
                      LowRank& out) {
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(b * b.transpose());
  const Eigen::VectorXd& lambda = eig.eigenvalues();  // ascending
  const Eigen::Index l = lambda.size();
  const double rounding = kGramRounding * static_cast<double>(b.cols() + l) * b.squaredNorm();
  const double top = std::max(lambda[l - 1], 0.0), floor = tolerance * tolerance * top - rounding;
  Eigen::Index rank = 0;
  while (rank < l && lambda[l - 1 - rank] > floor) ++rank;
  const Eigen::MatrixXd u = eig.eigenvectors().rightCols(rank).rowwise().reverse();  // s descending
  out.left = q * u;
  out.right = u.transpose() * b;
  return std::sqrt(top);
}

// |K - Q B|_F for B = Q^T K and Q orthonormal: sqrt(|K|_F^2 - |B|_F^2),
// which costs no product. The difference's rounding is below
// kNormMargin |K|_F^2: each squared norm sums up to 375^2 terms in four
// lanes or more (2 packets of SSE2 doubles; 4e-12 relative at most), and
// B's own rounding and Q's departure from orthonormality add about m eps
// (1e-13). Where that margin could change the test against `threshold`,
// the product itself decides. At the default tolerance the margin is
// 0.4 |K|_F^2 / s_0^2 of threshold^2, so the product still decides many
// accepted sketches: the saving is mostly in the rejected ones.
constexpr double kNormMargin = 1e-11;

double sketchResidual(const Eigen::MatrixXd& k, double normK2, const Eigen::MatrixXd& q,
                      const Eigen::MatrixXd& b, double threshold) {
  const double difference = normK2 - b.squaredNorm(), margin = kNormMargin * normK2;
  const double t2 = threshold * threshold;
  if (difference + margin < t2 || difference - margin > t2) {
    return std::sqrt(std::max(difference, 0.0));
  }
  return (k - q * b).norm();
}

// A lower bound on s_0(B): the Rayleigh quotient of B B^T (l x l) after a
// few power steps (any vector's quotient is below the largest eigenvalue),
// so that the residual check is never looser than with the exact s_0.
double largestSingularValueBelow(const Eigen::MatrixXd& b) {
  const Eigen::MatrixXd gram = b * b.transpose();
  Eigen::VectorXd v = Eigen::VectorXd::Ones(gram.rows());
  double quotient = 0.0;
  for (int step = 0; step < 20; ++step) {
    const double norm = v.norm();
    if (!(norm > 0.0)) return 0.0;
    v /= norm;
    const Eigen::VectorXd w = gram * v;
    quotient = v.dot(w);
    v = w;
  }
  return std::sqrt(std::max(quotient, 0.0));
}

}  // namespace

LowRank lowRank(const Eigen::MatrixXd& k, double tolerance, std::uint64_t seed, Eigen::Index firstSamples) {
  const Eigen::Index m = k.rows(), n = k.cols(), full = std::min(m, n);
  std::mt19937_64 random(seed);
  Eigen::MatrixXd signs(n, 0);
  LowRank out;
  const double normK2 = k.squaredNorm();
  // Samples doubled while below half of full: beyond, the full SVD costs
  // about as much as the sketch and its checks
  for (Eigen::Index l = std::min(std::max<Eigen::Index>(firstSamples, 1), full); 2 * l <= full; l *= 2) {
    // The new columns of W only: the earlier draws are kept
    const Eigen::Index old = signs.cols();
    signs.conservativeResize(n, l);
    for (Eigen::Index c = old; c < l; ++c) {
      for (Eigen::Index r = 0; r < n; ++r) signs(r, c) = (random() >> 63) ? 1.0 : -1.0;
    }
    const Eigen::HouseholderQR<Eigen::MatrixXd> qr(k * signs);
    const Eigen::MatrixXd q = qr.householderQ() * Eigen::MatrixXd::Identity(m, l);
    const Eigen::MatrixXd b = q.transpose() * k;
    const double threshold = 0.5 * tolerance * largestSingularValueBelow(b);
    // Frobenius: bounds the spectral norm
    const double residual = sketchResidual(k, normK2, q, b, threshold);
    if (!(residual <= threshold)) continue;
    out.samples = l;
    if (tolerance >= kGramTolerance) {
      const double s0 = truncateByGram(q, b, tolerance, out);
      out.residual = s0 > 0.0 ? residual / s0 : 0.0;
      return out;
    }
    const Svd svd(b, tolerance);
    out.jacobi = svd.fellBack;
    truncate(q, svd, tolerance, out);
    out.residual = residual / svd.singularValues()[0];
    return out;
  }
  const Svd svd(k, tolerance);
  truncate(Eigen::MatrixXd::Identity(m, m), svd, tolerance, out);
  out.jacobi = svd.fellBack;
  out.samples = full;
  return out;
}

}  // namespace radfmm
