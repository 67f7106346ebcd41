#include "experiments/timing_stats.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <stdexcept>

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

bool loaded(const std::vector<LoadSample>& samples, int cores) {
  return otherRunnable(samples) > kLoadedFraction * cores;
}

}  // namespace radfmm
