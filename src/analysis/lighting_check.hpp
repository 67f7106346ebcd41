#pragma once
// What a user trips over before any solve: a scene whose emitters light
// nothing, or a shape that faces away from every emitter (a quad given with
// its corners in the wrong order has its normal flipped, and its radiosity
// is then exactly 0 with the one-sided kernel of Eq. (2)).
//
// The test is the sign part of Eq. (2), exact for the point rule: patch i
// can receive from patch j only if n_i.d > 0 and -n_j.d > 0 with
// d = c_j - c_i. Occlusion is not modelled (method.md, section 1), so this
// is the whole of "can light". Light is followed from the emitters to the
// shapes they face and on through reflecting shapes (indirect light), on a
// sample of each shape's patches (lighting_check.cpp: kSample), so the
// check stays cheap at any N. The polygon rule can be positive where the
// point rule is 0 (a source straddling the receiver's plane); a shape lit
// only so is still reported, which is what the user needs to know.

#include <string>
#include <vector>

#include "scene/patches.hpp"

namespace radfmm {

struct LightingReport {
  bool hasEmitters = false;
  bool emittersLightSomething = false;  // some emitter patch reaches some patch
  // Shapes that reflect (rho > 0) and do not emit, of which no (sampled)
  // patch faces an emitting or lit reflecting patch that faces it: their
  // radiosity stays exactly 0.
  // (An emitting shape unlit by the others, like a ceiling light, is normal.)
  std::vector<int> unlitShapes;
};

// At most shapes^2 * kSample^2 pair tests per round of the spread.
LightingReport checkLighting(const Patches& patches, int shapes);

// One warning line per problem, naming the shapes ("" when none).
std::vector<std::string> lightingWarnings(const LightingReport& report,
                                          const std::vector<std::string>& shapeNames);

}  // namespace radfmm
