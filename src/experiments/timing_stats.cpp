#include "experiments/timing_stats.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <numeric>
#include <random>
#include <stdexcept>

#include "analysis/power_law.hpp"

namespace radfmm {

Quartiles quartiles(std::vector<double> v) {
  if (v.empty()) throw std::invalid_argument("quartiles: no values");
  std::sort(v.begin(), v.end());
  const auto at = [&](double q) {
    const double h = q * static_cast<double>(v.size() - 1);
    const auto lo = static_cast<size_t>(std::floor(h));
    const size_t hi = std::min(lo + 1, v.size() - 1);
    return v[lo] + (h - static_cast<double>(lo)) * (v[hi] - v[lo]);
  };
  return {at(0.25), at(0.5), at(0.75)};
}

LoadSample sampleLoad() {
  std::ifstream in("/proc/loadavg");
  double l1 = NAN, l5 = 0, l15 = 0;
  int running = 0, total = 0;
  char slash = 0;
  if (!(in >> l1 >> l5 >> l15 >> running >> slash >> total)) return {NAN, 0};
  return {l1, running};
}

double otherRunnable(const std::vector<LoadSample>& samples) {
  double sum = 0.0;
  int count = 0;
  for (const auto& s : samples) {
    if (s.runnable <= 0) continue;  // unreadable
    sum += s.runnable - 1;
    ++count;
  }
  return count > 0 ? sum / count : 0.0;
}

bool loaded(const std::vector<LoadSample>& samples, int cores, double ownTasks) {
  return otherRunnable(samples) - ownTasks > kLoadedFraction * cores;
}

CombinedTiming combineRounds(const std::vector<std::vector<double>>& rounds) {
  if (rounds.empty()) throw std::invalid_argument("combineRounds: no rounds");
  CombinedTiming c;
  c.rounds = static_cast<int>(rounds.size());
  std::vector<double> pooled, medians;
  for (const auto& r : rounds) {
    if (r.empty()) throw std::invalid_argument("combineRounds: a round with no applies");
    pooled.insert(pooled.end(), r.begin(), r.end());
    medians.push_back(quartiles(r).median);
  }
  c.applies = static_cast<int>(pooled.size());
  c.pooled = quartiles(pooled);
  c.median = c.rounds == 1 ? c.pooled.median : quartiles(medians).median;
  const auto [lo, hi] = std::minmax_element(medians.begin(), medians.end());
  c.lo = std::min(*lo, c.pooled.q1);
  c.hi = std::max(*hi, c.pooled.q3);
  double within = logMedianError(c.pooled.q1, c.pooled.q3, c.applies);
  if (std::isnan(within)) within = kMinLogError;
  double between = 0.0;
  if (c.rounds >= 2) {
    double mean = 0.0;
    for (double m : medians) mean += std::log(m);
    mean /= c.rounds;
    double ss = 0.0;
    for (double m : medians) ss += (std::log(m) - mean) * (std::log(m) - mean);
    between = std::sqrt(ss / (c.rounds - 1) / c.rounds) * (c.rounds >= 3 ? 1.2 : 1.0);
  }
  c.logError = std::max({kMinLogError, within, between});
  return c;
}

std::vector<size_t> roundOrder(size_t count, int round) {
  std::vector<size_t> order(count);
  std::iota(order.begin(), order.end(), size_t{0});
  if (round == 2) {
    std::reverse(order.begin(), order.end());
  } else if (round >= 3) {
    std::mt19937 random(static_cast<unsigned>(round));
    std::shuffle(order.begin(), order.end(), random);
  }
  return order;
}

}  // namespace radfmm
