#include "surfaces/fit.hpp"

#include <Eigen/SVD>
#include <limits>
#include <stdexcept>

#include "kernel/form_factor.hpp"

namespace radfmm {

Eigen::MatrixXd formFactorMatrix(const Surface& receivers, const Surface& sources) {
  const Index m = receivers.size();
  const Index p = sources.size();
  Eigen::MatrixXd f(m, p);
  for (Index j = 0; j < p; ++j) {
    const Vec3 cj = sources.centre.row(j).transpose();
    const Vec3 nj = sources.normal.row(j).transpose();
    for (Index i = 0; i < m; ++i) {
      const Vec3 ci = receivers.centre.row(i).transpose();
      const Vec3 ni = receivers.normal.row(i).transpose();
      f(i, j) = pointFormFactor(ci.data(), ni.data(), cj.data(), nj.data(), sources.area(j));
    }
  }
  return f;
}

Eigen::MatrixXd regularisedPseudoInverse(const Eigen::MatrixXd& a, double cutoff, FitStats& stats) {
  if (!(cutoff >= 0.0)) throw std::invalid_argument("regularisedPseudoInverse: cutoff < 0");
  stats = FitStats{};
  stats.rows = a.rows();
  stats.cols = a.cols();
  Eigen::MatrixXd pinv = Eigen::MatrixXd::Zero(a.cols(), a.rows());
  if (a.size() == 0) {
    stats.conditionNumber = std::numeric_limits<double>::infinity();
    return pinv;
  }

  // Thin SVD by divide and conquer (BDCSVD): measured 1.5-2x as fast as
  // JacobiSVD on the fits, one thread (320 x 80: 1.7-2.1 vs 3.1-4.1 ms;
  // 960 x 80: 2.7-3.1 vs 5.1-6.8 ms), singular values equal to 1e-14 of
  // sigma_max. Its small singular
  // values are accurate only to about eps * sigma_max, which the cutoff
  // (far above eps) discards anyway.
  const Eigen::BDCSVD<Eigen::MatrixXd> svd(a, Eigen::ComputeThinU | Eigen::ComputeThinV);
  const Eigen::VectorXd& sigma = svd.singularValues();  // descending, >= 0
  stats.sigmaMax = sigma(0);
  const double sigmaMin = sigma(sigma.size() - 1);
  stats.conditionNumber =
      sigmaMin > 0.0 ? stats.sigmaMax / sigmaMin : std::numeric_limits<double>::infinity();

  // Keep sigma_k >= cutoff * sigma_max (and > 0), pinv = V_r diag(1/sigma_r) U_r^T
  const double threshold = cutoff * stats.sigmaMax;
  Index rank = 0;
  while (rank < sigma.size() && sigma(rank) > 0.0 && sigma(rank) >= threshold) ++rank;
  stats.rank = rank;
  if (rank == 0) return pinv;
  stats.keptConditionNumber = stats.sigmaMax / sigma(rank - 1);
  pinv.noalias() = svd.matrixV().leftCols(rank) * sigma.head(rank).cwiseInverse().asDiagonal() *
                   svd.matrixU().leftCols(rank).transpose();
  return pinv;
}

}  // namespace radfmm
