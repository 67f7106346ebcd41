#include "cli/solve_args.hpp"

#include <fmt/core.h>
#include <fmt/ranges.h>

#include "core/error.hpp"
#include "methods/chebyshev.hpp"
#include "methods/make_operator.hpp"
#include "methods/method_descriptor.hpp"

namespace radfmm::cli {

void addSolveOptions(CLI::App* cmd, SolveArgs& args) {
  cmd->add_option("--scene", args.scene, "Scene file (JSON, see scenes/README.md)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--n", args.n, "About how many triangles in all, emitters included")->required();
  cmd->add_option("--method", args.method,
                  fmt::format("How y = F x is computed: {}", fmt::join(methodNames(), ", ")))
      ->capture_default_str();
  cmd->add_option("--precision", args.precision,
                  "Arithmetic of the pair loops: float (default, 2.4x faster, about 1e-6 "
                  "relative error) or double")
      ->capture_default_str();
  cmd->add_option("--form-factor", args.formFactor,
                  "polygon (default): each pair gets the cheapest rule whose modelled relative "
                  "error is below --near-tol: the exact point-to-triangle factor close, a 6-point "
                  "quadrature over the source triangle in a middle band, Eq. (2) far. point: "
                  "Eq. (2) for every pair, the seed's rule (overestimates across concave edges: "
                  "row sums up to 1.2-1.35 in a cube)")
      ->capture_default_str();
  cmd->add_option("--near-tol", args.nearTol,
                  "With --form-factor polygon: the relative error allowed per pair, in (0, 1); "
                  "a modelled bound per pair (the README's form-factor section has the closed "
                  "forms' measured errors: 0.08% at most at the default, 512 triangles per plate)")
      ->capture_default_str();
  cmd->add_option(
         "--far-rule", args.farRule,
         "With --form-factor polygon: the rule beyond the moment radius (2.41 source sizes at "
         "the default --near-tol). point (default): the moment rule out to the band's edge, "
         "which grows as the mesh is refined (about 55 sizes on scene B at N = 1e6), Eq. (2) "
         "beyond. "
         "moment: the moment rule at every distance, no edge: more accurate, and mlfmm carries "
         "it in its far field (P2M with the triangles' second moments) instead of a band of "
         "pairs that grows as N^(5/3); --method direct or mlfmm only, --visibility none")
      ->capture_default_str();
  cmd->add_option(
      "--band", args.band,
      "mlfmm, --form-factor polygon by --near-tol, --far-rule point: how the band (the "
      "moment rule out to its edge) is summed. carry (default without visibility): the far "
      "field, and the P2P pairs near some band edge, carry the moment rule, so the band is "
      "not summed pair by pair; their pairs beyond the edge get the moment rule instead of "
      "Eq. (2), within the rule's own modelled error there, which the sampled error counts "
      "(it is also given against --far-rule moment). sum (default with visibility): the band "
      "pair by pair, exact to the rule, its pairs growing as N^(5/3) (5.9 s an apply on "
      "scene B at 1e6)");
  cmd->add_option("--polygon-threshold", args.polygonThreshold,
                  "With --form-factor polygon, instead of --near-tol (issue 4's rule): pairs with "
                  "|c_i - c_j| < T * (longest edge of the source) are exact, Eq. (2) beyond; inf "
                  "makes every pair exact (O(N^2) memory)");
  cmd->add_option("--solver", args.solver,
                  "jacobi (Eq. 6, one apply of F per iteration) | bicgstab (Eigen's BiCGSTAB on "
                  "the same operator, two applies per iteration: far fewer iterations as rho "
                  "nears 1)")
      ->capture_default_str();
  cmd->add_option("--bicgstab-channels", args.bicgstabChannels,
                  "stacked (default: the three channels as one 3N system, one apply per "
                  "product) | separate (one solve per channel, three times the applies)");
  auto* iterations =
      cmd->add_option("--iterations", args.iterations,
                      "Exactly this many Jacobi steps (the seed's timings used 3); excludes --tol");
  auto* tol = cmd->add_option(
      "--tol", args.tolerance,
      fmt::format("Stop when T >= |R(k+1) - R(k)| / |R(k+1)| (Jacobi) or |E - (I - D F) R| / |E| "
                  "per channel (BiCGSTAB, checked with one more apply; |R| >= |E|, so the "
                  "stricter at the same T) (default {:g} when --iterations is not given)",
                  kDefaultTolerance));
  iterations->excludes(tol);
  cmd->add_option("--max-iterations", args.maxIterations,
                  "Cap on iterations with --tol (BiCGSTAB: a budget of twice the cap plus one "
                  "applies); reaching it is an error; excludes --iterations")
      ->capture_default_str()
      ->excludes(iterations);
  cmd->add_option("--threads", args.threads, "OpenMP threads (default: all cores)");
  const char* boxGroup = "Box methods (pre-fmm-s, pre-fmm-r, slfmm; method.md sections 2-4)";
  cmd->add_option("--boxes", args.boxes,
                  "K: the bounding cube is cut into K^3 boxes (default 0: the K minimising the "
                  "modelled kernel evaluations per apply for this scene and method)")
      ->group(boxGroup);
  addSurfaceOptions(cmd, args.surfaces, boxGroup);
  cmd->add_option("--fit-cutoff", args.fitCutoff,
                  "Fits, Eq. (9): singular values below this times the largest are dropped")
      ->capture_default_str()
      ->group(boxGroup);
  const char* mlGroup = "mlfmm (issue 11: normal-split octree, clamp-aware admissibility)";
  cmd->add_option("--leaf-size", args.leafSize,
                  "A node is split while it holds more than this many patches (integer >= 1)")
      ->type_name("INT")
      ->capture_default_str()
      ->group(mlGroup);
  cmd->add_option("--order", args.order,
                  fmt::format("Chebyshev points per axis of the far field's interpolation, p in "
                              "[1, {}] (p^3 points per node; the error falls with p)",
                              kMaxChebyshevOrder))
      ->type_name("INT")
      ->capture_default_str()
      ->group(mlGroup);
  cmd->add_option("--theta", args.theta,
                  "Separation of far pairs, in (0, 1): sqrt(3) (h_T + h_S) <= theta |c_T - c_S| "
                  "(smaller: fewer, more accurate far pairs)")
      ->capture_default_str()
      ->group(mlGroup);
  cmd->add_option(
         "--mixed-tol", args.mixedTol,
         "Error budget per receiver, in [0, 1) in units of F x, for mixed pairs (some patch "
         "pairs clamped, some not): a mixed pair whose clamped part (bounded per receiver, "
         "else computed exactly) fits "
         "is dropped or sent through the far field instead of P2P, assuming each source's "
         "radiosity below E + rho H (H from the scene's power balance); each apply reports "
         "the bound for its actual x. 0: every mixed pair refined to P2P (exact)")
      ->capture_default_str()
      ->group(mlGroup);
  cmd->add_option("--mixed-order", args.mixedOrder,
                  "Order in which --mixed-tol's budget is spent: breadth-first (coarsest pairs "
                  "first) | saved-work (a survey of the exact refinement first, then the pairs by "
                  "work saved per unit of error: on scene A at N = 1e5 9% fewer mixed direct pairs "
                  "and a 4.6x smaller sampled error, for about a second more setup)")
      ->capture_default_str()
      ->group(mlGroup);
  cmd->add_option(
         "--m2l", args.m2l,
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
  cmd->add_option("--m2l-tol", args.m2lTol,
                  "With --m2l per-offset: relative singular-value cut of each operator, in (0, 1)")
      ->capture_default_str()
      ->group(mlGroup);
  cmd->add_option("--out", args.out, "Per-patch result CSV (id, geometry, rho, E, R)")->required();
  cmd->add_option("--metrics", args.metrics,
                  "Metrics JSON: parameters, update sizes, setup and per-apply times, memory, "
                  "provenance");
  cmd->add_option("--ply", args.ply, "Solved mesh (PLY) with radiosity as face colours");
  cmd->add_option("--sample-error", args.sampleError,
                  "After solving, the error of one apply F R on this many receivers (fixed "
                  "seed) against the exact direct sum there (with the same visibility rays where "
                  "the run casts them), into the metrics: for N too large for a direct solve");
  cmd->add_option(
         "--visibility", args.visibility,
         "Occlusion (method.md, section 5): none (ignored, the seed's model) | rays "
         "(F_ij V_ij, V the unoccluded fraction of k segments between the two triangles, "
         "by Embree; direct, the box methods and mlfmm, whose far box or node pairs are "
         "classified visible, hidden or partial first, mlfmm refining the partial ones over "
         "its tree) | auto (rays only for the shape pairs "
         "where the audit cannot prove that no occluder cuts a segment between facing "
         "patches; none if it proves all)")
      ->capture_default_str();
  cmd->add_option("--visibility-samples", args.visibilitySamples,
                  fmt::format("k, the segments (rays) per pair for V: a square, 1 (centroids) "
                              "to {} (stratified)",
                              kMaxVisibilitySamples))
      ->capture_default_str();
  cmd->add_option(
         "--visibility-grain", args.visibilityGrain,
         "What the rays resolve: pair (V_ij per patch pair, k rays each: method.md) | block "
         "(mlfmm: node pairs and leaf blocks screened by a few rays per receiver, the partly "
         "visible blocks sampled per receiver and source leaf by rays drawn by F_ij, k for "
         "the block that can remove the most light and fewer for the others; "
         "about 1/leaf-size of the rays, not exact: README, Visibility; the point rule's F, "
         "so the polygon rule's near-field terms of a sampled pair are not corrected)")
      ->capture_default_str();
  cmd->add_option("--visibility-memory", args.visibilityMemory,
                  "GiB the stored V values may take (about 34 bytes per occluded pair); beyond "
                  "it the setup stops with an error. 0: half the machine's memory")
      ->capture_default_str();
  cmd->add_flag("--quiet,-q", args.quiet, "Print nothing but errors");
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
    for (const char* option : {"--leaf-size", "--order", "--theta", "--mixed-tol", "--mixed-order",
                               "--m2l", "--m2l-tol", "--band"}) {
      if (given(option)) {
        throw InputError(
            fmt::format("{} applies to --method mlfmm, not to --method {}", option, args.method));
      }
    }
  }
  // Without a budget every mixed pair is refined: there is nothing to order
  if (given("--mixed-order") && args.mixedTol == 0.0) {
    throw InputError(
        "--mixed-order applies to a mixed-pair budget, --mixed-tol > 0, not to --mixed-tol 0");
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
      throw InputError(
          fmt::format("{} applies to --form-factor polygon, not {}", option, args.formFactor));
    }
  }
  if (args.farRule != "point" && args.visibility != "none") {
    throw InputError(
        "--far-rule moment is not modelled with visibility: use --visibility none (the default)");
  }
  if (given("--band")) {
    checkBandOption(
        args.band, args.method,
        parseFormFactorOptions(args.formFactor, args.polygonThreshold, args.nearTol, args.farRule),
        args.visibility != "none");
  }
  for (const char* option : {"--visibility-samples", "--visibility-memory", "--visibility-grain"}) {
    if (given(option) && args.visibility == "none") {
      throw InputError(fmt::format("{} applies to --visibility rays or auto, not none", option));
    }
  }
  if (given("--polygon-threshold") && given("--near-tol")) {
    throw InputError(
        "--near-tol and --polygon-threshold are two rules for the near field: give one");
  }
}

}  // namespace radfmm::cli
