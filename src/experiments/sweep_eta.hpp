#pragma once
// The time a sweep has left, for the runner's progress lines (runner.cpp),
// from the times measured so far in the same sweep, never from counts of
// configurations: each configuration's wall time, and the time its direct
// references took before it (computed, read from the store or waited for),
// which its wall time does not hold.
//
// A configuration's run is expected to take the measured run of the same
// method nearest in log N, scaled by (N / N0)^b with the method's expected
// exponent (methods/method_descriptor.hpp); with no run of that method yet,
// the nearest run of any method. Its references take nothing when an
// earlier configuration got the same ones (they are kept in memory or in the
// results store), else the measured references nearest in log N, scaled by
// the reference method's exponent. Later timing rounds repeat each
// configuration's setup and timed applies, not its solves or references.

#include <set>
#include <string>
#include <vector>

#include "experiments/experiment_file.hpp"

namespace radfmm {

// What names the direct references configuration c is compared with: its
// scene, N, iterations (up to direct_max_n), whether it has a converged
// reference (up to converged_max_n) and its form factor. Empty when it has
// none.
std::string referencesKey(const RunConfig& c, const ExperimentSpec& spec);

class SweepEta {
 public:
  // `spec` must outlive this estimate; `rounds` timing rounds in all.
  SweepEta(const ExperimentSpec& spec, int rounds) : spec_(spec), rounds_(rounds) {}

  // Configuration c (which must outlive this estimate) ran its first round
  // in `wallSeconds`, `roundSeconds` of which a later round repeats, after
  // `referenceSeconds` getting its references.
  void ran(const RunConfig& c, double wallSeconds, double roundSeconds, double referenceSeconds);

  // No run measured yet: no estimate.
  bool empty() const { return runs_.empty(); }

  // Seconds left: round 1 of `current`, whose references are in hand, and of
  // `pending`, whose references are got as they come, then the later rounds
  // of every configuration.
  double secondsLeft(const RunConfig& current, const std::vector<const RunConfig*>& pending) const;

 private:
  struct Measured {
    const RunConfig* config;
    double seconds;
  };
  // The entry nearest n in log N, of `method` (empty: of any); null if none.
  static const Measured* nearest(const std::vector<Measured>& measured, long n,
                                 const std::string& method);
  double expectedRun(const RunConfig& c) const;
  double expectedReferences(long n) const;

  const ExperimentSpec& spec_;
  int rounds_;
  std::vector<Measured> runs_;        // round 1's wall times
  std::vector<Measured> references_;  // the times of references got first for a configuration
  std::set<std::string> inHand_;      // referencesKey of every configuration run
  double wallDone_ = 0.0, timingDone_ = 0.0;  // of round 1, and the share a later round repeats
};

}  // namespace radfmm
