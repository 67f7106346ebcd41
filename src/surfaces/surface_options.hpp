#pragma once
// The user's choice of proxy and check surfaces (method.md, section 3): one
// strategy per surface, the counts P and M, and the radius of the surfaces
// placed around a box. The CLI options are named after the fields
// (--s-proxy, --s-check, --r-proxy, --r-check, --proxies, --checks, --radius).

#include <string>

#include "core/types.hpp"
#include "surfaces/surface.hpp"

namespace radfmm {

// The seed's S-check and R-proxy radius, "an inner radius equal to three
// times the outer radius of the box", with the outer radius sqrt(3) h
// (method.md, section 3, Conventions); in units of the half-width h.
inline constexpr double kOuterRadiusOverHalfWidth = 1.7320508075688772;  // sqrt(3)
inline constexpr double kSeedSurfaceRadius = 3.0 * kOuterRadiusOverHalfWidth;
// exafmm-t and PVFMM put their outer surfaces (upward check, downward
// equivalent) at 2.95 h, inside the nearest far box, which starts at 3 h
// (method.md, section 6).
inline constexpr double kFmmSurfaceRadius = 2.95;

struct SurfaceOptions {
  SProxyStrategy sProxy = SProxyStrategy::Subset;  // the seed's choices are the defaults
  SCheckStrategy sCheck = SCheckStrategy::IcosaXyz;
  RProxyStrategy rProxy = RProxyStrategy::Icosa;
  RCheckStrategy rCheck = RCheckStrategy::Subset;
  Index proxies = 80;  // P, triangles (the seed's usual count)
  Index checks = 320;  // M, triangles, about 4P (the seed's usual count)
  // Of the surfaces around a box (S-check, R-proxy): the distance of their
  // triangle centres from the box centre, in units of h.
  double radius = kSeedSurfaceRadius;
};

// CLI names to strategies; an unknown name is an InputError naming the option,
// e.g. "--s-proxy: 'x' is not one of icosa, subset".
SProxyStrategy parseSProxy(const std::string& name);  // --s-proxy: icosa | subset
SCheckStrategy parseSCheck(const std::string& name);  // --s-check: icosa | icosa-xyz
RProxyStrategy parseRProxy(const std::string& name);  // --r-proxy: icosa
RCheckStrategy parseRCheck(const std::string& name);  // --r-check: icosa | subset

// Strategies to their CLI names (the inverse of the parsers).
const char* strategyName(SProxyStrategy strategy);
const char* strategyName(SCheckStrategy strategy);
const char* strategyName(RProxyStrategy strategy);
const char* strategyName(RCheckStrategy strategy);

// InputError naming the option for P < 1 (--proxies), M < 1 (--checks), or a
// radius that is not finite or not positive (--radius).
void validate(const SurfaceOptions& options);

}  // namespace radfmm
