#include "analysis/energy_checks.hpp"

#include <cmath>

#include "core/error.hpp"
#include "solver/jacobi.hpp"

namespace radfmm {

Eigen::VectorXd rowSums(GatherOperator& op, Index n) {
  RgbField y;
  op.apply(RgbField::Ones(n, 3), y);
  return y.col(0);
}

FurnaceResult furnace(GatherOperator& op, const Patches& patches, double rho, int iterations) {
  if (!(rho > 0.0 && rho < 1.0)) throw InputError("--rho must be in (0, 1)");
  if (iterations < 1) throw InputError("--iterations must be >= 1");
  Patches uniform = patches;
  uniform.rho.setConstant(rho);
  uniform.emission.setOnes();
  FurnaceResult out;
  out.rho = rho;
  out.iterations = iterations;
  for (int m = 0; m <= iterations; ++m) out.expected += std::pow(rho, m);
  out.radiosity = solveJacobi(op, uniform, {.iterations = iterations}).radiosity.col(0);
  out.reflectedError = (out.radiosity.array() - out.expected).abs() / (out.expected - 1.0);
  return out;
}

}  // namespace radfmm
