// `radfmm solve`: generate the scene, build the chosen gather operator
// (setup), solve (I - D F) R = E by Jacobi (Eq. 6) or BiCGSTAB, and write
// the per-patch result, the metrics and optionally the solved mesh.

#include <fmt/core.h>
#include <fmt/ranges.h>
#include <omp.h>
#include <algorithm>
#include <cmath>

#include <fstream>
#include <optional>

#include "analysis/sampled_error.hpp"
#include "cli/commands.hpp"
#include "cli/output_paths.hpp"
#include "cli/scene_loading.hpp"
#include "cli/surface_args.hpp"
#include "core/error.hpp"
#include "core/timer.hpp"
#include "core/atomic_file.hpp"
#include "io/provenance_json.hpp"
#include "io/result_csv.hpp"
#include "methods/method_descriptor.hpp"
#include "methods/make_operator.hpp"
#include "methods/visibility_correction.hpp"
#include "parallel/distributed_rows.hpp"
#include "parallel/mpi_session.hpp"
#include "visibility/pair_visibility.hpp"
#include "solver/bicgstab.hpp"
#include "solver/jacobi.hpp"

namespace radfmm::cli {

namespace {

// Default stopping rule when neither --iterations nor --tol is given.
constexpr double kDefaultTolerance = 1e-6;

struct SolveArgs {
  std::string scene;
  long n = 0;
  std::string method = "direct";
  std::string precision = "float";
  std::string formFactor = formFactorRuleName(FormFactorOptions{}.rule);
  double polygonThreshold = 0.0;  // not given: the --near-tol rule
  double nearTol = kDefaultNearTol;
  std::string farRule = farRuleName(FormFactorOptions{}.farRule);
  std::string band;  // empty: not given (carry, or sum under visibility)
  std::string solver = "jacobi";
  std::string bicgstabChannels;  // empty: not given (stacked)
  int iterations = 0;
  double tolerance = 0.0;
  int maxIterations = 10000;
  int threads = 0;
  std::string out, metrics, ply;
  bool quiet = false;
  // Box methods (pre-fmm-s, pre-fmm-r, slfmm)
  int boxes = 0;
  SurfaceArgs surfaces;
  double fitCutoff = kDefaultFitCutoff;
  // mlfmm: read as numbers and checked here, so that 2.5 is an input error
  // naming the option (exit 2) like 0, not a CLI11 conversion error
  double leafSize = kDefaultLeafSize;
  double order = kDefaultChebyshevOrder;
  double theta = kDefaultTheta;
  double mixedTol = kDefaultMixedTolerance;
  std::string mixedOrder = "breadth-first";
  std::string m2l = kDefaultM2lMode;
  double m2lTol = kDefaultM2lRankTolerance;
  long sampleError = 0;
  // none until scene B is settled (methods/visibility_correction.hpp says
  // why; issue 12)
  std::string visibility = "none";
  long visibilitySamples = kDefaultVisibilitySamples;
  std::string visibilityGrain = "pair";
  double visibilityMemory = 0.0;  // GiB; 0: half the machine's memory
};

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
      return correctionAtRows(patches, formFactor, visibility.samples, audit ? &*audit : nullptr, rows, x);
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
        "the same apply against the direct sum with --far-rule moment (the rule the carried band's far "
        "field follows beyond the band's edge)";
  }
  j["seed"] = kSampleSeed;
  j["what"] = rays ? fmt::format("one apply y = F R at the solution R, on sampled receivers, against the "
                                 "direct sum with --visibility {} (k = {})",
                                 visibilityModeName(visibility.mode), visibility.samples)
                   : "one apply y = F R at the solution R, on sampled receivers, against the direct sum";
  return j;
}

// Options are refused, not ignored, where the others make them meaningless:
// a user who sets --boxes for --method direct believes it did something.
void checkOptionsAgree(const CLI::App& cmd, const SolveArgs& args) {
  const auto given = [&](const char* option) { return cmd.get_option(option)->count() > 0; };
  if (!methodDescriptor(args.method).boxes) {
    for (const char* option : {"--boxes", "--proxies", "--checks", "--s-proxy", "--s-check",
                               "--r-proxy", "--r-check", "--radius", "--fit-cutoff"}) {
      if (given(option)) {
        throw InputError(fmt::format(
            "{} applies to the box methods (pre-fmm-s, pre-fmm-r, slfmm), not to --method {}",
            option, args.method));
      }
    }
  }
  if (args.method != "mlfmm") {
    for (const char* option : {"--leaf-size", "--order", "--theta", "--mixed-tol", "--mixed-order", "--m2l", "--m2l-tol", "--band"}) {
      if (given(option)) {
        throw InputError(fmt::format("{} applies to --method mlfmm, not to --method {}", option, args.method));
      }
    }
  }
  // Without a budget every mixed pair is refined: there is nothing to order
  if (given("--mixed-order") && args.mixedTol == 0.0) {
    throw InputError("--mixed-order applies to a mixed-pair budget, --mixed-tol > 0, not to --mixed-tol 0");
  }
  {
    // A bad --m2l value is named as such before --m2l-tol is checked against it
    MlfmmOptions probe;
    setM2lMode(probe, args.m2l, kDefaultM2lRankTolerance);
  }
  if (given("--m2l-tol") && args.m2l != "per-offset") {
    throw InputError("--m2l-tol applies to --m2l per-offset, not to --m2l " + args.m2l);
  }
  {
    // An unknown value named as such first; the method before any work
    FormFactorOptions probe;
    probe.farRule = parseFarRule(args.farRule);
    checkFarRuleMethod(args.method, probe);
  }
  for (const char* option : {"--polygon-threshold", "--near-tol", "--far-rule", "--band"}) {
    if (given(option) && args.formFactor != "polygon") {
      throw InputError(fmt::format("{} applies to --form-factor polygon, not {}", option,
                                   args.formFactor));
    }
  }
  if (args.farRule != "point" && args.visibility != "none") {
    throw InputError("--far-rule moment is not modelled with visibility: use --visibility none (the default)");
  }
  if (given("--band")) {
    checkBandOption(args.band, args.method,
                    parseFormFactorOptions(args.formFactor, args.polygonThreshold, args.nearTol, args.farRule),
                    args.visibility != "none");
  }
  for (const char* option : {"--visibility-samples", "--visibility-memory", "--visibility-grain"}) {
    if (given(option) && args.visibility == "none") {
      throw InputError(fmt::format("{} applies to --visibility rays or auto, not none", option));
    }
  }
  if (given("--polygon-threshold") && given("--near-tol")) {
    throw InputError("--near-tol and --polygon-threshold are two rules for the near field: give one");
  }
}

// What either solver returns, as the outputs need it.
struct SolveOutcome {
  RgbField radiosity;
  bool converged = false;
  std::size_t iterations = 0;
  std::vector<double> applySeconds;  // every apply of F, in order
  double seconds = 0.0;              // wall time of the whole solve
  nlohmann::json details;            // the solver's own measures
};

nlohmann::json stagesJson(const std::vector<StageTime>& stages) {
  nlohmann::json j = nlohmann::json::object();
  for (const auto& s : stages) j[s.name] = s.seconds;
  return j;
}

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
        {"near_tol", args.formFactor == "polygon" && !(args.polygonThreshold > 0.0)
                         ? args.nearTol
                         : 0.0},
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

void runSolve(SolveArgs args) {
  // Under mpirun the ranks split direct's receivers (parallel/distributed_rows.hpp);
  // rank 0 alone prints and writes the outputs
  const bool ranks = mpiSize() > 1;
  const bool writer = mpiRank() == 0;
  if (!writer) args.quiet = true;
  // Validate everything before the work starts
  checkOutputPath(args.out, "--out");
  checkOutputPath(args.metrics, "--metrics");
  checkOutputPath(args.ply, "--ply", ".ply");
  checkDistinctOutputs({{"--out", args.out}, {"--metrics", args.metrics}, {"--ply", args.ply}});
  if (args.threads < 0) throw InputError("--threads must be >= 1 (0 means all cores)");
  if (args.threads > 0) omp_set_num_threads(args.threads);
  MethodOptions methodOptions;
  methodOptions.method = args.method;
  methodOptions.precision = parsePrecision(args.precision);
  methodOptions.formFactor = parseFormFactorOptions(args.formFactor, args.polygonThreshold, args.nearTol,
                                                    args.farRule);
  BoxMethodOptions& box = methodOptions.box;
  box.boxes = args.boxes;
  box.surfaces = toSurfaceOptions(args.surfaces);
  box.fitCutoff = args.fitCutoff;
  for (const auto& [option, value] : {std::pair{"--leaf-size", args.leafSize}, {"--order", args.order}}) {
    if (!(value == std::floor(value)) || std::abs(value) > 1e9) {
      throw InputError(fmt::format("{} {}: must be an integer", option, value));
    }
  }
  methodOptions.mlfmm = {static_cast<int>(args.leafSize), static_cast<int>(args.order), args.theta};
  methodOptions.mlfmm.mixedTolerance = args.mixedTol;
  methodOptions.mlfmm.mixedOrder = parseMixedOrder(args.mixedOrder);
  setM2lMode(methodOptions.mlfmm, args.m2l, args.m2lTol);
  // The band carried unless visibility's correction needs the rule pair by pair
  methodOptions.mlfmm.band = !args.band.empty()        ? parseBandModel(args.band)
                             : args.visibility != "none" ? BandModel::Sum
                                                         : BandModel::Carry;
  validate(methodOptions.mlfmm);
  if (args.boxes < 0) throw InputError("--boxes must be >= 1 (or 0: chosen from N)");
  if (!(args.fitCutoff >= 0.0 && args.fitCutoff < 1.0)) {
    throw InputError("--fit-cutoff must be in [0, 1)");
  }
  JacobiOptions jacobi;
  jacobi.iterations = args.iterations;
  jacobi.tolerance = args.iterations > 0 ? 0.0 : (args.tolerance > 0 ? args.tolerance
                                                                      : kDefaultTolerance);
  jacobi.maxIterations = args.maxIterations;
  if (args.iterations < 0) throw InputError("--iterations must be positive");
  if (args.tolerance < 0 || !std::isfinite(args.tolerance)) {
    throw InputError("--tol must be a positive number");
  }
  if (args.maxIterations <= 0) throw InputError("--max-iterations must be positive");
  const bool bicgstab = args.solver == "bicgstab";
  if (!bicgstab && args.solver != "jacobi") {
    throw InputError(fmt::format("--solver: unknown '{}' (jacobi or bicgstab)", args.solver));
  }
  if (bicgstab && args.iterations > 0) {
    throw InputError("--iterations is Jacobi's fixed-step mode; --solver bicgstab stops on --tol");
  }
  if (!bicgstab && !args.bicgstabChannels.empty()) {
    throw InputError("--bicgstab-channels goes with --solver bicgstab");
  }
  const BicgstabOptions bicgstabOptions{
      .tolerance = jacobi.tolerance,
      .maxIterations = args.maxIterations,
      .channels = args.bicgstabChannels.empty() ? ChannelCoupling::Stacked
                                                : parseChannelCoupling(args.bicgstabChannels)};
  if (args.sampleError < 0) throw InputError("--sample-error must be >= 0");
  if (ranks && !methodDescriptor(args.method).reference) {
    throw InputError(fmt::format("--method {}: only direct splits its receivers over MPI "
                                 "ranks; run it as one process (or shard a sweep: radfmm run "
                                 "--shard)",
                                 args.method));
  }
  VisibilityOptions visibility;
  visibility.mode = parseVisibilityMode(args.visibility);
  checkVisibilityMethod(visibility.mode, args.method);
  visibility.grain = parseVisibilityGrain(args.visibilityGrain);
  checkVisibilityGrain(visibility.grain, args.method);
  checkVisibilitySamples(args.visibilitySamples);
  visibility.samples = static_cast<int>(args.visibilitySamples);
  if (!(args.visibilityMemory >= 0.0) || !std::isfinite(args.visibilityMemory)) {
    throw InputError(fmt::format("--visibility-memory {}: must be a size in GiB > 0 (0: half "
                                 "the machine's memory)",
                                 args.visibilityMemory));
  }
  visibility.memoryBytes = args.visibilityMemory * static_cast<double>(1 << 30);

  const GeneratedScene scene = loadAndGenerate(args.scene, args.n, args.quiet);

  // Setup: everything before the first apply
  Timer setupTimer;
  const std::vector<Index> starts = rowStarts(scene.patches.size(), mpiSize());
  if (ranks) methodOptions.rows = {starts[mpiRank()], starts[mpiRank() + 1]};
  // The shapes' geometries made once, by the first of the zero pairs and the audit to ask
  const SharedShapeGeometries shapes(scene.patches);
  auto op = makeOperator(methodOptions, scene.patches, &shapes);
  visibility.shapeNames = scene.shapeNames;
  VisibilityDecision decided;
  // The occlusion correction (every row) inside the rank's share, the exchange outside
  op = withVisibility(std::move(op), args.method, scene.patches, methodOptions.formFactor,
                      visibility, decided, &shapes);
  if (ranks) op = distributeRows(std::move(op), starts);
  const double setupSeconds = setupTimer.seconds();
  if (ranks && !args.quiet) {
    fmt::print(stderr, "{} MPI ranks: each computes about {} of the {} receiver rows\n",
               mpiSize(), scene.patches.size() / mpiSize(), scene.patches.size());
  }
  if (!args.quiet || (writer && !decided.rays && visibility.mode == VisibilityMode::Auto &&
                      decided.why.find("IGNORED") != std::string::npos)) {
    // Said even with -q when occlusion the audit found is ignored
    const auto count = [&](const nlohmann::json& j, const char* key) { return j[key].get<long long>(); };
    std::string said;
    if (decided.rays && decided.json.contains("blocks")) {
      const nlohmann::json& b = decided.json["blocks"];
      said = fmt::format(": {} rays; leaf blocks: {} screened, {} dropped as hidden, {} sampled "
                         "({} receiver draws), {:.3f} s",
                         count(decided.json, "rays"), count(b, "screened"), count(b, "hidden"),
                         count(b, "sampled"), count(b, "receiver_draws"),
                         decided.json["seconds"].get<double>());
    } else if (decided.rays) {
      said = fmt::format(": {} rays, {} of {} pairs occluded, {:.3f} s", count(decided.json, "rays"),
                         count(decided.json, "pairs_partial") + count(decided.json, "pairs_hidden"),
                         count(decided.json, "pairs_tested"), decided.json["seconds"].get<double>());
    }
    fmt::print(stderr, "visibility {}{}\n", decided.why, said);
    if (!args.quiet && decided.json.contains("blocks")) {
      fmt::print(stderr, "visibility {} ({:.3f} s)\n", decided.json["far_field"]["summary"].get<std::string>(),
                 decided.json["far_field"]["seconds"].get<double>());
    } else if (!args.quiet && decided.json.contains("far_field")) {
      fmt::print(stderr, "visibility {} ({:.3f} s); pair by pair: {} of {} {} pairs culled\n",
                 decided.json["far_field"]["summary"].get<std::string>(),
                 decided.json["far_field"]["seconds"].get<double>(),
                 decided.json["near_group_pairs_culled"].get<long long>(),
                 decided.json["near_group_pairs"].get<long long>(),
                 args.method == "mlfmm" ? "leaf" : "box");
    }
  }
  if (!args.quiet) {
    fmt::print(stderr, "setup {}{}: {:.3f} s, {:.1f} MB, {} threads\n", op->name(),
               boxCountNote(op->parameters()), setupSeconds,
               static_cast<double>(op->setupBytes()) / 1e6, omp_get_max_threads());
  }
  if (const auto p = op->parameters(); !args.quiet && p.contains("summary")) {
    fmt::print(stderr, "{}\n", p["summary"].get<std::string>());
  }
  if (op->parameters().value("direct_sum", false)) {
    // Said even with -q: the method named is not what ran
    const bool chosen = op->parameters().value("boxes_chosen_by_cost_model", false);
    fmt::print(stderr, "{}: K = 1 ({}), so this is the direct sum\n", op->name(),
               chosen ? "the cost model predicts every K > 1 costs more than the direct sum"
                      : "--boxes 1");
  }

  // The solve, with a progress line per apply
  const int total = args.iterations > 0 ? args.iterations : args.maxIterations;
  const auto jacobiProgress = [&](int k, const IterationRecord& r) {
    if (args.quiet) return;
    fmt::print(stderr, "iteration {}{}: update {:.3e}, apply {:.3f} s\n", k,
               args.iterations > 0 ? fmt::format("/{}", total) : "", r.updateSize,
               r.applySeconds);
  };
  const auto bicgstabProgress = [&](int k, const ApplyRecord& r) {
    if (!args.quiet) fmt::print(stderr, "BiCGSTAB apply {}: {:.3f} s\n", k, r.seconds);
  };
  Timer solveTimer;
  SolveOutcome result =
      bicgstab ? fromBicgstab(solveBicgstab(*op, scene.patches, bicgstabOptions, bicgstabProgress),
                              bicgstabOptions.channels)
               : fromJacobi(solveJacobi(*op, scene.patches, jacobi, jacobiProgress));
  result.seconds = solveTimer.seconds();
  nlohmann::json sampled;
  if (args.sampleError > 0) {
    sampled = sampledApplyErrorJson(*op, scene, result.radiosity, args.sampleError,
                                    methodOptions.formFactor, visibility, decided.rays, shapes,
                                    carriesBand(methodOptions));
    if (!args.quiet) {
      fmt::print(stderr, "apply error on {} sampled receivers: max abs {:.3e}, rel L2 {:.3e}\n",
                 sampled["patches"].get<long>(), sampled["all"]["max_abs"].get<double>(),
                 sampled["all"]["rel_l2"].get<double>());
      if (sampled.contains("against_moment_rule")) {
        const auto& m = sampled["against_moment_rule"]["all"];
        fmt::print(stderr, "  against --far-rule moment (the band carried): max abs {:.3e}, rel L2 {:.3e}\n",
                   m["max_abs"].get<double>(), m["rel_l2"].get<double>());
      }
    }
  }
  if (!args.quiet && result.converged) {
    fmt::print(stderr, "{} converged to --tol {:.1e} in {} iterations, {} applies, {:.3f} s\n",
               args.solver, jacobi.tolerance, result.iterations, result.applySeconds.size(),
               result.seconds);
  }

  // Outputs
  if (!writer) return;
  writeResultCsv(args.out, scene.patches, result.radiosity);
  if (!args.metrics.empty()) {
    auto metrics = metricsJson(args, scene, *op, setupSeconds, result, decided);
    if (!sampled.is_null()) metrics["sampled_apply_error"] = sampled;
    writeFileAtomically(args.metrics, [&](std::ostream& os) { os << metrics.dump(2) << "\n"; });
  }
  if (!args.ply.empty()) writeColouredMesh(scene, result.radiosity, args.ply);
}

}  // namespace

void addSolveCommand(CLI::App& app) {
  auto args = std::make_shared<SolveArgs>();
  CLI::App* cmd = app.add_subcommand(
      "solve",
      "Solve (I - D F) R = E for every patch's radiosity by Jacobi iteration (method.md, Eq. 6) "
      "or BiCGSTAB");
  cmd->add_option("--scene", args->scene, "Scene file (JSON, see scenes/README.md)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--n", args->n, "About how many triangles in all, emitters included")
      ->required();
  cmd->add_option("--method", args->method,
                  fmt::format("How y = F x is computed: {}", fmt::join(methodNames(), ", ")))
      ->capture_default_str();
  cmd->add_option("--precision", args->precision,
                  "Arithmetic of the pair loops: float (default, 2.4x faster, about 1e-6 "
                  "relative error) or double")
      ->capture_default_str();
  cmd->add_option("--form-factor", args->formFactor,
                  "polygon (default): each pair gets the cheapest rule whose modelled relative "
                  "error is below --near-tol: the exact point-to-triangle factor close, a 6-point "
                  "quadrature over the source triangle in a middle band, Eq. (2) far. point: "
                  "Eq. (2) for every pair, the seed's rule (overestimates across concave edges: "
                  "row sums up to 1.2-1.35 in a cube)")
      ->capture_default_str();
  cmd->add_option("--near-tol", args->nearTol,
                  "With --form-factor polygon: the relative error allowed per pair, in (0, 1); "
                  "a modelled bound per pair (the README's form-factor section has the closed "
                  "forms' measured errors: 0.08% at most at the default, 512 triangles per plate)")
      ->capture_default_str();
  cmd->add_option("--far-rule", args->farRule,
                  "With --form-factor polygon: the rule beyond the moment radius (2.41 source sizes at "
                  "the default --near-tol). point (default): the moment rule out to the band's edge, "
                  "which grows as the mesh is refined (about 55 sizes on scene B at N = 1e6), Eq. (2) beyond. "
                  "moment: the moment rule at every distance, no edge: more accurate, and mlfmm carries "
                  "it in its far field (P2M with the triangles' second moments) instead of a band of "
                  "pairs that grows as N^(5/3); --method direct or mlfmm only, --visibility none")
      ->capture_default_str();
  cmd->add_option("--band", args->band,
                  "mlfmm, --form-factor polygon by --near-tol, --far-rule point: how the band (the "
                  "moment rule out to its edge) is summed. carry (default without visibility): the far "
                  "field, and the P2P pairs near some band edge, carry the moment rule, so the band is "
                  "not summed pair by pair; their pairs beyond the edge get the moment rule instead of "
                  "Eq. (2), within the rule's own modelled error there, which the sampled error counts "
                  "(it is also given against --far-rule moment). sum (default with visibility): the band "
                  "pair by pair, exact to the rule, its pairs growing as N^(5/3) (5.9 s an apply on "
                  "scene B at 1e6)");
  cmd->add_option("--polygon-threshold", args->polygonThreshold,
                  "With --form-factor polygon, instead of --near-tol (issue 4's rule): pairs with "
                  "|c_i - c_j| < T * (longest edge of the source) are exact, Eq. (2) beyond; inf "
                  "makes every pair exact (O(N^2) memory)");
  cmd->add_option("--solver", args->solver,
                  "jacobi (Eq. 6, one apply of F per iteration) | bicgstab (Eigen's BiCGSTAB on "
                  "the same operator, two applies per iteration: far fewer iterations as rho "
                  "nears 1)")
      ->capture_default_str();
  cmd->add_option("--bicgstab-channels", args->bicgstabChannels,
                  "stacked (default: the three channels as one 3N system, one apply per "
                  "product) | separate (one solve per channel, three times the applies)");
  auto* iterations = cmd->add_option(
      "--iterations", args->iterations,
      "Exactly this many Jacobi steps (the seed's timings used 3); excludes --tol");
  auto* tol = cmd->add_option(
      "--tol", args->tolerance,
      fmt::format("Stop when T >= |R(k+1) - R(k)| / |R(k+1)| (Jacobi) or |E - (I - D F) R| / |E| "
                  "per channel (BiCGSTAB, checked with one more apply; |R| >= |E|, so the "
                  "stricter at the same T) (default {:g} when --iterations is not given)",
                  kDefaultTolerance));
  iterations->excludes(tol);
  cmd->add_option("--max-iterations", args->maxIterations,
                  "Cap on iterations with --tol (BiCGSTAB: a budget of twice the cap plus one "
                  "applies); reaching it is an error; excludes --iterations")
      ->capture_default_str()
      ->excludes(iterations);
  cmd->add_option("--threads", args->threads, "OpenMP threads (default: all cores)");
  const char* boxGroup = "Box methods (pre-fmm-s, pre-fmm-r, slfmm; method.md sections 2-4)";
  cmd->add_option("--boxes", args->boxes,
                  "K: the bounding cube is cut into K^3 boxes (default 0: the K minimising the "
                  "modelled kernel evaluations per apply for this scene and method)")
      ->group(boxGroup);
  addSurfaceOptions(cmd, args->surfaces, boxGroup);
  cmd->add_option("--fit-cutoff", args->fitCutoff,
                  "Fits, Eq. (9): singular values below this times the largest are dropped")
      ->capture_default_str()
      ->group(boxGroup);
  const char* mlGroup = "mlfmm (issue 11: normal-split octree, clamp-aware admissibility)";
  cmd->add_option("--leaf-size", args->leafSize,
                  "A node is split while it holds more than this many patches (integer >= 1)")
      ->type_name("INT")
      ->capture_default_str()
      ->group(mlGroup);
  cmd->add_option("--order", args->order,
                  fmt::format("Chebyshev points per axis of the far field's interpolation, p in "
                              "[1, {}] (p^3 points per node; the error falls with p)",
                              kMaxChebyshevOrder))
      ->type_name("INT")
      ->capture_default_str()
      ->group(mlGroup);
  cmd->add_option("--theta", args->theta,
                  "Separation of far pairs, in (0, 1): sqrt(3) (h_T + h_S) <= theta |c_T - c_S| "
                  "(smaller: fewer, more accurate far pairs)")
      ->capture_default_str()
      ->group(mlGroup);
  cmd->add_option("--mixed-tol", args->mixedTol,
                  "Error budget per receiver, in [0, 1) in units of F x, for mixed pairs (some patch "
                  "pairs clamped, some not): a mixed pair whose clamped part (bounded per receiver, "
                  "else computed exactly) fits "
                  "is dropped or sent through the far field instead of P2P, assuming each source's "
                  "radiosity below E + rho H (H from the scene's power balance); each apply reports "
                  "the bound for its actual x. 0: every mixed pair refined to P2P (exact)")
      ->capture_default_str()
      ->group(mlGroup);
  cmd->add_option("--mixed-order", args->mixedOrder,
                  "Order in which --mixed-tol's budget is spent: breadth-first (coarsest pairs "
                  "first) | saved-work (a survey of the exact refinement first, then the pairs by "
                  "work saved per unit of error: on scene A at N = 1e5 9% fewer mixed direct pairs "
                  "and a 4.6x smaller sampled error, for about a second more setup)")
      ->capture_default_str()
      ->group(mlGroup);
  cmd->add_option("--m2l", args->m2l,
                  "How M2L is made: per-offset (the default: every normal class's octree over "
                  "one shared cube, so that offsets repeat; one operator per offset up to the "
                  "cube's 48 symmetries, truncated at --m2l-tol, for offsets of at least 8 entries, "
                  "and contracted with the normal of a node whose patches share one: P rows or "
                  "columns instead of 3P; parameters.m2l_per_offset in the metrics) | on-the-fly "
                  "(each far pair's tensor sums, each class's own cube: a different tree, so a "
                  "different error; no operators to set up). On scene B at N = 1e6 with the default "
                  "leaves and theta: 0.69 s an apply per offset, 1.99 s on the fly (README, "
                  "\"Defaults\")")
      ->capture_default_str()
      ->group(mlGroup);
  cmd->add_option("--m2l-tol", args->m2lTol,
                  "With --m2l per-offset: relative singular-value cut of each operator, in (0, 1)")
      ->capture_default_str()
      ->group(mlGroup);
  cmd->add_option("--out", args->out, "Per-patch result CSV (id, geometry, rho, E, R)")
      ->required();
  cmd->add_option("--metrics", args->metrics,
                  "Metrics JSON: parameters, update sizes, setup and per-apply times, memory, "
                  "provenance");
  cmd->add_option("--ply", args->ply, "Solved mesh (PLY) with radiosity as face colours");
  cmd->add_option("--sample-error", args->sampleError,
                  "After solving, the error of one apply F R on this many receivers (fixed "
                  "seed) against the exact direct sum there (with the same visibility rays where "
                  "the run casts them), into the metrics: for N too large for a direct solve");
  cmd->add_option("--visibility", args->visibility,
                  "Occlusion (method.md, section 5): none (ignored, the seed's model) | rays "
                  "(F_ij V_ij, V the unoccluded fraction of k segments between the two triangles, "
                  "by Embree; direct, the box methods and mlfmm, whose far box or node pairs are "
                  "classified visible, hidden or partial first, mlfmm refining the partial ones over "
                  "its tree) | auto (rays only for the shape pairs "
                  "where the audit cannot prove that no occluder cuts a segment between facing "
                  "patches; none if it proves all)")
      ->capture_default_str();
  cmd->add_option("--visibility-samples", args->visibilitySamples,
                  fmt::format("k, the segments (rays) per pair for V: a square, 1 (centroids) "
                              "to {} (stratified)",
                              kMaxVisibilitySamples))
      ->capture_default_str();
  cmd->add_option("--visibility-grain", args->visibilityGrain,
                  "What the rays resolve: pair (V_ij per patch pair, k rays each: method.md) | block "
                  "(mlfmm: node pairs and leaf blocks screened by a few rays per receiver, the partly "
                  "visible blocks sampled per receiver and source leaf by rays drawn by F_ij, k for "
                  "the block that can remove the most light and fewer for the others; "
                  "about 1/leaf-size of the rays, not exact: README, Visibility; the point rule's F, "
                  "so the polygon rule's near-field terms of a sampled pair are not corrected)")
      ->capture_default_str();
  cmd->add_option("--visibility-memory", args->visibilityMemory,
                  "GiB the stored V values may take (about 34 bytes per occluded pair); beyond "
                  "it the setup stops with an error. 0: half the machine's memory")
      ->capture_default_str();
  cmd->add_flag("--quiet,-q", args->quiet, "Print nothing but errors");
  cmd->callback([args, cmd] {
    checkOptionsAgree(*cmd, *args);
    runSolve(*args);  // a copy: ranks other than 0 run it quiet
  });
}

}  // namespace radfmm::cli
