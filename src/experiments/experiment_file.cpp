#include "experiments/experiment_file.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <fstream>
#include <functional>
#include <map>
#include <optional>
#include <set>
#include <sstream>

#include "core/error.hpp"
#include "methods/make_operator.hpp"
#include "methods/mlfmm.hpp"
#include "scene/json_reader.hpp"

namespace radfmm {

namespace {

constexpr int kFormatVersion = 1;
// QUICK=1 keeps this many of the smallest sizes when "quick_n" is absent.
constexpr size_t kQuickSizes = 2;

std::vector<long> integers(const JsonField& f, long minimum) {
  std::vector<long> out;
  for (const auto& e : f.array()) {
    const long v = static_cast<long>(e.integer());
    if (v < minimum) e.fail(fmt::format("must be >= {}", minimum));
    out.push_back(v);
  }
  if (out.empty()) f.fail("must not be empty");
  return out;
}

std::vector<std::string> strings(const JsonField& f) {
  std::vector<std::string> out;
  for (const auto& e : f.array()) out.push_back(e.string());
  if (out.empty()) f.fail("must not be empty");
  return out;
}

std::vector<double> numbers(const JsonField& f) {
  std::vector<double> out;
  for (const auto& e : f.array()) out.push_back(e.number());
  if (out.empty()) f.fail("must not be empty");
  return out;
}

// One axis of the parameter grid: applies value k to a configuration.
struct Axis {
  size_t size;
  std::function<void(RunConfig&, size_t)> apply;
};

template <typename T, typename Parse, typename Set>
Axis axisOf(const JsonField& f, std::vector<T> values, Parse parse, Set set) {
  // Parse every value now, so a bad name fails before any run.
  for (const auto& v : values) {
    try {
      parse(v);
    } catch (const InputError& e) {
      f.fail(e.what());
    }
  }
  return {values.size(), [values, parse, set](RunConfig& c, size_t k) { set(c, parse(values[k])); }};
}

std::vector<RunConfig> expand(const RunConfig& base, const std::vector<std::string>& scenes,
                              const std::vector<long>& sizes, const std::vector<std::string>& methods,
                              const std::vector<long>& threads, const std::vector<Axis>& axes) {
  std::vector<RunConfig> out;
  std::set<std::string> seen;
  for (const auto& scene : scenes) {
    for (long n : sizes) {
      for (const auto& method : methods) {
        for (long t : threads) {
          RunConfig c = base;
          c.scene = scene;
          c.n = n;
          c.method.method = method;
          c.threads = static_cast<int>(t);
          // Cartesian product of the axes, odometer order
          std::vector<size_t> index(axes.size(), 0);
          while (true) {
            RunConfig v = c;
            for (size_t a = 0; a < axes.size(); ++a) axes[a].apply(v, index[a]);
            if (seen.insert(configKey(v)).second) out.push_back(v);
            size_t a = 0;
            while (a < axes.size() && ++index[a] == axes[a].size) index[a++] = 0;
            if (a == axes.size()) break;
          }
        }
      }
    }
  }
  return out;
}

}  // namespace

ExperimentSpec parseExperiment(const std::string& text, const std::string& sourceName) {
  const nlohmann::json json = parseJsonText(text, sourceName);
  const JsonField root(json, "", sourceName);
  root.requireObject({"format", "version", "name", "description", "scenes", "n", "quick_n",
                      "methods", "iterations", "repetitions", "timed_applies", "timing_rounds",
                      "method_max_n",
                      "threads", "direct_max_n", "sample_error", "converged_max_n",
                      "converged_tol", "parameters"});
  if (root.at("format").string() != "radfmm-experiment") {
    root.at("format").fail("must be \"radfmm-experiment\"");
  }
  if (root.at("version").integer() != kFormatVersion) {
    root.at("version").fail(fmt::format("version {} is not supported (this radfmm reads {})",
                                        root.at("version").integer(), kFormatVersion));
  }
  ExperimentSpec spec;
  spec.name = root.at("name").string();
  if (auto d = root.find("description")) spec.description = d->string();
  const auto scenes = strings(root.at("scenes"));
  const auto sizes = integers(root.at("n"), 1);
  std::vector<long> quick = sizes;
  std::sort(quick.begin(), quick.end());
  // Erase, not resize: only ever shrinks (and GCC 12 warns of resize's growing path)
  if (quick.size() > kQuickSizes) quick.erase(quick.begin() + static_cast<long>(kQuickSizes), quick.end());
  if (auto q = root.find("quick_n")) quick = integers(*q, 1);
  const auto methods = strings(root.at("methods"));
  for (const auto& m : methods) {
    if (std::find(methodNames().begin(), methodNames().end(), m) == methodNames().end()) {
      root.at("methods").fail(fmt::format("unknown method '{}'", m));
    }
  }
  RunConfig base;
  if (auto r = root.find("repetitions")) spec.repetitions = static_cast<int>(r->integer());
  if (spec.repetitions < 1) root.at("repetitions").fail("must be >= 1");
  std::vector<long> threads = {0};
  if (auto t = root.find("threads")) threads = integers(*t, 0);
  if (auto d = root.find("direct_max_n")) spec.directMaxN = static_cast<long>(d->integer());
  if (auto s = root.find("sample_error")) spec.sampleError = static_cast<long>(s->integer());
  if (auto t = root.find("timed_applies")) {
    spec.timedApplies = static_cast<int>(t->integer());
    if (spec.timedApplies < 1) t->fail("must be >= 1");
  }
  if (auto t = root.find("timing_rounds")) {
    spec.timingRounds = static_cast<int>(t->integer());
    if (spec.timingRounds < 1 || spec.timingRounds > kMaxTimingRounds) {
      t->fail(fmt::format("must be in [1, {}]", kMaxTimingRounds));
    }
  }
  if (auto c = root.find("converged_max_n")) spec.convergedMaxN = static_cast<long>(c->integer());
  if (auto c = root.find("converged_tol")) {
    spec.convergedTol = c->number();
    if (!(spec.convergedTol > 0.0) || !(spec.convergedTol < 1.0)) c->fail("must be in (0, 1)");
  }
  // A method's largest N: one for every scene, or one per scene (a scene
  // left out has no limit), keyed by (method, scene)
  std::map<std::pair<std::string, std::string>, long> methodMaxN;
  if (auto m = root.find("method_max_n")) {
    if (!m->json().is_object()) m->fail("must be an object {\"method\": N or {\"scene\": N}}");
    for (const auto& [name, value] : m->json().items()) {
      const JsonField f = m->at(name);
      if (std::find(methods.begin(), methods.end(), name) == methods.end()) {
        f.fail(fmt::format("'{}' is not one of this file's methods", name));
      }
      if (!value.is_object()) {
        for (const auto& scene : scenes) methodMaxN[{name, scene}] = static_cast<long>(f.integer());
        continue;
      }
      for (const auto& [scene, limit] : value.items()) {
        const JsonField g = f.at(scene);
        if (std::find(scenes.begin(), scenes.end(), scene) == scenes.end()) {
          g.fail(fmt::format("'{}' is not one of this file's scenes", scene));
        }
        methodMaxN[{name, scene}] = static_cast<long>(g.integer());
      }
    }
  }

  // Parameter grids; "iterations" may be one number or a list
  std::vector<Axis> axes;
  if (auto it = root.find("iterations")) {
    const auto list = it->json().is_array() ? integers(*it, 1)
                                            : std::vector<long>{static_cast<long>(it->integer())};
    if (list.front() < 1) it->fail("must be >= 1");
    axes.push_back(axisOf(*it, list, [](long v) { return v; },
                          [](RunConfig& c, long v) { c.iterations = static_cast<int>(v); }));
  }
  std::optional<JsonField> farRuleField, bandField;  // checked against each configuration below
  if (auto p = root.find("parameters")) {
    p->requireObject({"precision", "form_factor", "polygon_threshold", "far_rule", "boxes", "proxies", "checks", "checks_per_proxy", "radius",
                      "fit_cutoff", "s_proxy", "s_check", "r_proxy", "r_check",
                      "leaf_size", "order", "theta", "mixed_tol", "m2l", "band"});
    if (p->has("checks") && p->has("checks_per_proxy")) {
      p->at("checks").fail("give \"checks\" or \"checks_per_proxy\", not both");
    }
    const auto same = [](const auto& v) { return v; };
    if (auto f = p->find("precision")) {
      axes.push_back(axisOf(*f, strings(*f), parsePrecision,
                            [](RunConfig& c, Precision v) { c.method.precision = v; }));
    }
    if (auto f = p->find("form_factor")) {
      axes.push_back(axisOf(*f, strings(*f), parseFormFactorRule,
                            [](RunConfig& c, FormFactorRule v) { c.method.formFactor.rule = v; }));
    }
    if (auto f = p->find("polygon_threshold")) {
      const auto thresholds = numbers(*f);
      for (double t : thresholds) {
        if (!(t > 0.0)) f->fail(fmt::format("{} is not a positive number of source sizes", t));
      }
      axes.push_back(axisOf(*f, thresholds, same,
                            [](RunConfig& c, double v) { c.method.formFactor.threshold = v; }));
    }
    if (auto f = p->find("far_rule")) {
      farRuleField = f;
      axes.push_back(axisOf(*f, strings(*f), parseFarRule,
                            [](RunConfig& c, FarRule v) { c.method.formFactor.farRule = v; }));
    }
    if (auto f = p->find("boxes")) {
      axes.push_back(axisOf(*f, integers(*f, 0), same,
                            [](RunConfig& c, long v) { c.method.box.boxes = static_cast<int>(v); }));
    }
    if (auto f = p->find("proxies")) {
      axes.push_back(axisOf(*f, integers(*f, 1), same,
                            [](RunConfig& c, long v) { c.method.box.surfaces.proxies = v; }));
    }
    if (auto f = p->find("checks")) {
      axes.push_back(axisOf(*f, integers(*f, 1), same,
                            [](RunConfig& c, long v) { c.method.box.surfaces.checks = v; }));
    }
    if (auto f = p->find("radius")) {
      axes.push_back(axisOf(*f, numbers(*f), same,
                            [](RunConfig& c, double v) { c.method.box.surfaces.radius = v; }));
    }
    if (auto f = p->find("fit_cutoff")) {
      axes.push_back(axisOf(*f, numbers(*f), same,
                            [](RunConfig& c, double v) { c.method.box.fitCutoff = v; }));
    }
    if (auto f = p->find("s_proxy")) {
      axes.push_back(axisOf(*f, strings(*f), parseSProxy,
                            [](RunConfig& c, SProxyStrategy v) { c.method.box.surfaces.sProxy = v; }));
    }
    if (auto f = p->find("s_check")) {
      axes.push_back(axisOf(*f, strings(*f), parseSCheck,
                            [](RunConfig& c, SCheckStrategy v) { c.method.box.surfaces.sCheck = v; }));
    }
    if (auto f = p->find("r_proxy")) {
      axes.push_back(axisOf(*f, strings(*f), parseRProxy,
                            [](RunConfig& c, RProxyStrategy v) { c.method.box.surfaces.rProxy = v; }));
    }
    if (auto f = p->find("r_check")) {
      axes.push_back(axisOf(*f, strings(*f), parseRCheck,
                            [](RunConfig& c, RCheckStrategy v) { c.method.box.surfaces.rCheck = v; }));
    }
    // mlfmm's parameters, each value checked as `solve` checks its option
    // (validate names --leaf-size, --order, --theta or --mixed-tol)
    const auto mlfmmValue = [](auto set) {
      return [set](auto v) {
        MlfmmOptions o;
        set(o, v);
        validate(o);
        return v;
      };
    };
    if (auto f = p->find("leaf_size")) {
      axes.push_back(axisOf(*f, integers(*f, 1),
                            mlfmmValue([](MlfmmOptions& o, long v) { o.leafSize = static_cast<int>(v); }),
                            [](RunConfig& c, long v) { c.method.mlfmm.leafSize = static_cast<int>(v); }));
    }
    if (auto f = p->find("order")) {
      axes.push_back(axisOf(*f, integers(*f, 1),
                            mlfmmValue([](MlfmmOptions& o, long v) { o.order = static_cast<int>(v); }),
                            [](RunConfig& c, long v) { c.method.mlfmm.order = static_cast<int>(v); }));
    }
    if (auto f = p->find("theta")) {
      axes.push_back(axisOf(*f, numbers(*f), mlfmmValue([](MlfmmOptions& o, double v) { o.theta = v; }),
                            [](RunConfig& c, double v) { c.method.mlfmm.theta = v; }));
    }
    if (auto f = p->find("mixed_tol")) {
      axes.push_back(axisOf(*f, numbers(*f),
                            mlfmmValue([](MlfmmOptions& o, double v) { o.mixedTolerance = v; }),
                            [](RunConfig& c, double v) { c.method.mlfmm.mixedTolerance = v; }));
    }
    if (auto f = p->find("m2l")) {
      // --m2l's values, at its default tolerance
      const auto mode = [](const std::string& v) {
        MlfmmOptions o;
        setM2lMode(o, v, kDefaultM2lRankTolerance);
        return v;
      };
      axes.push_back(axisOf(*f, strings(*f), mode, [](RunConfig& c, const std::string& v) {
        setM2lMode(c.method.mlfmm, v, kDefaultM2lRankTolerance);
      }));
    }
    if (auto f = p->find("band")) {
      bandField = f;
      axes.push_back(axisOf(*f, strings(*f), parseBandModel,
                            [](RunConfig& c, BandModel v) { c.method.mlfmm.band = v; }));
    }
    // Last, so that it sees the proxies of this configuration.
    if (auto f = p->find("checks_per_proxy")) {
      axes.push_back(axisOf(*f, integers(*f, 1), same, [](RunConfig& c, long v) {
        c.method.box.surfaces.checks = v * c.method.box.surfaces.proxies;
      }));
    }
  }
  spec.configs = expand(base, scenes, sizes, methods, threads, axes);
  spec.quickConfigs = expand(base, scenes, quick, methods, threads, axes);
  // The moment far rule: the polygon rule by its tolerance, direct or mlfmm
  if (farRuleField) {
    for (const RunConfig& c : spec.configs) {
      try {
        checkFarRule(c.method.formFactor);
        checkFarRuleMethod(c.method.method, c.method.formFactor);
      } catch (const InputError& e) {
        farRuleField->fail(e.what());
      }
    }
  }
  // The band's model: mlfmm under the polygon rule's band (the box methods ignore it)
  if (bandField) {
    for (const RunConfig& c : spec.configs) {
      if (c.method.method != "mlfmm") continue;
      try {
        checkBandOption(bandModelName(c.method.mlfmm.band), c.method.method, c.method.formFactor, false);
      } catch (const InputError& e) {
        bandField->fail(e.what());
      }
    }
  }
  // Methods too slow for the largest sizes stop at their own limit
  const auto tooLarge = [&](const RunConfig& c) {
    const auto it = methodMaxN.find({c.method.method, c.scene});
    return it != methodMaxN.end() && c.n > it->second;
  };
  std::erase_if(spec.configs, tooLarge);
  std::erase_if(spec.quickConfigs, tooLarge);
  return spec;
}

ExperimentSpec loadExperiment(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) throw InputError(file.string() + ": cannot open the experiment file");
  std::stringstream ss;
  ss << in.rdbuf();
  return parseExperiment(ss.str(), file.string());
}

}  // namespace radfmm
