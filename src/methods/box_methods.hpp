#pragma once
// The seed's three fast methods (method.md, section 4), one operator built
// from the same parts: the near field by P2P, and the far field through
// S-expansions (proxies fitted to a box's sources), R-expansions (proxies
// fitted to the far field seen by a box), or both:
//
//   pre-fmm-s  P2P + P2M (S-expansions) + M2P (receivers gather far S-proxies)
//   pre-fmm-r  P2P + P2L (R-checks gather far patches) + R-fit + L2P
//   slfmm      P2P + P2M + M2L (R-checks gather far S-proxies) + R-fit + L2P

#include <memory>

#include "methods/direct.hpp"
#include "surfaces/fit.hpp"
#include "surfaces/surface_options.hpp"

namespace radfmm {

enum class BoxMethod { PreFmmS, PreFmmR, Slfmm };

const char* boxMethodName(BoxMethod m);  // "pre-fmm-s" | "pre-fmm-r" | "slfmm"

struct BoxMethodOptions {
  int boxes = 0;  // K boxes per axis; 0 chooses K from N by the cost model (box_count_rule.hpp)
  SurfaceOptions surfaces;
  double fitCutoff = kDefaultFitCutoff;  // relative singular-value cutoff of the fits, Eq. (9)
};

std::unique_ptr<GatherOperator> makeBoxMethod(BoxMethod method, const Patches& patches,
                                              const BoxMethodOptions& options,
                                              Precision precision);

}  // namespace radfmm
