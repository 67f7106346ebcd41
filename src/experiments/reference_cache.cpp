// The scene and direct references an experiment run keeps (reference_cache.hpp).

#include "experiments/reference_cache.hpp"

#include <fmt/format.h>

#include <optional>

#include "methods/make_operator.hpp"
#include "scene/scene_file.hpp"

namespace radfmm {

const GeneratedScene& ReferenceCache::scene(const std::string& name, long n) {
  const auto key = fmt::format("{}/{}", name, n);
  if (sceneKey_ != key) {
    scene_ = generateScene(loadScene(scenes_ / (name + ".json")), n);
    sceneKey_ = key;
    reference_.clear();
  }
  return scene_;
}

bool ReferenceCache::prepare(const RunConfig& c, const ExperimentSpec& spec, bool wait) {
  try {
    if (c.n <= spec.directMaxN &&
        !solvedByDirect(c.scene, c.n, c.method.formFactor, iterated(c.iterations), wait)) {
      return false;
    }
    if (c.n <= spec.convergedMaxN &&
        !solvedByDirect(c.scene, c.n, c.method.formFactor, convergedTo(spec.convergedTol), wait)) {
      return false;
    }
  } catch (const std::exception&) {
    return true;
  }
  return true;
}

ReferenceCache::Solve ReferenceCache::iterated(int iterations) {
  return {fmt::format("it{}", iterations), {.iterations = iterations}};
}

ReferenceCache::Solve ReferenceCache::convergedTo(double tolerance) {
  return {fmt::format("tol{}", tolerance), {.tolerance = tolerance, .maxIterations = kConvergedCap}};
}

const RgbField* ReferenceCache::solvedByDirect(const std::string& name, long n,
                                               const FormFactorOptions& formFactor,
                                               const Solve& solve, bool wait) {
  // The moment far rule appended (the point rule's keys, and the stored
  // references named by them, stay those made before it)
  const auto key = fmt::format("{}/{}/{}/{}{}", solve.how, formFactorRuleName(formFactor.rule),
                               formFactor.threshold, formFactor.nearTol,
                               momentBase(formFactor) ? "/far-moment" : "");
  // The references kept are of the scene kept: (name, n) first, so that a
  // reference of the previous N is never taken for this one's
  const GeneratedScene& s = scene(name, n);
  auto it = reference_.find(key);
  if (it == reference_.end()) {
    const std::string description = fmt::format(
        "direct double scene={} scene_file={} n={} patches={} iterations={} tolerance={} "
        "max_iterations={} form_factor={}",
        name, fileDigest(scenes_ / (name + ".json")), n, s.patches.size(),
        solve.options.iterations, solve.options.tolerance, solve.options.maxIterations, key);
    const auto rows = static_cast<long>(s.patches.size());
    const auto compute = [&] {
      MethodOptions direct;
      direct.precision = Precision::Double;
      direct.formFactor = formFactor;
      auto op = makeOperator(direct, s.patches);
      return solveJacobi(*op, s.patches, solve.options).radiosity;
    };
    std::optional<RgbField> solved =
        wait ? std::optional<RgbField>(store_.get(description, rows, compute))
             : store_.tryGet(description, rows, compute);
    if (!solved) return nullptr;
    it = reference_.emplace(key, std::move(*solved)).first;
  }
  return &it->second;
}

}  // namespace radfmm
