#pragma once
// What a referee needs of a measured time: the median of repeated applies
// with its interquartile range, and whether other work held the machine's
// cores while it was measured.
//
// The interval is the interquartile range (25th to 75th percentile, linear
// interpolation between order statistics), not a bootstrap: with 5 to 10
// applies a bootstrap of the median only resamples the same few values, and
// the quartiles need no seed.
//
// The load: /proc/loadavg's 1-minute average is recorded before and after
// each configuration, but it lags by a minute and counts the runner's own
// threads, so the decision uses the instantaneous count of runnable tasks
// (its fourth field, "running/total"), sampled between applies while this
// runner's worker threads sleep: the runnable tasks other than the sampling
// thread are other work. A configuration is loaded when, averaged over its
// samples, other work held more than half the cores (kLoadedFraction).

#include <string>
#include <vector>

namespace radfmm {

struct Quartiles {
  double q1 = 0.0, median = 0.0, q3 = 0.0;
};

// Quartiles of v (not empty); type-7 quantiles (linear between order statistics).
Quartiles quartiles(std::vector<double> v);

struct LoadSample {
  double load1 = 0.0;  // 1-minute load average
  int runnable = 0;    // tasks runnable now, this one included
};

// /proc/loadavg now; {NaN, 0} where it cannot be read (not Linux).
LoadSample sampleLoad();

// Other work's share of the cores above which a measurement is "loaded".
inline constexpr double kLoadedFraction = 0.5;

// Runnable tasks other than the sampling thread, averaged over the samples.
double otherRunnable(const std::vector<LoadSample>& samples);

// True when other work held more than kLoadedFraction of `cores` on average.
bool loaded(const std::vector<LoadSample>& samples, int cores);

// Least number of timed applies after the warm-up.
inline constexpr int kTimedAppliesFull = 5;
inline constexpr int kTimedAppliesQuick = 3;

}  // namespace radfmm
