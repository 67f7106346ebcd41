#pragma once
// Timing exponents: t = c N^b fitted by least squares on log t against
// log N, with a 95% confidence interval for b from Student's t, and the
// verdict of the interval against an expected exponent.
//
// Weighted: each point's weight is 1 / s^2, s the standard error of its
// log-median, estimated from the measured interquartile range (for a
// normal spread sigma = IQR / 1.349, and the median of n values has a
// standard error of about 1.253 sigma / sqrt(n)), floored at kMinLogError
// so that a point timed at the clock's resolution does not take all the
// weight. The interval's scale is the larger of the spreads' and the
// weighted residuals' (chi^2 / (points - 2), when above 1): a power law
// that does not hold (a jump of K) widens it, as it should, and residuals
// that scatter less than the measured spreads by luck do not narrow it.

#include <string>
#include <vector>

namespace radfmm {

struct PowerLawFit {
  double exponent = 0.0;   // b
  double halfWidth95 = 0.0;  // b +- this is the 95% interval (inf with 2 points)
  double prefactor = 0.0;  // c
  int points = 0;
  double chi2 = 0.0;  // sum of the weighted squared residuals (points - 2 degrees of freedom)
};

// Floor of a point's standard error in log t (1%).
inline constexpr double kMinLogError = 0.01;

// x: N, y: t, both > 0, at least 2 points. logError: the standard error of
// each log y (empty: unweighted); an unknown one (NaN) counts as the
// series' largest known error, so the least-known point never weighs most
// (all unknown: unweighted).
PowerLawFit fitPowerLaw(const std::vector<double>& x, const std::vector<double>& y,
                        const std::vector<double>& logError = {});

// The standard error of log(median) from the quartiles of n timed values
// (see above), at least kMinLogError; NaN (unknown) when n < 2 or the
// quartiles are missing.
double logMedianError(double q1, double q3, int n);

// Two-sided 97.5% quantile of Student's t with `dof` degrees of freedom.
double studentT975(int dof);

// The fit range of a series of sizes sorted ascending: the first index of
// the upper half, taking at least kMinFitPoints (all when there are fewer).
inline constexpr int kMinFitPoints = 6;
size_t fitRangeStart(size_t sizes);

// Interval full width above which an exponent that the interval does not
// rule out is "undecided".
inline constexpr double kDecidedWidth = 0.2;

// The 95% quantile of chi^2 with `dof` degrees of freedom (Wilson and
// Hilferty's cube-root approximation: within 1% from 3 degrees of freedom,
// 3% at 1).
double chiSquare95(int dof);

// The median of chi^2 / dof with `dof` degrees of freedom, by the same
// approximation, (1 - 2 / (9 dof))^3: 0.702 at 2 (exactly ln 2 = 0.693),
// within 1.4% from 2 degrees of freedom and 3.5% at 1.
double chiSquareMedianOverDof(int dof);

// True when the weighted residuals reject a single power law at 5%: their
// chi^2 exceeds chiSquare95(points - 2). Meaningful only where the log
// errors are calibrated (a summary's apply_log_se: the between-round
// spread pooled over the series, experiments/repeat_interval.hpp); a jump
// of K or a change of regime inside the range does this.
bool powerLawRejected(const PowerLawFit& fit);

// "steeper" / "shallower" when the 95% interval lies above / below
// `expected`; else "curved" when the weighted residuals reject a single
// power law (the series has no one exponent over the range: its local
// exponents say where it bends); else "consistent" when the interval is at
// most kDecidedWidth wide and has at least kMinFitPoints points, and
// "undecided" otherwise.
std::string verdict(const PowerLawFit& fit, double expected);

}  // namespace radfmm
