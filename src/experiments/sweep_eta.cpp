// The time a sweep has left, from its measured times (sweep_eta.hpp).

#include "experiments/sweep_eta.hpp"

#include <fmt/format.h>

#include <cmath>

#include "methods/form_factor_rule.hpp"
#include "methods/method_descriptor.hpp"

namespace radfmm {

namespace {

// The exponent in N of a reference's time: the reference method's (direct's
// O(N^2) sum, its solves' iterations aside).
double referenceExponent() {
  for (const auto& m : methodDescriptors()) {
    if (m.reference) return m.expectedExponent;
  }
  return 2.0;
}

}  // namespace

std::string referencesKey(const RunConfig& c, const ExperimentSpec& spec) {
  const bool iterated = c.n <= spec.directMaxN, converged = c.n <= spec.convergedMaxN;
  if (!iterated && !converged) return "";
  const FormFactorOptions& f = c.method.formFactor;
  return fmt::format("{}/{}/{}/{}/{}/{}/{}{}", c.scene, c.n, iterated ? c.iterations : 0,
                     converged ? "converged" : "", formFactorRuleName(f.rule), f.threshold,
                     f.nearTol, momentBase(f) ? "/far-moment" : "");
}

void SweepEta::ran(const RunConfig& c, double wallSeconds, double roundSeconds,
                   double referenceSeconds) {
  runs_.push_back({&c, wallSeconds});
  wallDone_ += wallSeconds;
  timingDone_ += roundSeconds;
  // Only the first configuration of its references measured them; the
  // others found them in hand
  const std::string key = referencesKey(c, spec_);
  if (!key.empty() && inHand_.insert(key).second) references_.push_back({&c, referenceSeconds});
}

const SweepEta::Measured* SweepEta::nearest(const std::vector<Measured>& measured, long n,
                                            const std::string& method) {
  const Measured* best = nullptr;
  double bestDistance = INFINITY;
  for (const auto& m : measured) {
    if (!method.empty() && m.config->method.method != method) continue;
    const double distance = std::abs(std::log(static_cast<double>(n) / m.config->n));
    if (distance < bestDistance) {
      best = &m;
      bestDistance = distance;
    }
  }
  return best;
}

double SweepEta::expectedRun(const RunConfig& c) const {
  const Measured* d = nearest(runs_, c.n, c.method.method);
  if (d == nullptr) d = nearest(runs_, c.n, "");
  if (d == nullptr) return 0.0;
  const double b = methodDescriptor(c.method.method).expectedExponent;
  return d->seconds * std::pow(static_cast<double>(c.n) / d->config->n, b);
}

double SweepEta::expectedReferences(long n) const {
  const Measured* d = nearest(references_, n, "");
  if (d == nullptr) return 0.0;
  return d->seconds * std::pow(static_cast<double>(n) / d->config->n, referenceExponent());
}

double SweepEta::secondsLeft(const RunConfig& current,
                             const std::vector<const RunConfig*>& pending) const {
  double runs = expectedRun(current), references = 0.0;
  std::set<std::string> got = inHand_;
  got.insert(referencesKey(current, spec_));
  for (const RunConfig* c : pending) {
    runs += expectedRun(*c);
    const std::string key = referencesKey(*c, spec_);
    if (!key.empty() && got.insert(key).second) references += expectedReferences(c->n);
  }
  // Later rounds repeat the setup and the timed applies only
  const double later =
      wallDone_ > 0.0 ? (rounds_ - 1) * (timingDone_ + runs * timingDone_ / wallDone_) : 0.0;
  return runs + references + later;
}

}  // namespace radfmm
