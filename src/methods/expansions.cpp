#include "methods/expansions.hpp"

namespace radfmm {

SExpansion makeSExpansion(const BoxPatches& box, const SurfaceOptions& options, double cutoff) {
  SExpansion s;
  if (box.patches.size() <= options.proxies) {
    s.proxy = box.patches;
    s.exact = true;
    return s;
  }
  // Eq. (9): proxies whose field on the check surface matches the box's
  s.proxy = makeSProxy(options, box);
  const Surface check = makeSCheck(options, box);
  const Eigen::MatrixXd proxyFromCheck =
      regularisedPseudoInverse(formFactorMatrix(check, s.proxy), cutoff, s.fit);
  s.proxyFromSources = proxyFromCheck * formFactorMatrix(check, box.patches);
  return s;
}

RExpansion makeRExpansion(const BoxPatches& box, const SurfaceOptions& options, double cutoff) {
  RExpansion r;
  if (options.rCheck == RCheckStrategy::Subset && box.patches.size() <= options.checks) {
    r.check = box.patches;
    r.exact = true;
    return r;
  }
  // Eq. (9): proxies whose field on the check surface matches the far field
  r.check = makeRCheck(options, box);
  r.proxy = makeRProxy(options, box);
  r.proxyFromCheck = regularisedPseudoInverse(formFactorMatrix(r.check, r.proxy), cutoff, r.fit);
  return r;
}

}  // namespace radfmm
