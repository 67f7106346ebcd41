#include "cli/solve_outputs.hpp"

#include <fmt/core.h>
#include <omp.h>

#include <optional>

#include "analysis/sampled_error.hpp"
#include "io/provenance_json.hpp"
#include "visibility/occlusion_audit.hpp"

namespace radfmm::cli {

namespace {

nlohmann::json stagesJson(const std::vector<StageTime>& stages) {
  nlohmann::json j = nlohmann::json::object();
  for (const auto& s : stages) j[s.name] = s.seconds;
  return j;
}

}  // namespace

SolveOutcome fromJacobi(JacobiResult result) {
  SolveOutcome o;
  o.radiosity = std::move(result.radiosity);
  o.converged = result.converged;
  o.iterations = result.iterations.size();
  nlohmann::json iterations = nlohmann::json::array();
  std::vector<double> updates;
  for (const auto& it : result.iterations) {
    iterations.push_back({{"update_size", it.updateSize},
                          {"apply_seconds", it.applySeconds},
                          {"stages", stagesJson(it.stages)}});
    updates.push_back(it.updateSize);
    o.applySeconds.push_back(it.applySeconds);
  }
  o.details = {{"stopping_measure", "|R(k+1) - R(k)| / |R(k+1)|"},
               {"update_sizes", updates},
               {"per_iteration", iterations}};
  return o;
}

SolveOutcome fromBicgstab(BicgstabResult result, ChannelCoupling channels) {
  SolveOutcome o;
  o.radiosity = std::move(result.radiosity);
  o.converged = result.converged;
  o.iterations = static_cast<std::size_t>(result.iterations);
  nlohmann::json applies = nlohmann::json::array();
  for (const auto& a : result.applies) {
    applies.push_back({{"apply_seconds", a.seconds}, {"stages", stagesJson(a.stages)}});
    o.applySeconds.push_back(a.seconds);
  }
  o.details = {{"stopping_measure",
                "|E_c - (I - D_c F) R_c| / |E_c| per channel (Eigen's recursive residual, then "
                "checked with one more apply)"},
               {"residual", result.residual},
               {"true_residual", result.trueResidual},
               {"channels", channelCouplingName(channels)},
               {"per_apply", applies}};
  return o;
}

nlohmann::json metricsJson(const SolveArgs& args, const GeneratedScene& scene,
                           const GatherOperator& op, double setupSeconds,
                           const SolveOutcome& result, const VisibilityDecision& visibility) {
  nlohmann::json j = {
      {"scene", {{"file", args.scene}, {"name", scene.sceneName}}},
      {"n_requested", scene.requested},
      {"n", scene.reached},
      {"method", op.name()},
      {"parameters", op.parameters()},
      {"form_factor",
       {{"rule", args.formFactor},
        {"polygon_threshold", args.formFactor == "polygon" ? args.polygonThreshold : 0.0},
        {"near_tol",
         args.formFactor == "polygon" && !(args.polygonThreshold > 0.0) ? args.nearTol : 0.0},
        {"far_rule", args.farRule}}},
      {"solver", args.solver},
      {"mode", args.iterations > 0 ? "fixed" : "tolerance"},
      {"tolerance",
       args.iterations > 0 ? 0.0 : (args.tolerance > 0 ? args.tolerance : kDefaultTolerance)},
      {"converged", result.converged},
      {"iterations", result.iterations},
      {"applies", result.applySeconds.size()},
      {"solve_seconds", result.seconds},
      {"setup_seconds", setupSeconds},
      {"apply_seconds", result.applySeconds},
      {"setup_bytes", op.setupBytes()},
      {"visibility", visibility.json},
      {"peak_memory_bytes", peakMemoryBytes()},
      {"threads", omp_get_max_threads()},
      {"provenance", provenanceJson()},
  };
  j.update(result.details);
  return j;
}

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
                                     const SharedShapeGeometries& shapes, bool carriedBand) {
  const Patches& patches = scene.patches;
  ReferenceCorrection correction;
  std::optional<OcclusionAudit> audit;
  if (rays) {
    if (visibility.mode == VisibilityMode::Auto) audit = auditOcclusion(shapes, scene.shapeNames);
    correction = [&](const std::vector<Index>& rows, const RgbField& x) {
      return correctionAtRows(patches, formFactor, visibility.samples, audit ? &*audit : nullptr,
                              rows, x);
    };
  }
  // Under mpirun every rank is here, with op split over them: the ranks share the reference too
  std::vector<FormFactorOptions> references{formFactor};
  if (carriedBand) {
    references.push_back(formFactor);
    references.back().farRule = FarRule::Moment;
  }
  const std::vector<ErrorReport> reports =
      sampledApplyErrors(op, patches, r, count, references, correction, /*overRanks=*/true);
  nlohmann::json j = toJson(reports.front());
  if (carriedBand) {
    j["against_moment_rule"] = toJson(reports.back());
    j["against_moment_rule"]["what"] =
        "the same apply against the direct sum with --far-rule moment (the rule the carried band's "
        "far "
        "field follows beyond the band's edge)";
  }
  j["seed"] = kSampleSeed;
  j["what"] =
      rays ? fmt::format(
                 "one apply y = F R at the solution R, on sampled receivers, against the "
                 "direct sum with --visibility {} (k = {})",
                 visibilityModeName(visibility.mode), visibility.samples)
           : "one apply y = F R at the solution R, on sampled receivers, against the direct sum";
  return j;
}

}  // namespace radfmm::cli
