#pragma once
// An experiment file (experiments/NAME.json): which scenes, sizes, methods,
// parameter grids, iterations and repetitions; the runner expands it into
// configurations (the cartesian product, without duplicates: a parameter a
// method does not use does not multiply its runs).
//
//   {
//     "format": "radfmm-experiment", "version": 1,
//     "name": "scaling",                       the results folder, results/NAME/
//     "description": "...",
//     "scenes": ["a", "b"],                    scene files scenes/<name>.json
//     "n": [1000, 2000],                       about N triangles
//     "quick_n": [1000],                       N for QUICK=1 (default: the two smallest of n)
//     "methods": ["direct", "slfmm"],
//     "iterations": 3,                         fixed Jacobi steps, or a list of them
//     "repetitions": 1,                        solves per configuration (apply times pooled)
//     "timed_applies": 5,                      least timed applies after the warm-up one,
//                                              per round (QUICK=1: at most 3); more applies
//                                              of the operator are timed after the solve if
//                                              its iterations give fewer
//     "timing_rounds": 1,                      passes over the sweep that time every
//                                              configuration, each in its own order and
//                                              with a fresh setup; the first also solves
//                                              and measures errors (QUICK=1: at most 2;
//                                              experiments/timing_stats.hpp says why)
//     "method_max_n": {"pre-fmm-r": 200000},   no configurations of a method above this N;
//                                              {"mlfmm": {"a": 1000000}}: per scene (a
//                                              scene left out: no limit)
//     "converged_max_n": 20000,                up to this N, also the error of the method
//                                              solved to "converged_tol" (1e-6) against
//                                              direct solved to the same (0: never)
//     "threads": [0],                          0 = all cores
//     "direct_max_n": 100000,                  above: direct not run, its time extrapolated
//                                              from the measured throughput, and errors
//                                              measured on sampled receivers
//     "sample_error": 1000,                    receivers sampled above direct_max_n
//     "parameters": {                          grids; every key optional, defaults of `solve`
//       "precision": ["float"], "form_factor": ["point"], "polygon_threshold": [4],
//       "boxes": [0], "proxies": [80], "checks": [320],
//       "checks_per_proxy": [4],               instead of "checks": M = this * P
//       "radius": [5.196], "fit_cutoff": [1e-10],
//       "s_proxy": ["subset"], "s_check": ["icosa-xyz"], "r_proxy": ["icosa"], "r_check": ["subset"],
//       "leaf_size": [256], "order": [5],      mlfmm only (the box methods ignore them,
//       "theta": [0.6], "mixed_tol": [1e-4],   as mlfmm ignores the box keys); each value
//       "m2l": ["per-offset", "on-the-fly"]    checked as solve's --leaf-size, --order,
//                                              --theta, --mixed-tol, --m2l (at its
//                                              default --m2l-tol)
//       "band": ["carry", "sum"]               mlfmm under the polygon rule's band
//                                              (solve's --band; checked as it is)
//     }
//   }

#include <filesystem>
#include <string>
#include <vector>

#include "experiments/run_config.hpp"

namespace radfmm {

inline constexpr int kMaxTimingRounds = 20;
inline constexpr int kTimingRoundsQuick = 2;

struct ExperimentSpec {
  std::string name, description;
  std::vector<RunConfig> configs;       // full run
  std::vector<RunConfig> quickConfigs;  // QUICK=1
  int repetitions = 1;
  int timedApplies = 5;  // per round, full mode; quick mode takes min(this, kTimedAppliesQuick)
  int timingRounds = 1;  // full mode; quick mode takes min(this, kTimingRoundsQuick)
  long directMaxN = 100000;
  long convergedMaxN = 0;
  double convergedTol = 1e-6;
  long sampleError = 1000;
};

ExperimentSpec loadExperiment(const std::filesystem::path& file);
ExperimentSpec parseExperiment(const std::string& text, const std::string& sourceName);

}  // namespace radfmm
