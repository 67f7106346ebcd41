#include "surfaces/surface_options.hpp"

#include <fmt/format.h>

#include <array>
#include <cmath>
#include <utility>

#include "core/error.hpp"

namespace radfmm {

namespace {

// One table per enum, in enum order, so that parse and strategyName cannot
// disagree.
constexpr std::array kSProxyNames = {std::pair{SProxyStrategy::Icosa, "icosa"},
                                     std::pair{SProxyStrategy::Subset, "subset"}};
constexpr std::array kSCheckNames = {std::pair{SCheckStrategy::Icosa, "icosa"},
                                     std::pair{SCheckStrategy::IcosaXyz, "icosa-xyz"}};
constexpr std::array kRProxyNames = {std::pair{RProxyStrategy::Icosa, "icosa"}};
constexpr std::array kRCheckNames = {std::pair{RCheckStrategy::Icosa, "icosa"},
                                     std::pair{RCheckStrategy::Subset, "subset"}};

template <typename Enum, std::size_t N>
Enum parseName(const std::array<std::pair<Enum, const char*>, N>& table, const std::string& name,
               const char* option) {
  std::string choices;
  for (const auto& [value, text] : table) {
    if (name == text) return value;
    choices += choices.empty() ? text : fmt::format(", {}", text);
  }
  throw InputError(fmt::format("{}: '{}' is not one of {}", option, name, choices));
}

template <typename Enum, std::size_t N>
const char* nameOf(const std::array<std::pair<Enum, const char*>, N>& table, Enum value) {
  for (const auto& [v, text] : table) {
    if (v == value) return text;
  }
  return "unknown";
}

}  // namespace

SProxyStrategy parseSProxy(const std::string& name) {
  return parseName(kSProxyNames, name, "--s-proxy");
}
SCheckStrategy parseSCheck(const std::string& name) {
  return parseName(kSCheckNames, name, "--s-check");
}
RProxyStrategy parseRProxy(const std::string& name) {
  return parseName(kRProxyNames, name, "--r-proxy");
}
RCheckStrategy parseRCheck(const std::string& name) {
  return parseName(kRCheckNames, name, "--r-check");
}

const char* strategyName(SProxyStrategy strategy) { return nameOf(kSProxyNames, strategy); }
const char* strategyName(SCheckStrategy strategy) { return nameOf(kSCheckNames, strategy); }
const char* strategyName(RProxyStrategy strategy) { return nameOf(kRProxyNames, strategy); }
const char* strategyName(RCheckStrategy strategy) { return nameOf(kRCheckNames, strategy); }

void validate(const SurfaceOptions& options) {
  if (options.proxies < 1) {
    throw InputError(fmt::format("--proxies: {} is not a positive count", options.proxies));
  }
  if (options.checks < 1) {
    throw InputError(fmt::format("--checks: {} is not a positive count", options.checks));
  }
  if (!std::isfinite(options.radius) || options.radius <= 0.0) {
    throw InputError(fmt::format(
        "--radius: {} is not a positive finite multiple of the box half-width", options.radius));
  }
  // Below the outer radius sqrt(3) h the surfaces cut through the box, among
  // its own patches: no expansion holds there (issue 7 measures the ratio 1).
  if (options.radius < kOuterRadiusOverHalfWidth) {
    throw InputError(fmt::format(
        "--radius: {} half-widths is inside the box (its corners are at sqrt(3) = {:.4f}); "
        "the surfaces around a box must enclose it",
        options.radius, kOuterRadiusOverHalfWidth));
  }
}

}  // namespace radfmm
