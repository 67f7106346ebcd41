#pragma once
// What `radfmm solve` reports: either solver's outcome in one form, the
// metrics JSON of a run, and the sampled error of one apply at the solution.

#include <nlohmann/json.hpp>
#include <vector>

#include "cli/solve_args.hpp"
#include "methods/gather_operator.hpp"
#include "methods/visibility_correction.hpp"
#include "scene/generate.hpp"
#include "solver/bicgstab.hpp"
#include "solver/jacobi.hpp"
#include "visibility/shared_shape_geometries.hpp"

namespace radfmm::cli {

// What either solver returns, as the outputs need it.
struct SolveOutcome {
  RgbField radiosity;
  bool converged = false;
  std::size_t iterations = 0;
  std::vector<double> applySeconds;  // every apply of F, in order
  double seconds = 0.0;              // wall time of the whole solve
  nlohmann::json details;            // the solver's own measures
};

SolveOutcome fromJacobi(JacobiResult result);
SolveOutcome fromBicgstab(BicgstabResult result, ChannelCoupling channels);

// The metrics file's JSON (its sampled error is added by the caller).
nlohmann::json metricsJson(const SolveArgs& args, const GeneratedScene& scene,
                           const GatherOperator& op, double setupSeconds,
                           const SolveOutcome& result, const VisibilityDecision& visibility);

// The error of one apply F R at the solution, on sampled receivers.
// Against direct with the run's visibility where it cast rays: the same
// k segments per pair (under auto, for the shape pairs the audit left)
// With the band carried (methods/band_model.hpp) also against direct with
// the moment rule, which the carried operator follows but for its P2P
// pairs beyond every band edge.
nlohmann::json sampledApplyErrorJson(GatherOperator& op, const GeneratedScene& scene,
                                     const RgbField& r, long count,
                                     const FormFactorOptions& formFactor,
                                     const VisibilityOptions& visibility, bool rays,
                                     const SharedShapeGeometries& shapes, bool carriedBand);

}  // namespace radfmm::cli
