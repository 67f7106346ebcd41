#include "experiments/runner.hpp"

#include <fmt/format.h>
#include <omp.h>

#include <algorithm>
#include <fstream>
#include <map>

#include "analysis/sampled_error.hpp"
#include "core/atomic_file.hpp"
#include "core/build_info.hpp"
#include "core/timer.hpp"
#include "experiments/summary.hpp"
#include "io/provenance_json.hpp"
#include "scene/generate.hpp"
#include "scene/scene_file.hpp"
#include "solver/jacobi.hpp"

namespace radfmm {

namespace {

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const size_t m = v.size() / 2;
  return v.size() % 2 ? v[m] : 0.5 * (v[m - 1] + v[m]);
}

std::string clock(double seconds) {
  const long s = static_cast<long>(seconds + 0.5);
  return s >= 3600 ? fmt::format("{}:{:02}:{:02}", s / 3600, (s / 60) % 60, s % 60)
                   : fmt::format("{}:{:02}", s / 60, s % 60);
}

// Scenes and direct references, kept while the configurations that use them run.
class Cache {
 public:
  explicit Cache(std::filesystem::path scenes) : scenes_(std::move(scenes)) {}

  const GeneratedScene& scene(const std::string& name, long n) {
    const auto key = fmt::format("{}/{}", name, n);
    if (sceneKey_ != key) {
      scene_ = generateScene(loadScene(scenes_ / (name + ".json")), n);
      sceneKey_ = key;
      reference_.clear();
    }
    return scene_;
  }

  // The direct method in double with the same iterations and form factor: the reference.
  const RgbField& reference(const std::string& name, long n, int iterations,
                            const FormFactorOptions& formFactor) {
    const auto key = fmt::format("{}/{}/{}", iterations, formFactorRuleName(formFactor.rule),
                                 formFactor.threshold);
    auto it = reference_.find(key);
    if (it == reference_.end()) {
      const GeneratedScene& s = scene(name, n);
      MethodOptions direct;
      direct.precision = Precision::Double;
      direct.formFactor = formFactor;
      auto op = makeOperator(direct, s.patches);
      it = reference_
               .emplace(key, solveJacobi(*op, s.patches, {.iterations = iterations}).radiosity)
               .first;
    }
    return it->second;
  }

 private:
  std::filesystem::path scenes_;
  std::string sceneKey_;
  GeneratedScene scene_;
  std::map<std::string, RgbField> reference_;  // by iterations and form factor
};

nlohmann::json runOne(const RunConfig& c, const ExperimentSpec& spec, Cache& cache) {
  omp_set_num_threads(c.threads > 0 ? c.threads : omp_get_num_procs());
  const GeneratedScene& scene = cache.scene(c.scene, c.n);
  const Patches& p = scene.patches;

  // Setup, then the solves
  Timer setupTimer;
  auto op = makeOperator(c.method, p);
  const double setup = setupTimer.seconds();
  std::vector<double> applies;
  std::map<std::string, std::vector<double>> stages;
  JacobiResult result;
  for (int rep = 0; rep < spec.repetitions; ++rep) {
    result = solveJacobi(*op, p, {.iterations = c.iterations});
    for (const auto& it : result.iterations) {
      applies.push_back(it.applySeconds);
      for (const auto& s : it.stages) stages[s.name].push_back(s.seconds);
    }
  }
  nlohmann::json stageMedians = nlohmann::json::object();
  for (const auto& [name, v] : stages) stageMedians[name] = median(v);

  // Errors: end to end against direct where affordable, else one apply on samples
  nlohmann::json error;
  if (c.n <= spec.directMaxN) {
    error = toJson(compareRadiosity(result.radiosity, cache.reference(c.scene, c.n, c.iterations, c.method.formFactor)));
    error["reference"] = "direct";
  } else {
    error = toJson(sampledApplyError(*op, p, result.radiosity, spec.sampleError,
                                     c.method.formFactor));
    error["reference"] = "sampled-apply";
  }
  return {{"n_reached", p.size()},
          {"setup_seconds", setup},
          {"apply_seconds", applies},
          {"apply_median_seconds", median(applies)},
          {"stages", stageMedians},
          {"error", error},
          {"parameters", op->parameters()},
          {"setup_bytes", op->setupBytes()}};
}

bool reusable(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) return false;
  try {
    const auto j = nlohmann::json::parse(in);
    const auto& prov = j.at("provenance");
    return j.at("status") == "ok" && prov.at("git_commit") == gitCommit() &&
           prov.at("git_dirty") == gitDirty();
  } catch (const std::exception&) {
    return false;  // unreadable: run again
  }
}

}  // namespace

RunnerReport runExperiment(const ExperimentSpec& spec, const RunnerOptions& options) {
  namespace fs = std::filesystem;
  const std::vector<RunConfig>& configs = options.quick ? spec.quickConfigs : spec.configs;
  const fs::path dir = options.quick ? options.results / "quick" / spec.name
                                     : options.results / spec.name;
  fs::create_directories(dir / "runs");
  Cache cache(options.scenes);
  RunnerReport report;
  Timer total;
  double ranSeconds = 0.0;
  std::vector<fs::path> files;

  // Direct runs above direct_max_n are not run: the summary extrapolates them
  std::vector<const RunConfig*> todo;
  for (const auto& c : configs) {
    if (c.method.method == "direct" && c.n > spec.directMaxN) continue;
    todo.push_back(&c);
    files.push_back(dir / "runs" / (configKey(c) + ".json"));
  }
  for (size_t k = 0; k < todo.size(); ++k) {
    const RunConfig& c = *todo[k];
    const fs::path& file = files[k];
    if (!options.force && reusable(file)) {
      ++report.reused;
      continue;
    }
    const size_t left = todo.size() - k;
    const std::string eta =
        report.ran > 0 ? fmt::format(", about {} left", clock(ranSeconds / report.ran * left))
                       : "";
    fmt::print(stderr, "[{}/{}] {} (elapsed {}{})\n", k + 1, todo.size(), configLabel(c),
               clock(total.seconds()), eta);
    Timer timer;
    nlohmann::json run = {{"experiment", spec.name}, {"key", configKey(c)}, {"config", toJson(c)}};
    try {
      run["result"] = runOne(c, spec, cache);
      run["status"] = "ok";
    } catch (const std::exception& e) {
      run["status"] = "failed";
      run["message"] = e.what();
      ++report.failed;
      fmt::print(stderr, "  FAILED: {}\n", e.what());
    }
    run["provenance"] = provenanceJson();
    run["wall_seconds"] = timer.seconds();
    writeFileAtomically(file, [&](std::ostream& os) { os << run.dump(2) << "\n"; });
    ranSeconds += timer.seconds();
    ++report.ran;
  }
  report.summary = dir / "summary.csv";
  writeSummary(spec, configs, dir / "runs", report.summary);
  fmt::print(stderr, "{}: {} run, {} reused, {} failed in {}; summary {}\n", spec.name, report.ran,
             report.reused, report.failed, clock(total.seconds()), report.summary.string());
  return report;
}

}  // namespace radfmm
