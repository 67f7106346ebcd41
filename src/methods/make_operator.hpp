#pragma once
// Builds the gather operator a run asks for, by method name. Setup (all
// work that does not depend on the radiosities) happens here.

#include <memory>
#include <string>
#include <vector>

#include "methods/box_methods.hpp"
#include "methods/direct.hpp"
#include "methods/form_factor_rule.hpp"
#include "methods/mlfmm.hpp"
#include "visibility/shared_shape_geometries.hpp"

namespace radfmm {

struct MethodOptions {
  std::string method = "direct";
  Precision precision = Precision::Float;
  BoxMethodOptions box;  // pre-fmm-s, pre-fmm-r, slfmm
  MlfmmOptions mlfmm = defaultMlfmmOptions();  // mlfmm
  FormFactorOptions formFactor;  // point rule everywhere, or exact near pairs (every method)
  RowRange rows;  // the receivers computed (direct only: one MPI rank's share)
};

// The method names the CLI accepts (methods/method_descriptor.hpp, in its order).
const std::vector<std::string>& methodNames();

// An InputError unless `method` can compute the far rule asked for (the
// moment rule: direct and mlfmm; an unknown method named as such).
void checkFarRuleMethod(const std::string& method, const FormFactorOptions& formFactor);

// An InputError naming --band unless `band` ("carry" | "sum") applies: mlfmm,
// the polygon rule by --near-tol with a quadrature band, --far-rule point,
// and carry only without visibility (its correction removes the rule's F
// pair by pair).
void checkBandOption(const std::string& band, const std::string& method, const FormFactorOptions& formFactor,
                     bool visibility);

// Whether makeOperator gives mlfmm the band carried (methods/band_model.hpp):
// mlfmm, --band carry, the polygon rule by --near-tol with a band, --far-rule point.
bool carriesBand(const MethodOptions& options);

// Throws InputError for an unknown method (listing the known ones). With the
// polygon form factor the method (a point-rule operator) is wrapped with the
// exact near field (methods/near_field_correction.hpp). shapes: the solve's
// shape geometries when the caller shares them with the visibility audit
// (withVisibility), else made here if needed.
std::unique_ptr<GatherOperator> makeOperator(const MethodOptions& options, const Patches& patches,
                                             const SharedShapeGeometries* shapes = nullptr);

}  // namespace radfmm
