// `radfmm furnace`: the energy checks of method.md, section 1, on a scene's
// geometry with a chosen form factor: the row sums sum_j F_ij (at most 1),
// and the furnace (E = 1 and one rho everywhere, k Jacobi steps, against
// 1 + rho + ... + rho^k, which holds in a closed scene).

#include <fmt/core.h>
#include <fmt/ranges.h>

#include <algorithm>

#include "analysis/energy_checks.hpp"
#include "cli/commands.hpp"
#include "cli/output_paths.hpp"
#include "cli/scene_loading.hpp"
#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "io/provenance_json.hpp"
#include "methods/make_operator.hpp"

namespace radfmm::cli {

namespace {

// Mean row sum below which the scene is called open (see runFurnace).
constexpr double kClosedMeanRowSum = 0.95;

struct FurnaceArgs {
  std::string scene;
  long n = 0;
  std::string method = "direct";
  std::string formFactor = formFactorRuleName(FormFactorOptions{}.rule);
  double polygonThreshold = 0.0;  // not given: the --near-tol rule
  double nearTol = kDefaultNearTol;
  std::string farRule = farRuleName(FormFactorOptions{}.farRule);
  std::string band = bandModelName(MlfmmOptions{}.band);
  bool nearTolGiven = false, thresholdGiven = false, farRuleGiven = false, bandGiven = false;
  double rho = 0.5;
  int iterations = 6;
  std::string out, json;
  bool quiet = false;
};

double quantile(Eigen::VectorXd v, double q) {
  std::sort(v.data(), v.data() + v.size());
  return v.size() == 0 ? 0.0 : v(static_cast<Index>(q * static_cast<double>(v.size() - 1)));
}

nlohmann::json statsJson(const Eigen::VectorXd& v) {
  return {{"min", v.minCoeff()},          {"mean", v.mean()},
          {"median", quantile(v, 0.5)},   {"p99", quantile(v, 0.99)},
          {"max", v.maxCoeff()}};
}

// A CSV field: quoted when it holds a comma or a quote (shape names may).
std::string csvField(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

void runFurnace(const FurnaceArgs& args) {
  checkOutputPath(args.out, "--out", ".csv");
  checkOutputPath(args.json, "--json", ".json");
  checkDistinctOutputs({{"--out", args.out}, {"--json", args.json}});
  MethodOptions options;
  options.method = args.method;
  options.precision = Precision::Double;
  if ((args.nearTolGiven || args.thresholdGiven || args.farRuleGiven) && args.formFactor != "polygon") {
    throw InputError(fmt::format("{} applies to --form-factor polygon, not {}",
                                 args.nearTolGiven     ? "--near-tol"
                                 : args.thresholdGiven ? "--polygon-threshold"
                                                       : "--far-rule",
                                 args.formFactor));
  }
  if (args.nearTolGiven && args.thresholdGiven) {
    throw InputError("--near-tol and --polygon-threshold are two rules for the near field: give one");
  }
  options.formFactor = parseFormFactorOptions(args.formFactor, args.polygonThreshold, args.nearTol, args.farRule);
  checkFarRuleMethod(args.method, options.formFactor);  // before any work
  if (args.bandGiven) checkBandOption(args.band, args.method, options.formFactor, /*visibility=*/false);
  options.mlfmm.band = parseBandModel(args.band);
  if (!(args.rho > 0.0 && args.rho < 1.0)) throw InputError("--rho must be in (0, 1)");
  if (args.iterations < 1) throw InputError("--iterations must be >= 1");

  const GeneratedScene scene = loadAndGenerate(args.scene, args.n, args.quiet);
  const Patches& p = scene.patches;
  auto op = makeOperator(options, p);
  if (!args.quiet) fmt::print(stderr, "operator {}{}\n", op->name(), boxCountNote(op->parameters()));
  const Eigen::VectorXd sums = rowSums(*op, p.size());
  const FurnaceResult f = furnace(*op, p, args.rho, args.iterations);

  const Index above = (sums.array() > 1.0).count();
  // In a closed scene every row sum is 1 (exact form factor) and the
  // furnace identity holds; in an open one light leaves, the furnace
  // "error" measures the openness, not the operator. A closed room stays
  // within ~1.5e-3 of 1 with the polygon rule and above 1 with the point
  // rule (which overestimates near concave edges), so a mean below
  // kClosedMeanRowSum says open with room to spare.
  const bool closed = sums.mean() >= kClosedMeanRowSum;
  const nlohmann::json summary = {
      {"scene", {{"file", args.scene}, {"name", scene.sceneName}}},
      {"n", p.size()},
      {"method", op->name()},
      {"parameters", op->parameters()},
      {"form_factor", args.formFactor},
      {"polygon_threshold", options.formFactor.rule == FormFactorRule::Polygon
                                ? args.polygonThreshold
                                : 0.0},
      {"near_tol", options.formFactor.rule == FormFactorRule::Polygon &&
                           !(options.formFactor.threshold > 0.0)
                       ? args.nearTol
                       : 0.0},
      {"row_sums", statsJson(sums)},
      {"row_sums_above_1", above},
      {"closed", closed},
      {"furnace",
       {{"rho", f.rho},
        {"iterations", f.iterations},
        {"expected", f.expected},
        {"reflected_error", statsJson(f.reflectedError)}}},
      {"provenance", provenanceJson()}};
  // The summary is the command's result: printed with --quiet too (which
  // silences the scene report)
  {
    fmt::print("row sums: min {:.6f}, mean {:.6f}, p99 {:.6f}, max {:.6f}; {} of {} above 1\n",
               sums.minCoeff(), sums.mean(), quantile(sums, 0.99), sums.maxCoeff(), above,
               p.size());
    fmt::print("furnace (rho {}, {} steps, expected {:.6f}): error / reflected term: "
               "mean {:.3e}, max {:.3e}\n",
               f.rho, f.iterations, f.expected, f.reflectedError.mean(),
               f.reflectedError.maxCoeff());
    if (!closed) {
      fmt::print("open scene: mean row sum {:.3f} < {}: light leaves it, so the furnace "
                 "identity does not hold and its error above measures the openness, not the "
                 "operator (close the scene, e.g. scenes/b_closed.json)\n",
                 sums.mean(), kClosedMeanRowSum);
      fmt::print(stderr, "radfmm: warning: {}: the scene is open (mean row sum {:.3f}): the "
                 "furnace identity needs a closed scene\n", args.scene, sums.mean());
    }
  }
  if (!args.out.empty()) {
    writeFileAtomically(args.out, [&](std::ostream& os) {
      os << "id,shape,cx,cy,cz,row_sum,furnace_r,furnace_reflected_error\n";
      for (Index i = 0; i < p.size(); ++i) {
        os << fmt::format("{},{},{:.9g},{:.9g},{:.9g},{:.12g},{:.12g},{:.6e}\n", i,
                          csvField(scene.shapeNames[static_cast<size_t>(p.shape[static_cast<size_t>(i)])]),
                          p.centre(i, 0), p.centre(i, 1), p.centre(i, 2), sums(i),
                          f.radiosity(i), f.reflectedError(i));
      }
    });
  }
  if (!args.json.empty()) {
    writeFileAtomically(args.json, [&](std::ostream& os) { os << summary.dump(2) << "\n"; });
  }
}

}  // namespace

void addFurnaceCommand(CLI::App& app) {
  auto args = std::make_shared<FurnaceArgs>();
  CLI::App* cmd = app.add_subcommand(
      "furnace",
      "Energy checks of the operator on a scene's geometry (method.md, section 1): row sums "
      "sum_j F_ij (<= 1) and the furnace test (E = 1, one rho everywhere: after k steps "
      "R = 1 + rho + ... + rho^k in a closed scene). A scene whose mean row sum is below 0.95 "
      "is called open: the summary says so and a warning goes to stderr, exit status 0 (the "
      "row sums are still the answer there)");
  cmd->add_option("--scene", args->scene, "Scene file (JSON); its rho and E are ignored")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--n", args->n, "About how many triangles")->required();
  cmd->add_option("--method", args->method,
                  fmt::format("Operator (double precision): {}", fmt::join(methodNames(), ", ")))
      ->capture_default_str();
  cmd->add_option("--form-factor", args->formFactor, "point | polygon (see `solve --help`)")
      ->capture_default_str();
  cmd->add_option("--near-tol", args->nearTol,
                  "Relative error allowed per pair, in (0, 1) (see `solve --help`)")
      ->capture_default_str();
  cmd->add_option("--polygon-threshold", args->polygonThreshold,
                  "Instead of --near-tol: exact pairs closer than this many source sizes, "
                  "Eq. (2) beyond (inf: all)");
  cmd->add_option("--far-rule", args->farRule, "point | moment: the rule beyond the moment radius (see `solve --help`)")
      ->capture_default_str();
  cmd->add_option("--band", args->band, "mlfmm: carry | sum, how the band is summed (see `solve --help`)")
      ->capture_default_str();
  cmd->add_option("--rho", args->rho, "Furnace reflectance, in (0, 1)")->capture_default_str();
  cmd->add_option("--iterations", args->iterations, "Furnace Jacobi steps")
      ->capture_default_str();
  cmd->add_option("--out", args->out,
                  "Per-patch CSV: id, shape, centre, row_sum, furnace_r, furnace_reflected_error");
  cmd->add_option("--json", args->json, "Summary JSON (quantiles, provenance)");
  cmd->add_flag("--quiet,-q", args->quiet,
                "Print only the summary (stdout), warnings and errors, not the scene report");
  cmd->callback([args, cmd] {
    args->nearTolGiven = cmd->count("--near-tol") > 0;
    args->thresholdGiven = cmd->count("--polygon-threshold") > 0;
    args->farRuleGiven = cmd->count("--far-rule") > 0;
    args->bandGiven = cmd->count("--band") > 0;
    runFurnace(*args);
  });
}

}  // namespace radfmm::cli
