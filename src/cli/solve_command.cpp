// `radfmm solve`: generate the scene, build the chosen gather operator
// (setup), solve (I - D F) R = E by Jacobi (Eq. 6) or BiCGSTAB, and write
// the per-patch result, the metrics and optionally the solved mesh.

#include <fmt/core.h>
#include <fmt/ranges.h>
#include <omp.h>

#include <cmath>
#include <memory>
#include <string>

#include "cli/commands.hpp"
#include "cli/output_paths.hpp"
#include "cli/scene_loading.hpp"
#include "cli/solve_args.hpp"
#include "cli/solve_outputs.hpp"
#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "core/timer.hpp"
#include "io/result_csv.hpp"
#include "methods/make_operator.hpp"
#include "methods/method_descriptor.hpp"
#include "methods/visibility_correction.hpp"
#include "parallel/distributed_rows.hpp"
#include "parallel/mpi_session.hpp"
#include "solver/bicgstab.hpp"
#include "solver/jacobi.hpp"
#include "visibility/pair_visibility.hpp"

namespace radfmm::cli {

namespace {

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
  addSolveOptions(cmd, *args);
  cmd->callback([args, cmd] {
    checkOptionsAgree(*cmd, *args);
    runSolve(*args);  // a copy: ranks other than 0 run it quiet
  });
}

}  // namespace radfmm::cli
