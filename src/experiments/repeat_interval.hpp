#pragma once
// The interval a summary reports for a configuration's time: where another
// run of the same sweep on the same machine should put its median, with 95%
// confidence (a prediction interval for a repeat, not a confidence interval
// for this run's own median).
//
// Why: the same configuration timed again minutes later moves by 5-15%,
// while its own applies agree to 2% (timing_stats.hpp). A configuration has
// only a few rounds (3 in the scaling sweep), so its own between-round spread
// is an estimate on 2 degrees of freedom: reported per configuration, the
// range of three round medians holds a fourth run's median only half the
// time (86 of 208 at fdbc43a). The drift is a property of the machine and of
// how long a configuration runs, not of the configuration, so the spread is
// pooled over the summary's configurations of one scene and method (tens of
// degrees of freedom).
//
// The pool is robust: the median over configurations of each one's variance
// of its log round medians (normalised by the median of chi^2 / dof, so that
// for a normal spread it estimates the same variance), not the mean. One
// round disturbed by other work (a round median twice the others) gives its
// configuration a variance a hundred times the typical one; the mean then
// takes it for every configuration (at 9d75839 one scene and method pooled
// sd 0.146 where the median of the 32 configurations gives 0.015), while the
// configuration's median time, a median over its rounds, hardly moved. The
// disturbed configuration itself keeps its own, larger error
// (CombinedTiming::logError includes its own between-round spread). The
// median estimates the common variance of configurations that share one;
// where the spread differs between configurations (longer runs drift
// more), it is the typical configuration's, and the drift floor below holds
// the shift between runs. A median of variances is less efficient than
// their mean: for 2 degrees of freedom per configuration (3 rounds) its
// asymptotic relative efficiency is (ln 2)^2 = 0.48, for 1 (2 rounds)
// 0.37, so Student's t takes that share of the pooled degrees of freedom
// (tDof: half of 2 per configuration, 0.37 of 1; a simulation of normal
// spreads gives 95.5-97.6% coverage with it at 8-32 pooled degrees).
//
// A configuration's standard error of its log median is then the larger of
// its own (CombinedTiming::logError) and the pooled one,
// kMedianOverMean * sd / sqrt(rounds); a repeat's median differs from this
// one's by the error of both, so the interval is
// median * exp(+-q * sqrt(2) * se), q the two-sided 95% quantile of
// Student's t at tDof (the spread is an estimate: at 4-32 degrees of
// freedom t's quantile is 2.78-2.04, not the normal's 1.96), the normal's
// when there is no pool.
//
// That interval sees only the drift inside one run. Where a past pair of
// runs measured the drift between runs (run_drift.hpp, sd on the log scale),
// the half-width is at least 1.96 * sqrt(2) * sd: two runs each that far
// from where repeats put them. logError stays the run's own estimate, which
// the exponent fits weigh by.

#include <algorithm>
#include <nlohmann/json.hpp>
#include <vector>

namespace radfmm {

// A two-sided 95% normal quantile, for a configuration's own error alone
// (no pooled spread): its within-round part has many applies behind it.
inline constexpr double kRepeatZ = 1.96;
// Below this many degrees of freedom a pooled spread is not trusted: the
// configuration's own error is used alone.
inline constexpr int kMinPooledDof = 8;
// The standard error of a median over that of a mean, for a normal spread
// and a few values (the factor combineRounds uses for three or more rounds).
inline constexpr double kMedianOverMean = 1.2;
// The asymptotic relative efficiency of the median of chi^2_1 variances
// against their mean, 4 m / (pi e^m) = 0.37, m = 0.455 the median of
// chi^2_1 (2 rounds per configuration; the header). It is 0.48 at 2
// degrees of freedom, 0.53 at 3 and tends to 2 / pi: half is safe from 2.
inline constexpr double kMedianEfficiencyOneDof = 0.37;

// The between-round spread of the log round medians, pooled over
// configurations by the median of their variances.
class PooledRoundSpread {
 public:
  // One configuration's round medians (seconds); fewer than 2 add nothing,
  // nor do medians that are not positive and finite (a failed timer; their
  // log would turn the pool into NaN).
  void add(const std::vector<double>& roundMedians);
  // The degrees of freedom added (rounds - 1 per configuration).
  int dof() const { return dof_; }
  // The degrees of freedom of the pooled sd for Student's t: the median's
  // efficiency times dof() (above), at least 1.
  int tDof() const { return std::max(1, static_cast<int>(effectiveDof_)); }
  // The pooled standard deviation of one round's log median; 0 when fewer
  // than kMinPooledDof degrees of freedom were added.
  double sd() const;

 private:
  // Each configuration's variance of its log round medians over the median
  // of chi^2 / dof at its degrees of freedom.
  std::vector<double> normalisedVariances_;
  int dof_ = 0;
  double effectiveDof_ = 0.0;
};

struct RepeatInterval {
  double lo = 0.0, hi = 0.0, logError = 0.0;
};

// The interval of a median measured over `rounds` rounds with its own
// log standard error `ownLogError`, given the pooled spread's sd and its
// degrees of freedom (the t quantile's; pooledSd 0: no pool), and the drift
// between runs (driftLogSd 0: none known).
RepeatInterval repeatInterval(double median, double ownLogError, int rounds, double pooledSd,
                              int pooledDof, double driftLogSd = 0.0);

// Each round's median apply time of a run's result JSON ("rounds" array of
// {"apply_seconds": [...]}); empty when it has no rounds.
std::vector<double> roundMedians(const nlohmann::json& result);

}  // namespace radfmm
