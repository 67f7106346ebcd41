#pragma once
// RESULTS/NAME/summary.csv: one row per configuration of an experiment,
// built from its results files, with the configuration, the measured setup
// and median time per iteration, the errors and the provenance. The figures
// and tables of the report are made from these files only.
//
// A direct configuration above the experiment's direct_max_n is not run: its
// time per iteration is extrapolated as t0 (N / N0)^2 from the largest
// measured direct run of the same scene, precision and threads, and marked
// extrapolated = 1 (never mixed silently with measurements); its quartiles
// are scaled the same way, and its interval also holds the extrapolation's
// error: the measured direct runs' exponent b +- h (their upper half of
// sizes, at least three) may differ from 2 by |b - 2| + h, so
// ln(N / N0) (|b - 2| + h) is added in quadrature to the log half-width.
//
// Times (experiments/timing_stats.hpp): timed_applies applies were timed in
// all, over timing_rounds rounds, each after a warm-up apply; apply_median_s is
// the median of the rounds' medians (one round: of the applies), apply_q1_s
// and apply_q3_s the pooled applies' interquartile range, [apply_lo_s,
// apply_hi_s] the reported interval (95% for where a repeat run's median
// falls, from the between-round spread pooled over the summary's runs of
// the scene and method: experiments/repeat_interval.hpp) and apply_log_se
// the standard error of the log time that the exponent fits weigh by (the
// same pooled estimate where it is the larger). apply_drift_sd: the drift
// between runs that floors the interval (run_drift.hpp; empty: none was
// given), apply_drift_from the commit of the two runs it was learnt from. setup_s is the median over the
// rounds. load1_before/after is
// the 1-minute load average around the configuration, other_runnable the
// mean count of other work's runnable tasks between its applies;
// remeasured = 1: the applies were timed again because other work held
// more than half the cores; loaded = 1: it still did the second time.
// Errors: max_abs, mean_abs, rel_l2 against error_reference ("direct":
// the direct method in double after the same iterations, end to end;
// "sampled-apply": one apply on sampled receivers, a different quantity);
// conv_*: both solved to conv_tol (the update size), up to converged_max_n.
// cpu: the CPU that ran it (provenance); other_cpu = 1 when that is not
// the CPU of most of the summary's runs (shards on different machines: its
// times do not compare), and an extrapolated direct time comes only from a
// direct run on the CPU of the other runs at its N; shard: "I/N" when a
// shard of a sharded run (or MPI rank I of N) ran it.
// direct_sum = 1: the box method's cost model chose K = 1, so it ran the
// direct sum (methods/box_count_rule.hpp).

#include <filesystem>
#include <string>
#include <vector>

#include "experiments/experiment_file.hpp"
#include "experiments/run_drift.hpp"

namespace radfmm {

// The columns after the configuration's, in order.
const std::vector<std::string>& resultColumns();

// The header of every summary.csv.
const char* summaryHeader();

void writeSummary(const ExperimentSpec& spec, const std::vector<RunConfig>& configs,
                  const std::filesystem::path& runs, const std::filesystem::path& out,
                  const RunDrift& drift = {});

}  // namespace radfmm
