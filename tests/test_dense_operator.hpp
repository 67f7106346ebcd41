#pragma once
// Test operators for the solvers: y = F x with an explicit matrix, and a
// row-stochastic F (a closed scene), so that exact answers come from a dense
// LU solve.

#include <cstdlib>
#include <utility>

#include "methods/gather_operator.hpp"

namespace radfmm {

// y = F x with an explicit #N by #N matrix F.
class DenseOperator final : public GatherOperator {
 public:
  explicit DenseOperator(Eigen::MatrixXd f) : f_(std::move(f)) {}
  std::string name() const override { return "dense"; }
  void apply(const RgbField& x, RgbField& y) override { y = f_ * x; }
  std::vector<StageTime> lastApplyStages() const override { return {{"dense", 0.0}}; }
  std::size_t setupBytes() const override { return 0; }
  nlohmann::json parameters() const override { return nlohmann::json::object(); }

 private:
  Eigen::MatrixXd f_;
};

// An #N by #N F with zero diagonal and every row summing to rowSum (1: a
// closed scene), entries uniform before scaling (fixed seed).
inline Eigen::MatrixXd stochastic(Index n, double rowSum) {
  std::srand(7);
  Eigen::MatrixXd f = (Eigen::MatrixXd::Random(n, n).array() + 1.0).matrix();
  f.diagonal().setZero();
  for (Index i = 0; i < n; ++i) f.row(i) *= rowSum / f.row(i).sum();
  return f;
}

}  // namespace radfmm
