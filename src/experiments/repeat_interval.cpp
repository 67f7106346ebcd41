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
  double sumSquares = 0.0;
  for (double m : roundMedians) sumSquares += (std::log(m) - mean) * (std::log(m) - mean);
  const int dof = static_cast<int>(roundMedians.size()) - 1;
  normalisedVariances_.push_back(sumSquares / dof / chiSquareMedianOverDof(dof));
  dof_ += dof;
  // The median's share of them (the header): 0.37 at 1, half from 2
  effectiveDof_ += dof == 1 ? kMedianEfficiencyOneDof : 0.5 * dof;
}

double PooledRoundSpread::sd() const {
  if (dof_ < kMinPooledDof) return 0.0;
  std::vector<double> v = normalisedVariances_;
  const size_t mid = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(mid), v.end());
  double median = v[mid];
  if (v.size() % 2 == 0) {
    median = 0.5 * (median + *std::max_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(mid)));
  }
  return std::sqrt(median);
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
