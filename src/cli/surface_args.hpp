#pragma once
// The proxy and check surface options (method.md, section 3) that `solve`
// and `render` share: --proxies, --checks, --s-proxy, --s-check, --r-proxy,
// --r-check, --radius, by their CLI names, with the seed's defaults.

#include <CLI/CLI.hpp>
#include <string>

#include "surfaces/surface_options.hpp"

namespace radfmm::cli {

struct SurfaceArgs {
  long proxies = SurfaceOptions{}.proxies;
  long checks = SurfaceOptions{}.checks;
  std::string sProxy = strategyName(SurfaceOptions{}.sProxy);
  std::string sCheck = strategyName(SurfaceOptions{}.sCheck);
  std::string rProxy = strategyName(SurfaceOptions{}.rProxy);
  std::string rCheck = strategyName(SurfaceOptions{}.rCheck);
  double radius = SurfaceOptions{}.radius;
};

// Registers the options on `cmd` in option group `group`.
void addSurfaceOptions(CLI::App* cmd, SurfaceArgs& args, const char* group);

// Parsed and validated; bad names or values are InputErrors naming the option.
SurfaceOptions toSurfaceOptions(const SurfaceArgs& args);

}  // namespace radfmm::cli
