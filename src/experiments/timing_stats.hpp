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

// True when other work held more than kLoadedFraction of `cores` on average;
// `ownTasks` runnable tasks are this job's own (its other MPI ranks on this
// machine, one per rank and thread) and do not count as other work.
bool loaded(const std::vector<LoadSample>& samples, int cores, double ownTasks = 0.0);

// Least number of timed applies after the warm-up.
inline constexpr int kTimedAppliesFull = 5;
inline constexpr int kTimedAppliesQuick = 3;

// Timing rounds. Applies timed back to back agree to about 2%, but the same
// configuration measured again minutes or hours later moves by about 15%
// (results/scaling_rerun against results/scaling, one binary, a quiet
// machine): the machine's state drifts on the scale of minutes, and a sweep
// that runs its sizes in ascending order turns that drift into a bias of the
// fitted exponents. So an experiment can time every configuration in
// several rounds, each round a pass over the whole sweep in its own order
// (roundOrder), with a fresh setup: the drift becomes a spread that each
// configuration's interval shows, instead of a slope.
//
// A configuration's reported time is the median of its rounds' medians; its
// interval [lo, hi] is the range of those medians widened to hold the pooled
// applies' interquartile range; logError is the standard error of its log
// time, the larger of the within-round estimate (logMedianError of the pooled
// quartiles) and the between-round one, sd(log round medians) / sqrt(rounds)
// (times 1.2 for three or more rounds: a median's standard error over a mean's
// for a normal spread), floored at 1%. (A summary reports, in place of
// [lo, hi], the repeat interval of the spread pooled over its runs:
// experiments/repeat_interval.hpp.)
struct CombinedTiming {
  double median = 0.0, lo = 0.0, hi = 0.0, logError = 0.0;
  Quartiles pooled;  // of every timed apply of every round
  int rounds = 0, applies = 0;
};

// rounds: each round's timed applies (at least one round, none empty).
CombinedTiming combineRounds(const std::vector<std::vector<double>>& rounds);

// The order in which round `round` (1-based) visits `count` items: round 1
// as given, round 2 reversed, later rounds a shuffle fixed by the round's
// number (the same on every run, so a sweep can be repeated).
std::vector<size_t> roundOrder(size_t count, int round);

}  // namespace radfmm
