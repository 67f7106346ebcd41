#include "cli/surface_args.hpp"

#include <fmt/core.h>

namespace radfmm::cli {

void addSurfaceOptions(CLI::App* cmd, SurfaceArgs& args, const char* group) {
  cmd->add_option("--proxies", args.proxies, "P: proxy triangles per expansion")
      ->capture_default_str()
      ->group(group);
  cmd->add_option("--checks", args.checks, "M: check triangles per expansion (about 4P)")
      ->capture_default_str()
      ->group(group);
  cmd->add_option("--s-proxy", args.sProxy,
                  "S-expansion proxy surface: subset (P of the box's patches covering its "
                  "normals) | icosa (tight icosahedron, facing out)")
      ->capture_default_str()
      ->group(group);
  cmd->add_option("--s-check", args.sCheck,
                  "S-expansion check surface: icosa-xyz (three axis-facing triangles per "
                  "location) | icosa (facing the box)")
      ->capture_default_str()
      ->group(group);
  cmd->add_option("--r-proxy", args.rProxy, "R-expansion proxy surface: icosa (facing the box)")
      ->capture_default_str()
      ->group(group);
  cmd->add_option("--r-check", args.rCheck,
                  "R-expansion check surface: subset (M of the box's patches) | icosa (tight "
                  "icosahedron, facing out)")
      ->capture_default_str()
      ->group(group);
  cmd->add_option("--radius", args.radius,
                  fmt::format("Radius of the surfaces around a box (S-check, R-proxy) in box "
                              "half-widths: the seed's 3x outer radius = {:.3f}; FMM codes use "
                              "{:.2f}",
                              kSeedSurfaceRadius, kFmmSurfaceRadius))
      ->capture_default_str()
      ->group(group);
}

SurfaceOptions toSurfaceOptions(const SurfaceArgs& args) {
  SurfaceOptions o;
  o.proxies = args.proxies;
  o.checks = args.checks;
  o.sProxy = parseSProxy(args.sProxy);
  o.sCheck = parseSCheck(args.sCheck);
  o.rProxy = parseRProxy(args.rProxy);
  o.rCheck = parseRCheck(args.rCheck);
  o.radius = args.radius;
  validate(o);
  return o;
}

}  // namespace radfmm::cli
