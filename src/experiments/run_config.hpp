#pragma once
// One configuration of an experiment: a scene at a size, a method and its
// parameters, the iterations and threads. Its canonical JSON (only the keys
// that matter for its method, sorted) is its identity: the results store
// finds earlier runs of the same configuration by it.

#include <string>

#include <nlohmann/json.hpp>

#include "methods/make_operator.hpp"

namespace radfmm {

struct RunConfig {
  std::string scene;  // scene file stem under scenes/ ("a", "b")
  long n = 0;
  MethodOptions method;
  int iterations = 3;
  int threads = 0;  // 0: all cores
};

// Canonical JSON: scene, n, method, precision, iterations, threads, and the
// box and surface parameters the method uses (none for direct; no R keys
// for pre-fmm-s; no S keys for pre-fmm-r), or mlfmm's leaf size, order,
// theta and mixed-pair tolerance.
nlohmann::json toJson(const RunConfig& config);

// A stable 16-hex-digit name for the configuration (FNV-1a of its JSON).
std::string configKey(const RunConfig& config);

// A short human label, e.g. "b N=20000 slfmm P=80 M=320 K=auto".
std::string configLabel(const RunConfig& config);

}  // namespace radfmm
