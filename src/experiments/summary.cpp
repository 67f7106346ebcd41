#include "experiments/summary.hpp"

#include <fmt/format.h>

#include <fstream>
#include <map>

#include "core/atomic_file.hpp"

namespace radfmm {

const char* summaryHeader() {
  return "experiment,scene,n_requested,n,method,precision,form_factor,polygon_threshold,"
         "iterations,threads,boxes,k,proxies,"
         "checks,radius,fit_cutoff,s_proxy,s_check,r_proxy,r_check,status,setup_s,"
         "apply_median_s,extrapolated,error_reference,max_abs,mean_abs,rel_l2,setup_bytes,"
         "near_exact_s,near_exact_pairs,commit,dirty,date";
}

namespace {

nlohmann::json readRun(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) return nullptr;
  try {
    return nlohmann::json::parse(in);
  } catch (const std::exception&) {
    return nullptr;
  }
}

std::string value(const nlohmann::json& j, const char* key) {
  if (!j.contains(key) || j[key].is_null()) return "";
  const auto& v = j[key];
  if (v.is_string()) return v.get<std::string>();
  if (v.is_number_float()) return fmt::format("{:.6g}", v.get<double>());
  return v.dump();
}

std::string configColumns(const nlohmann::json& c) {
  return fmt::format("{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}", value(c, "scene"),
                     value(c, "n"), "{N}", value(c, "method"), value(c, "precision"),
                     value(c, "form_factor"), value(c, "polygon_threshold"),
                     value(c, "iterations"), value(c, "threads"), value(c, "boxes"), "{K}",
                     value(c, "proxies"), value(c, "checks"), value(c, "radius"),
                     value(c, "fit_cutoff"),
                     fmt::format("{},{},{},{}", value(c, "s_proxy"), value(c, "s_check"),
                                 value(c, "r_proxy"), value(c, "r_check")));
}

std::string replaceAll(std::string s, const std::string& from, const std::string& to) {
  for (size_t at = s.find(from); at != std::string::npos; at = s.find(from, at + to.size())) {
    s.replace(at, from.size(), to);
  }
  return s;
}

}  // namespace

void writeSummary(const ExperimentSpec& spec, const std::vector<RunConfig>& configs,
                  const std::filesystem::path& runs, const std::filesystem::path& out) {
  // Every run's JSON, and what extrapolation needs
  std::vector<nlohmann::json> rows(configs.size());
  std::map<std::pair<std::string, long>, long> reached;  // (scene, n) -> N reached
  for (size_t k = 0; k < configs.size(); ++k) {
    rows[k] = readRun(runs / (configKey(configs[k]) + ".json"));
    if (!rows[k].is_null() && rows[k].value("status", "") == "ok") {
      reached[{configs[k].scene, configs[k].n}] = rows[k]["result"]["n_reached"].get<long>();
    }
  }
  const auto measuredDirect = [&](const RunConfig& c) -> const nlohmann::json* {
    const nlohmann::json* best = nullptr;
    long bestN = 0;
    for (size_t k = 0; k < configs.size(); ++k) {
      const RunConfig& d = configs[k];
      if (d.method.method != "direct" || d.scene != c.scene || d.threads != c.threads ||
          d.method.precision != c.method.precision ||
          d.method.formFactor.rule != c.method.formFactor.rule ||
          d.method.formFactor.threshold != c.method.formFactor.threshold || d.n > spec.directMaxN ||
          rows[k].is_null() || rows[k].value("status", "") != "ok" || d.n <= bestN) {
        continue;
      }
      best = &rows[k];
      bestN = d.n;
    }
    return best;
  };

  std::string text = std::string(summaryHeader()) + "\n";
  for (size_t k = 0; k < configs.size(); ++k) {
    const RunConfig& c = configs[k];
    std::string line = spec.name + "," + configColumns(toJson(c));
    const nlohmann::json& run = rows[k];
    if (c.method.method == "direct" && c.n > spec.directMaxN) {
      // Extrapolated from the measured throughput of the largest direct run
      const nlohmann::json* d = measuredDirect(c);
      const auto n = reached.count({c.scene, c.n}) ? reached[{c.scene, c.n}] : c.n;
      std::string tail = "missing,,,1,,,,,,,,,,";
      if (d != nullptr) {
        const double n0 = (*d)["result"]["n_reached"].get<double>();
        const double t0 = (*d)["result"]["apply_median_seconds"].get<double>();
        const double t = t0 * (static_cast<double>(n) / n0) * (static_cast<double>(n) / n0);
        const auto& prov = (*d)["provenance"];
        tail = fmt::format("extrapolated,,{:.6g},1,,,,,,,,{},{},{}", t, value(prov, "git_commit"),
                           value(prov, "git_dirty"), value(prov, "date"));
      }
      line = replaceAll(replaceAll(line, "{N}", std::to_string(n)), "{K}", "");
      text += line + "," + tail + "\n";
      continue;
    }
    if (run.is_null()) {
      text += replaceAll(replaceAll(line, "{N}", ""), "{K}", "") + ",missing,,,0,,,,,,,,,,\n";
      continue;
    }
    const auto& prov = run["provenance"];
    if (run.value("status", "") != "ok") {
      text += replaceAll(replaceAll(line, "{N}", ""), "{K}", "") +
              fmt::format(",failed,,,0,,,,,,,,{},{},{}\n", value(prov, "git_commit"),
                          value(prov, "git_dirty"), value(prov, "date"));
      continue;
    }
    const auto& r = run["result"];
    const auto& e = r["error"];
    line = replaceAll(line, "{N}", value(r, "n_reached"));
    line = replaceAll(line, "{K}", value(r["parameters"], "boxes"));
    // The exact near field's own stage and stored pairs (polygon form factor)
    const std::string nearExact = r["stages"].contains("near-exact") ? value(r["stages"], "near-exact") : "";
    text += line + fmt::format(",ok,{},{},0,{},{},{},{},{},{},{},{},{},{}\n", value(r, "setup_seconds"),
                               value(r, "apply_median_seconds"), value(e, "reference"),
                               value(e["all"], "max_abs"), value(e["all"], "mean_abs"),
                               value(e["all"], "rel_l2"), value(r, "setup_bytes"), nearExact,
                               value(r["parameters"], "near_exact_pairs"),
                               value(prov, "git_commit"), value(prov, "git_dirty"),
                               value(prov, "date"));
  }
  writeFileAtomically(out, [&](std::ostream& os) { os << text; });
}

}  // namespace radfmm
