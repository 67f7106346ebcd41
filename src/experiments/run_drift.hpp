#pragma once
// The drift between two runs of one sweep, learnt from a past comparison of
// two runs (experiments/reproducibility.sh's RESULTS/reproducibility/
// summary.csv), so that a summary's repeat intervals can hold what one run
// cannot see of itself (issue 14).
//
// Why: a run's interval comes from its own rounds' spread, pooled over its
// sizes (repeat_interval.hpp). That spread is the drift within the run's
// half hour. Two runs on one commit half an hour apart also differ by a
// shift of their own: at 704efff on the quiet machine the second run's
// medians sat inside the first's intervals 208 of 208 times, but the first's
// inside the second's only 188 times. The second run was quiet, so its
// intervals were narrow (half-width about 13%), while 19 of its 20 misses
// were 11-34% slower than the first run. Nothing inside one run measures
// that shift. A past pair of runs does.
//
// The drift is the standard deviation of one run's log median about where
// repeats put it: the two runs' log ratio r of a configuration has variance
// 2 sd^2, so sd = sqrt(mean(r^2) / 2) over the comparison's configurations.
// Using mean(r^2) and not the variance of r keeps a whole-sweep shift (the
// mean log ratio, +0.038 at 704efff) inside the drift. The summary then
// never reports a narrower interval than that drift allows
// (repeatInterval's driftLogSd). Its fits do not use it: a shift common to
// a run's sizes moves no exponent.
//
// The calibration is out of sample: a summary uses the comparison of an
// earlier pair of runs, and the next make reproducibility checks it on a
// new pair, then replaces the comparison for the pair after that.

#include <filesystem>
#include <string>

namespace radfmm {

struct RunDrift {
  double logSd = 0.0;      // 0: no drift known
  int configurations = 0;  // log ratios it was estimated from
  std::string source;      // the comparison file
  std::string commit;      // the compared runs' commit (commit.txt beside it), if recorded
};

// Fewer compared configurations than this, and the file is refused: the
// estimate would be too rough to widen anything by.
inline constexpr int kMinDriftConfigurations = 20;

// Reads a comparison summary.csv (column log_ratio, one row per
// configuration measured in both runs). InputError naming the file (and
// line) when it is missing, has no log_ratio column, holds a value that is
// not a finite number, or has fewer than kMinDriftConfigurations rows.
RunDrift readRunDrift(const std::filesystem::path& comparison);

}  // namespace radfmm
