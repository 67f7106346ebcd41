#include "methods/make_operator.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "core/error.hpp"
#include "methods/bilinear_self.hpp"
#include "methods/method_descriptor.hpp"
#include "methods/mixed_pairs.hpp"
#include "methods/mlfmm.hpp"
#include "methods/near_field_correction.hpp"
#include "visibility/shape_facing.hpp"

namespace radfmm {

const std::vector<std::string>& methodNames() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> v;
    for (const auto& m : methodDescriptors()) v.emplace_back(m.name);
    return v;
  }();
  return names;
}

void checkFarRuleMethod(const std::string& method, const FormFactorOptions& formFactor) {
  if (!momentBase(formFactor) || method == "mlfmm" || methodDescriptor(method).reference) return;
  throw InputError(fmt::format("--far-rule moment: --method {} does not carry the moment rule in its far "
                               "field (direct and mlfmm do); use --far-rule point",
                               method));
}

void checkBandOption(const std::string& band, const std::string& method, const FormFactorOptions& f,
                     bool visibility) {
  const BandModel model = parseBandModel(band);  // an unknown value named as such first
  if (method != "mlfmm") throw InputError(fmt::format("--band applies to --method mlfmm, not to --method {}", method));
  if (f.rule != FormFactorRule::Polygon) {
    throw InputError(fmt::format("--band applies to --form-factor polygon, not {}", formFactorRuleName(f.rule)));
  }
  if (f.threshold > 0.0 || momentBase(f)) {
    throw InputError("--band applies to the --near-tol rule's band under --far-rule point, not to "
                     "--far-rule moment or --polygon-threshold");
  }
  if (!hasBandEdge(f)) {
    throw InputError(fmt::format("--band: --near-tol {} leaves no quadrature band to sum or carry", f.nearTol));
  }
  if (model == BandModel::Carry && visibility) {
    throw InputError("--band carry is not modelled with visibility (its correction removes the "
                     "rule's F pair by pair): use --band sum, or --visibility none");
  }
}

bool carriesBand(const MethodOptions& options) {
  return options.method == "mlfmm" && options.mlfmm.band == BandModel::Carry && hasBandEdge(options.formFactor);
}

namespace {

// facing: the shapes' proof, for mlfmm and the near field (one for both).
std::unique_ptr<GatherOperator> makePointRuleOperator(const MethodOptions& options,
                                                      const Patches& patches, const ShapeFacing& facing) {
  const bool moments = options.formFactor.rule == FormFactorRule::Polygon && momentBase(options.formFactor);
  if (methodDescriptor(options.method).reference) {
    return makeDirectOperator(patches, options.precision, options.rows, moments);
  }
  // The moment rule beyond the moment radius needs the method's far field to carry it
  checkFarRuleMethod(options.method, options.formFactor);
  // Only direct computes a share of the receivers (one MPI rank's)
  if (options.rows.begin != 0 || options.rows.end >= 0) {
    methodDescriptor(options.method);  // an unknown name first
    throw InputError(fmt::format("--method {} does not split its receivers over MPI ranks "
                                 "(direct does): run it as one process",
                                 options.method));
  }
  if (options.method == "mlfmm") {
    MlfmmOptions ml = options.mlfmm;
    const bool carried = carriesBand(options);
    ml.sourceMoments = moments || carried;
    if (carried) ml.pointBeyondBand = nearRadii(options.formFactor);
    return makeMlfmm(patches, ml, options.precision, &facing);
  }
  for (BoxMethod m : {BoxMethod::PreFmmS, BoxMethod::PreFmmR, BoxMethod::Slfmm}) {
    if (options.method == boxMethodName(m)) {
      return makeBoxMethod(m, patches, options.box, options.precision);
    }
  }
  throw InputError(fmt::format("--method: '{}' is not one of {}", options.method,
                               fmt::join(methodNames(), ", ")));
}

}  // namespace

std::unique_ptr<GatherOperator> makeOperator(const MethodOptions& options, const Patches& patches,
                                             const SharedShapeGeometries* shapes) {
  // Only mlfmm (unless its rule is off) and the near field read it
  const bool needed = (options.method == "mlfmm" && options.mlfmm.zeroByShape) ||
                      options.formFactor.rule != FormFactorRule::Point;
  if (shapes) shapes->requireFor(patches);
  const ShapeFacing facing = !needed ? ShapeFacing{}
                             : shapes ? shapeFacing(*shapes)
                                      : shapeFacing(patches);
  checkFarRule(options.formFactor);  // a moment base needs the tolerance rule's band
  // mlfmm's budget may drop a bilinear grid's pair with itself, in its own
  // traversal and in its near field, unless that has the middle band
  // (bilinear_self.hpp)
  const bool middleBand = options.formFactor.rule == FormFactorRule::Polygon &&
                          hasBandEdge(options.formFactor) && !carriesBand(options);
  const bool drops = options.method == "mlfmm" && options.mlfmm.zeroByShape &&
                     options.mlfmm.mixedTolerance > 0.0 && !middleBand;
  const ShapeFacing modelled =
      drops ? dropBilinearSelfPairs(facing, patches,
                                    mixedPairWeights(patches, options.mlfmm.radiosityBound),
                                    options.mlfmm.mixedTolerance)
            : facing;
  auto op = makePointRuleOperator(options, patches, modelled);
  if (options.formFactor.rule == FormFactorRule::Point) return op;
  // The near field for the same receivers as the method (one rank's share under MPI)
  return withNearField(std::move(op), patches, options.formFactor, options.precision, options.rows,
                       &modelled, carriesBand(options));
}

}  // namespace radfmm
