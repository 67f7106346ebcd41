#pragma once
// `radfmm solve`'s command line: what it holds (SolveArgs), the options
// that fill it, and the checks that they agree with each other, made
// before any work (cli/solve_command.cpp runs the solve).

#include <CLI/CLI.hpp>
#include <string>

#include "cli/surface_args.hpp"
#include "methods/box_methods.hpp"
#include "methods/form_factor_rule.hpp"
#include "methods/mlfmm.hpp"
#include "visibility/pair_visibility.hpp"

namespace radfmm::cli {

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

// Registers every option of `solve` on cmd, into args (which must outlive cmd).
void addSolveOptions(CLI::App* cmd, SolveArgs& args);

// Options are refused, not ignored, where the others make them meaningless
// (an InputError naming the option).
void checkOptionsAgree(const CLI::App& cmd, const SolveArgs& args);

}  // namespace radfmm::cli
