#include "experiments/run_config.hpp"

#include <fmt/format.h>

#include <cstdint>

#include "methods/method_descriptor.hpp"

namespace radfmm {

nlohmann::json toJson(const RunConfig& c) {
  const std::string& m = c.method.method;
  nlohmann::json j = {{"scene", c.scene},
                      {"n", c.n},
                      {"method", m},
                      {"precision", precisionName(c.method.precision)},
                      {"iterations", c.iterations},
                      {"threads", c.threads},
                      {"form_factor", formFactorRuleName(c.method.formFactor.rule)}};
  if (c.method.formFactor.rule == FormFactorRule::Polygon) {
    // threshold 0: the tolerance rule (issue 15), whose tolerance is then part
    // of the configuration
    j["polygon_threshold"] = c.method.formFactor.threshold;
    if (!(c.method.formFactor.threshold > 0.0)) j["near_tol"] = c.method.formFactor.nearTol;
    // Only when not the default, so that the point rule's keys stay those of
    // the runs made before the option
    if (momentBase(c.method.formFactor)) j["far_rule"] = farRuleName(c.method.formFactor.farRule);
  }
  if (m == "mlfmm") {
    // Its own parameters (experiment_file.hpp: leaf_size, order, theta,
    // mixed_tol, m2l; m2l_tol where per offset)
    const MlfmmOptions& o = c.method.mlfmm;
    j["leaf_size"] = o.leafSize;
    j["order"] = o.order;
    j["theta"] = o.theta;
    j["mixed_tol"] = o.mixedTolerance;
    j["m2l"] = m2lModeName(o);
    if (o.m2lPerOffsetMinEntries > 0) j["m2l_tol"] = o.m2lRankTolerance;
    // Where there is a band: how it is summed (runs of before, summed, had no key)
    if (hasBandEdge(c.method.formFactor)) j["band"] = bandModelName(o.band);
  }
  const MethodDescriptor& d = methodDescriptor(m);
  if (!d.boxes) return j;
  const BoxMethodOptions& b = c.method.box;
  j["boxes"] = b.boxes;
  j["proxies"] = b.surfaces.proxies;
  j["checks"] = b.surfaces.checks;
  j["radius"] = b.surfaces.radius;
  j["fit_cutoff"] = b.fitCutoff;
  if (d.sExpansion) {
    j["s_proxy"] = strategyName(b.surfaces.sProxy);
    j["s_check"] = strategyName(b.surfaces.sCheck);
  }
  if (d.rExpansion) {
    j["r_proxy"] = strategyName(b.surfaces.rProxy);
    j["r_check"] = strategyName(b.surfaces.rCheck);
  }
  return j;
}

std::string configKey(const RunConfig& config) {
  // FNV-1a, 64 bit: stable across builds and machines, unlike std::hash.
  std::uint64_t h = 14695981039346656037ull;
  for (unsigned char ch : toJson(config).dump()) {
    h ^= ch;
    h *= 1099511628211ull;
  }
  return fmt::format("{:016x}", h);
}

std::string configLabel(const RunConfig& c) {
  std::string label = fmt::format("{} N={} {}", c.scene, c.n, c.method.method);
  if (methodDescriptor(c.method.method).boxes) {
    const BoxMethodOptions& b = c.method.box;
    label += fmt::format(" P={} M={} K={}", b.surfaces.proxies, b.surfaces.checks,
                         b.boxes == 0 ? std::string("auto") : std::to_string(b.boxes));
  }
  if (c.method.method == "mlfmm") {
    const MlfmmOptions& o = c.method.mlfmm;
    label += fmt::format(" leaf={} p={} theta={} tol={} m2l={}", o.leafSize, o.order, o.theta, o.mixedTolerance,
                         m2lModeName(o));
    if (o.m2lPerOffsetMinEntries > 0) label += fmt::format(" m2l-tol={}", o.m2lRankTolerance);
    if (hasBandEdge(c.method.formFactor)) label += fmt::format(" band={}", bandModelName(o.band));
  }
  if (c.method.formFactor.rule == FormFactorRule::Polygon) {
    label += c.method.formFactor.threshold > 0.0
                 ? fmt::format(" polygon<{}", c.method.formFactor.threshold)
                 : fmt::format(" polygon tol={}", c.method.formFactor.nearTol);
    if (momentBase(c.method.formFactor)) label += " far=moment";
  }
  if (c.threads > 0) label += fmt::format(" threads={}", c.threads);
  return label;
}

}  // namespace radfmm
