// `radfmm solve`: generate the scene, build the chosen gather operator
// (setup), run Jacobi (Eq. 6), and write the per-patch result, the metrics
// and optionally the solved mesh.

#include <fmt/core.h>
#include <fmt/ranges.h>
#include <omp.h>
#include <algorithm>

#include <filesystem>
#include <fstream>

#include "analysis/sampled_error.hpp"
#include "cli/commands.hpp"
#include "cli/output_paths.hpp"
#include "cli/scene_loading.hpp"
#include "core/error.hpp"
#include "core/timer.hpp"
#include "core/atomic_file.hpp"
#include "io/provenance_json.hpp"
#include "io/result_csv.hpp"
#include "methods/make_operator.hpp"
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
  double polygonThreshold = FormFactorOptions{}.threshold;
  int iterations = 0;
  double tolerance = 0.0;
  int maxIterations = 10000;
  int threads = 0;
  std::string out, metrics, ply;
  bool quiet = false;
  // Box methods (pre-fmm-s, pre-fmm-r, slfmm)
  int boxes = 0;
  long proxies = SurfaceOptions{}.proxies;
  long checks = SurfaceOptions{}.checks;
  std::string sProxy = strategyName(SurfaceOptions{}.sProxy);
  std::string sCheck = strategyName(SurfaceOptions{}.sCheck);
  std::string rProxy = strategyName(SurfaceOptions{}.rProxy);
  std::string rCheck = strategyName(SurfaceOptions{}.rCheck);
  double radius = SurfaceOptions{}.radius;
  double fitCutoff = kDefaultFitCutoff;
  long sampleError = 0;
};

// The error of one apply F R at the solution, on sampled receivers.
nlohmann::json sampledApplyErrorJson(GatherOperator& op, const Patches& patches,
                                     const RgbField& r, long count,
                                     const FormFactorOptions& formFactor) {
  nlohmann::json j = toJson(sampledApplyError(op, patches, r, count, formFactor));
  j["seed"] = kSampleSeed;
  j["what"] = "one apply y = F R at the solution R, on sampled receivers, against the direct sum";
  return j;
}

// Options are refused, not ignored, where the others make them meaningless:
// a user who sets --boxes for --method direct believes it did something.
void checkOptionsAgree(const CLI::App& cmd, const SolveArgs& args) {
  const auto given = [&](const char* option) { return cmd.get_option(option)->count() > 0; };
  const std::vector<std::string>& methods = methodNames();
  if (std::find(methods.begin(), methods.end(), args.method) == methods.end()) {
    throw InputError(
        fmt::format("--method: '{}' is not one of {}", args.method, fmt::join(methods, ", ")));
  }
  if (args.method == "direct") {
    for (const char* option : {"--boxes", "--proxies", "--checks", "--s-proxy", "--s-check",
                               "--r-proxy", "--r-check", "--radius", "--fit-cutoff"}) {
      if (given(option)) {
        throw InputError(fmt::format(
            "{} applies to the box methods (pre-fmm-s, pre-fmm-r, slfmm), not to --method direct",
            option));
      }
    }
  }
  if (given("--polygon-threshold") && args.formFactor != "polygon") {
    throw InputError(fmt::format("--polygon-threshold applies to --form-factor polygon, not {}",
                                 args.formFactor));
  }
}

nlohmann::json metricsJson(const SolveArgs& args, const GeneratedScene& scene,
                           const GatherOperator& op, double setupSeconds,
                           const JacobiResult& result) {
  nlohmann::json iterations = nlohmann::json::array();
  std::vector<double> updates, applies;
  for (const auto& it : result.iterations) {
    nlohmann::json stages = nlohmann::json::object();
    for (const auto& s : it.stages) stages[s.name] = s.seconds;
    iterations.push_back(
        {{"update_size", it.updateSize}, {"apply_seconds", it.applySeconds}, {"stages", stages}});
    updates.push_back(it.updateSize);
    applies.push_back(it.applySeconds);
  }
  return {
      {"scene", {{"file", args.scene}, {"name", scene.sceneName}}},
      {"n_requested", scene.requested},
      {"n", scene.reached},
      {"method", op.name()},
      {"parameters", op.parameters()},
      {"form_factor",
       {{"rule", args.formFactor},
        {"polygon_threshold", args.formFactor == "polygon" ? args.polygonThreshold : 0.0}}},
      {"mode", args.iterations > 0 ? "fixed" : "tolerance"},
      {"tolerance", args.iterations > 0 ? 0.0 : args.tolerance},
      {"converged", result.converged},
      {"iterations", result.iterations.size()},
      {"update_sizes", updates},
      {"setup_seconds", setupSeconds},
      {"apply_seconds", applies},
      {"per_iteration", iterations},
      {"setup_bytes", op.setupBytes()},
      {"peak_memory_bytes", peakMemoryBytes()},
      {"threads", omp_get_max_threads()},
      {"provenance", provenanceJson()},
  };
}

void runSolve(const SolveArgs& args) {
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
  methodOptions.formFactor.rule = parseFormFactorRule(args.formFactor);
  methodOptions.formFactor.threshold = args.polygonThreshold;
  if (!(args.polygonThreshold > 0.0)) {
    throw InputError("--polygon-threshold must be > 0 (inf: every pair exact)");
  }
  BoxMethodOptions& box = methodOptions.box;
  box.boxes = args.boxes;
  box.surfaces.proxies = args.proxies;
  box.surfaces.checks = args.checks;
  box.surfaces.sProxy = parseSProxy(args.sProxy);
  box.surfaces.sCheck = parseSCheck(args.sCheck);
  box.surfaces.rProxy = parseRProxy(args.rProxy);
  box.surfaces.rCheck = parseRCheck(args.rCheck);
  box.surfaces.radius = args.radius;
  box.fitCutoff = args.fitCutoff;
  validate(box.surfaces);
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
  if (args.sampleError < 0) throw InputError("--sample-error must be >= 0");

  const GeneratedScene scene = loadAndGenerate(args.scene, args.n, args.quiet);

  // Setup: everything before the first apply
  Timer setupTimer;
  auto op = makeOperator(methodOptions, scene.patches);
  const double setupSeconds = setupTimer.seconds();
  if (!args.quiet) {
    fmt::print(stderr, "setup {}: {:.3f} s, {:.1f} MB, {} threads\n", op->name(), setupSeconds,
               static_cast<double>(op->setupBytes()) / 1e6, omp_get_max_threads());
  }

  // Jacobi iteration, with a progress line per apply
  const int total = args.iterations > 0 ? args.iterations : args.maxIterations;
  const auto progress = [&](int k, const IterationRecord& r) {
    if (args.quiet) return;
    fmt::print(stderr, "iteration {}{}: update {:.3e}, apply {:.3f} s\n", k,
               args.iterations > 0 ? fmt::format("/{}", total) : "", r.updateSize,
               r.applySeconds);
  };
  const JacobiResult result = solveJacobi(*op, scene.patches, jacobi, progress);
  nlohmann::json sampled;
  if (args.sampleError > 0) {
    sampled = sampledApplyErrorJson(*op, scene.patches, result.radiosity, args.sampleError,
                                    methodOptions.formFactor);
    if (!args.quiet) {
      fmt::print(stderr, "apply error on {} sampled receivers: max abs {:.3e}, rel L2 {:.3e}\n",
                 sampled["patches"].get<long>(), sampled["all"]["max_abs"].get<double>(),
                 sampled["all"]["rel_l2"].get<double>());
    }
  }
  if (!args.quiet && result.converged) {
    fmt::print(stderr, "converged to --tol {:.1e} in {} iterations\n", jacobi.tolerance,
               result.iterations.size());
  }

  // Outputs
  writeResultCsv(args.out, scene.patches, result.radiosity);
  if (!args.metrics.empty()) {
    auto metrics = metricsJson(args, scene, *op, setupSeconds, result);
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
      "Solve (I - D F) R = E for every patch's radiosity by Jacobi iteration (method.md, Eq. 6)");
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
                  "polygon (default): the exact point-to-triangle factor for pairs closer than "
                  "--polygon-threshold source sizes, Eq. (2) beyond; row sums stay <= 1 and "
                  "Jacobi converges for every rho < 1. point: Eq. (2) for every pair, the seed's "
                  "rule (overestimates across concave edges: row sums up to 1.35 in a cube)")
      ->capture_default_str();
  cmd->add_option("--polygon-threshold", args->polygonThreshold,
                  "With --form-factor polygon: pairs with |c_i - c_j| < T * (longest edge of "
                  "the source) are exact; inf makes every pair exact (O(N^2) memory)")
      ->capture_default_str();
  auto* iterations = cmd->add_option(
      "--iterations", args->iterations,
      "Exactly this many Jacobi steps (the seed's timings used 3); excludes --tol");
  auto* tol = cmd->add_option(
      "--tol", args->tolerance,
      fmt::format("Stop when |R(k+1) - R(k)| / |R(k+1)| <= T (default {:g} when --iterations is "
                  "not given)",
                  kDefaultTolerance));
  iterations->excludes(tol);
  cmd->add_option("--max-iterations", args->maxIterations,
                  "Cap on iterations with --tol; reaching it is an error; excludes --iterations")
      ->capture_default_str()
      ->excludes(iterations);
  cmd->add_option("--threads", args->threads, "OpenMP threads (default: all cores)");
  const char* boxGroup = "Box methods (pre-fmm-s, pre-fmm-r, slfmm; method.md sections 2-4)";
  cmd->add_option("--boxes", args->boxes,
                  "K: the bounding cube is cut into K^3 boxes (default 0: the K minimising the "
                  "modelled kernel evaluations per apply for this scene and method)")
      ->group(boxGroup);
  cmd->add_option("--proxies", args->proxies, "P: proxy triangles per expansion")
      ->capture_default_str()
      ->group(boxGroup);
  cmd->add_option("--checks", args->checks, "M: check triangles per expansion (about 4P)")
      ->capture_default_str()
      ->group(boxGroup);
  cmd->add_option("--s-proxy", args->sProxy,
                  "S-expansion proxy surface: subset (P of the box's patches covering its "
                  "normals) | icosa (tight icosahedron, facing out)")
      ->capture_default_str()
      ->group(boxGroup);
  cmd->add_option("--s-check", args->sCheck,
                  "S-expansion check surface: icosa-xyz (three axis-facing triangles per "
                  "location) | icosa (facing the box)")
      ->capture_default_str()
      ->group(boxGroup);
  cmd->add_option("--r-proxy", args->rProxy, "R-expansion proxy surface: icosa (facing the box)")
      ->capture_default_str()
      ->group(boxGroup);
  cmd->add_option("--r-check", args->rCheck,
                  "R-expansion check surface: subset (M of the box's patches) | icosa (tight "
                  "icosahedron, facing out)")
      ->capture_default_str()
      ->group(boxGroup);
  cmd->add_option("--radius", args->radius,
                  fmt::format("Radius of the surfaces around a box (S-check, R-proxy) in box "
                              "half-widths: the seed's 3x outer radius = {:.3f}; FMM codes use "
                              "{:.2f}",
                              kSeedSurfaceRadius, kFmmSurfaceRadius))
      ->capture_default_str()
      ->group(boxGroup);
  cmd->add_option("--fit-cutoff", args->fitCutoff,
                  "Fits, Eq. (9): singular values below this times the largest are dropped")
      ->capture_default_str()
      ->group(boxGroup);
  cmd->add_option("--out", args->out, "Per-patch result CSV (id, geometry, rho, E, R)")
      ->required();
  cmd->add_option("--metrics", args->metrics,
                  "Metrics JSON: parameters, update sizes, setup and per-apply times, memory, "
                  "provenance");
  cmd->add_option("--ply", args->ply, "Solved mesh (PLY) with radiosity as face colours");
  cmd->add_option("--sample-error", args->sampleError,
                  "After solving, the error of one apply F R on this many receivers (fixed "
                  "seed) against the exact direct sum there, into the metrics: for N too large "
                  "for a direct solve");
  cmd->add_flag("--quiet,-q", args->quiet, "Print nothing but errors");
  cmd->callback([args, cmd] {
    checkOptionsAgree(*cmd, *args);
    runSolve(*args);
  });
}

}  // namespace radfmm::cli
