#include "methods/mlfmm.hpp"

#include <fmt/format.h>

#include <string>

#include "core/error.hpp"
#include "methods/mlfmm_operator.hpp"

namespace radfmm {

void validate(const MlfmmOptions& o) {
  if (o.leafSize < 1) {
    throw InputError(fmt::format("--leaf-size {}: must be an integer >= 1", o.leafSize));
  }
  if (o.order < 1 || o.order > kMaxChebyshevOrder) {
    throw InputError(
        fmt::format("--order {}: must be an integer in [1, {}]", o.order, kMaxChebyshevOrder));
  }
  if (!(o.tensorCost > 0.0)) throw InputError("mlfmm tensor cost must be > 0");
  if (!(o.m2lCostShare > 0.0 && o.m2lCostShare <= 1.0)) {
    throw InputError("mlfmm M2L cost share must be in (0, 1]");
  }
  if (!(o.theta > 0.0 && o.theta < 1.0)) {
    throw InputError(fmt::format("--theta {}: must be in (0, 1)", o.theta));
  }
  if (!(o.mixedTolerance >= 0.0 && o.mixedTolerance < 1.0)) {
    throw InputError(fmt::format("--mixed-tol {}: must be in [0, 1)", o.mixedTolerance));
  }
  if (!(o.radiosityBound >= 0.0)) throw InputError("mlfmm radiosity bound must be >= 0");
  if (o.m2lTaskEntries < 1) throw InputError("mlfmm per-offset M2L: task entries must be >= 1");
  if (o.m2lPerOffsetMinEntries < 0) {
    throw InputError("mlfmm per-offset M2L: minimum entries must be >= 0");
  }
  // Over each class's own cube, entries share a key only when their offsets
  // agree to the key's rounding, not exactly: the per-offset operators are
  // exact on the shared cube's lattice alone
  if (o.m2lPerOffsetMinEntries > 0 && !o.sharedCube) {
    throw InputError("mlfmm per-offset M2L needs the shared cube (MlfmmOptions::sharedCube)");
  }
  if (!(o.m2lRankTolerance >= 0.0 && o.m2lRankTolerance < 1.0)) {
    throw InputError("mlfmm per-offset M2L: rank tolerance must be in [0, 1)");
  }
  if (!(o.mixedCheckLeavesPerPatch >= 0.0)) throw InputError("mlfmm mixed check cap must be >= 0");
}

void setM2lMode(MlfmmOptions& o, const std::string& name, double tolerance) {
  if (name != "on-the-fly" && name != "per-offset") {
    throw InputError("--m2l: '" + name + "' is not one of on-the-fly, per-offset");
  }
  if (!(tolerance > 0.0 && tolerance < 1.0)) {
    throw InputError(fmt::format("--m2l-tol {}: must be in (0, 1)", tolerance));
  }
  const MlfmmOptions plain;
  const bool perOffset = name == "per-offset";
  o.sharedCube = perOffset || plain.sharedCube;
  o.m2lBySymmetry = perOffset || plain.m2lBySymmetry;
  o.m2lPerOffsetMinEntries = perOffset ? kPerOffsetMinEntries : plain.m2lPerOffsetMinEntries;
  o.m2lRankTolerance = perOffset ? tolerance : plain.m2lRankTolerance;
  o.m2lCostShare = perOffset ? kPerOffsetM2lCostShare : plain.m2lCostShare;
}

const char* m2lModeName(const MlfmmOptions& o) {
  return o.m2lPerOffsetMinEntries > 0 ? "per-offset" : "on-the-fly";
}

MlfmmOptions defaultMlfmmOptions() {
  MlfmmOptions o;
  setM2lMode(o, kDefaultM2lMode, kDefaultM2lRankTolerance);
  return o;
}

std::unique_ptr<GatherOperator> makeMlfmm(const Patches& patches, const MlfmmOptions& options,
                                          Precision precision, const ShapeFacing* facing) {
  if (precision == Precision::Float) {
    return std::make_unique<MlfmmOperator<float>>(patches, options, facing);
  }
  return std::make_unique<MlfmmOperator<double>>(patches, options, facing);
}

}  // namespace radfmm
