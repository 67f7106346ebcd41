#include "experiments/repeat_interval.hpp"

#include <algorithm>
#include <cmath>

#include "analysis/power_law.hpp"
#include "experiments/timing_stats.hpp"

namespace radfmm {

void PooledRoundSpread::add(const std::vector<double>& roundMedians) {
  if (roundMedians.size() < 2) return;
  for (double m : roundMedians) {
    if (!(m > 0.0) || !std::isfinite(m)) return;
  }
  double mean = 0.0;
  for (double m : roundMedians) mean += std::log(m);
  mean /= static_cast<double>(roundMedians.size());
  for (double m : roundMedians) sumSquares_ += (std::log(m) - mean) * (std::log(m) - mean);
  dof_ += static_cast<int>(roundMedians.size()) - 1;
}

double PooledRoundSpread::sd() const {
  return dof_ >= kMinPooledDof ? std::sqrt(sumSquares_ / dof_) : 0.0;
}

RepeatInterval repeatInterval(double median, double ownLogError, int rounds, double pooledSd,
                              int pooledDof, double driftLogSd) {
  const double pooled =
      rounds >= 1 ? pooledSd / std::sqrt(static_cast<double>(rounds)) * (rounds >= 3 ? kMedianOverMean : 1.0)
                  : 0.0;
  RepeatInterval r;
  r.logError = std::max(ownLogError, pooled);
  const double q = pooledSd > 0.0 ? studentT975(pooledDof) : kRepeatZ;
  const double half =
      std::max(q * std::sqrt(2.0) * r.logError, kRepeatZ * std::sqrt(2.0) * driftLogSd);
  r.lo = median * std::exp(-half);
  r.hi = median * std::exp(half);
  return r;
}

std::vector<double> roundMedians(const nlohmann::json& result) {
  std::vector<double> medians;
  if (!result.contains("rounds")) return medians;
  for (const auto& r : result["rounds"]) {
    medians.push_back(quartiles(r["apply_seconds"].get<std::vector<double>>()).median);
  }
  return medians;
}

}  // namespace radfmm
