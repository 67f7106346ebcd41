#pragma once
// The scene and direct references of an experiment's run (runner.cpp),
// kept in memory while the configurations that use them run. A reference
// missing from memory comes from the results store's keyed artefacts
// (reference_store.hpp), computed there once for every process.

#include <filesystem>
#include <map>
#include <string>

#include "experiments/experiment_file.hpp"
#include "experiments/reference_store.hpp"
#include "scene/generate.hpp"
#include "solver/jacobi.hpp"

namespace radfmm {

// Jacobi steps allowed to reach the converged tolerance: the scenes here
// need under 50 (experiments/converged.json); a cap keeps a diverging
// method from running for hours.
inline constexpr int kConvergedCap = 1000;

class ReferenceCache {
 public:
  ReferenceCache(std::filesystem::path scenes, std::filesystem::path references)
      : scenes_(std::move(scenes)), store_(std::move(references)) {}

  const ReferenceStore& store() const { return store_; }

  // Scene `name` (a file under the scenes folder) generated at about n
  // triangles; the one kept, if it is that one.
  const GeneratedScene& scene(const std::string& name, long n);

  // The direct method in double with the same iterations and form factor: the reference.
  const RgbField& reference(const std::string& name, long n, int iterations,
                            const FormFactorOptions& formFactor) {
    return *solvedByDirect(name, n, formFactor, iterated(iterations), true);
  }

  // The direct method in double solved to `tolerance`: the converged reference.
  const RgbField& converged(const std::string& name, long n, double tolerance,
                            const FormFactorOptions& formFactor) {
    return *solvedByDirect(name, n, formFactor, convergedTo(tolerance), true);
  }

  // The references configuration c will compare with, read or computed
  // now; false, without waiting, when another process computes one of them
  // (a shard then runs other configurations first: runExperiment). With
  // `wait`, it waits as reference() does. A failing computation is left to
  // the configuration's run, which records it.
  bool prepare(const RunConfig& c, const ExperimentSpec& spec, bool wait);

 private:
  struct Solve {
    std::string how;  // part of the key: "itK" or "tolT"
    JacobiOptions options;
  };
  static Solve iterated(int iterations);
  static Solve convergedTo(double tolerance);

  // Direct in double on scene (name, n) with `formFactor`, solved as
  // `solve` says, kept under its name and the form factor's rule, threshold
  // and tolerance. Null only without `wait`, while another process computes it.
  const RgbField* solvedByDirect(const std::string& name, long n,
                                 const FormFactorOptions& formFactor, const Solve& solve,
                                 bool wait);

  std::filesystem::path scenes_;
  std::string sceneKey_;
  GeneratedScene scene_;
  std::map<std::string, RgbField> reference_;  // by iterations (or tolerance) and form factor
  ReferenceStore store_;
};

}  // namespace radfmm
