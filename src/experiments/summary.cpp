#include "experiments/summary.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>

#include "analysis/power_law.hpp"
#include "core/atomic_file.hpp"
#include "experiments/repeat_interval.hpp"
#include "methods/method_descriptor.hpp"

namespace radfmm {

// The result columns after the configuration's; see summary.hpp.
const std::vector<std::string>& resultColumns() {
  static const std::vector<std::string> columns = {
      "status", "setup_s", "apply_median_s", "apply_q1_s", "apply_q3_s", "timed_applies",
      "timing_rounds", "apply_lo_s", "apply_hi_s", "apply_log_se", "apply_drift_sd", "apply_drift_from",
      "extrapolated", "error_reference", "max_abs", "mean_abs", "rel_l2", "conv_tol",
      "conv_iterations", "conv_max_abs", "conv_mean_abs", "conv_rel_l2", "direct_sum",
      "setup_bytes", "near_exact_s", "near_exact_pairs", "load1_before", "load1_after",
      "other_runnable", "remeasured", "loaded", "cpu", "other_cpu", "shard", "commit", "dirty",
      "date"};
  return columns;
}

const char* summaryHeader() {
  static const std::string header = [] {
    std::string h =
        "experiment,scene,n_requested,n,method,precision,form_factor,polygon_threshold,"
        "iterations,threads,boxes,k,proxies,checks,radius,fit_cutoff,s_proxy,s_check,r_proxy,"
        "r_check,leaf_size,order,theta,mixed_tol";
    for (const auto& c : resultColumns()) h += "," + c;
    // Added after the rest (issue 11's --far-rule), so that the columns
    // before it keep their places in older summaries' readers
    h += ",far_rule";
    // And mlfmm's M2L (issue 11: per-offset became the default), after it
    h += ",m2l,m2l_tol";
    return h;
  }();
  return header.c_str();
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
                     fmt::format("{},{},{},{},{},{},{},{}", value(c, "s_proxy"), value(c, "s_check"),
                                 value(c, "r_proxy"), value(c, "r_check"), value(c, "leaf_size"),
                                 value(c, "order"), value(c, "theta"), value(c, "mixed_tol")));
}

std::string replaceAll(std::string s, const std::string& from, const std::string& to) {
  for (size_t at = s.find(from); at != std::string::npos; at = s.find(from, at + to.size())) {
    s.replace(at, from.size(), to);
  }
  return s;
}

}  // namespace

void writeSummary(const ExperimentSpec& spec, const std::vector<RunConfig>& configs,
                  const std::filesystem::path& runs, const std::filesystem::path& out,
                  const RunDrift& drift) {
  // Every run's JSON, and what extrapolation needs
  std::vector<nlohmann::json> rows(configs.size());
  std::map<std::pair<std::string, long>, long> reached;  // (scene, n) -> N reached
  for (size_t k = 0; k < configs.size(); ++k) {
    rows[k] = readRun(runs / (configKey(configs[k]) + ".json"));
    if (!rows[k].is_null() && rows[k].value("status", "") == "ok") {
      reached[{configs[k].scene, configs[k].n}] = rows[k]["result"]["n_reached"].get<long>();
    }
  }
  // The CPU of each run (shards may run on different machines): the most
  // common one overall, and per (scene, n) among the runs there
  const auto cpuOf = [&](size_t k) -> std::string {
    if (rows[k].is_null() || rows[k].value("status", "") != "ok") return "";
    return rows[k]["provenance"].value("cpu", "");
  };
  const auto mostCommon = [&](const auto& keep) {
    std::map<std::string, int> count;
    for (size_t k = 0; k < configs.size(); ++k) {
      if (!cpuOf(k).empty() && keep(configs[k])) ++count[cpuOf(k)];
    }
    std::string best;
    for (const auto& [cpu, n] : count) {
      if (best.empty() || n > count[best]) best = cpu;
    }
    return best;
  };
  const std::string mainCpu = mostCommon([](const RunConfig&) { return true; });
  // The between-round spread per (scene, method), pooled over its runs
  // (experiments/repeat_interval.hpp)
  std::map<std::pair<std::string, std::string>, PooledRoundSpread> spread;
  const auto group = [](const RunConfig& c) { return std::make_pair(c.scene, c.method.method); };
  for (size_t k = 0; k < configs.size(); ++k) {
    if (rows[k].is_null() || rows[k].value("status", "") != "ok") continue;
    spread[group(configs[k])].add(roundMedians(rows[k]["result"]));
  }
  // The reported interval and log error of run k's result r, times `scale`
  // extraHalf: a log half-width of another error, added in quadrature (an extrapolation's)
  const auto interval = [&](size_t k, const nlohmann::json& r, double scale, auto& col,
                            double extraHalf = 0.0) {
    if (!r.contains("apply_log_error")) return;  // a run from before timing rounds: no interval
    const PooledRoundSpread& pool = spread[group(configs[k])];
    const RepeatInterval i =
        repeatInterval(r["apply_median_seconds"].get<double>() * scale, r["apply_log_error"].get<double>(),
                       r.value("timing_rounds", 1), pool.sd(), pool.tDof(), drift.logSd);
    const double median = r["apply_median_seconds"].get<double>() * scale;
    const double half = std::hypot(std::log(i.hi / median), extraHalf);
    col["apply_lo_s"] = fmt::format("{:.6g}", median * std::exp(-half));
    col["apply_hi_s"] = fmt::format("{:.6g}", median * std::exp(half));
    col["apply_log_se"] = fmt::format("{:.6g}", i.logError);
    if (drift.logSd > 0.0) {
      col["apply_drift_sd"] = fmt::format("{:.6g}", drift.logSd);
      col["apply_drift_from"] = drift.commit.substr(0, 12);
    }
  };
  // Direct is extrapolated only from runs on the CPU of the runs it is
  // compared with: the measured direct runs that could stand in for c,
  // ascending in N
  const auto measuredDirect = [&](const RunConfig& c) {
    std::string cpu = mostCommon([&](const RunConfig& d) { return d.scene == c.scene && d.n == c.n; });
    if (cpu.empty()) cpu = mainCpu;
    std::vector<size_t> series;
    for (size_t k = 0; k < configs.size(); ++k) {
      const RunConfig& d = configs[k];
      if (cpuOf(k) != cpu) continue;
      if (!methodDescriptor(d.method.method).reference || d.scene != c.scene || d.threads != c.threads ||
          d.method.precision != c.method.precision ||
          d.method.formFactor.rule != c.method.formFactor.rule ||
          d.method.formFactor.threshold != c.method.formFactor.threshold ||
          d.method.formFactor.farRule != c.method.formFactor.farRule || d.n > spec.directMaxN ||
          rows[k].is_null() || rows[k].value("status", "") != "ok") {
        continue;
      }
      series.push_back(k);
    }
    std::sort(series.begin(), series.end(),
              [&](size_t a, size_t b) { return configs[a].n < configs[b].n; });
    return series;
  };
  // The log half-width an extrapolation from N0 to N adds: the measured
  // runs' own exponent b +- h (fitted over the upper half of their sizes,
  // as fit-exponents does) may differ from the 2 assumed, by up to
  // |b - 2| + h, so t(N) may be off by (N / N0)^that. Fewer than three
  // sizes give no interval for b: 0, and the row says so by its
  // extrapolated flag alone.
  const auto extrapolationHalf = [&](const std::vector<size_t>& series, double n, double n0) {
    std::vector<double> x, y, se;
    for (size_t j = fitRangeStart(series.size()); j < series.size(); ++j) {
      const auto& r = rows[series[j]]["result"];
      x.push_back(r["n_reached"].get<double>());
      y.push_back(r["apply_median_seconds"].get<double>());
      se.push_back(r.value("apply_log_error", std::nan("")));
    }
    if (x.size() < 3) return 0.0;
    const PowerLawFit fit = fitPowerLaw(x, y, se);
    return std::log(n / n0) * (std::abs(fit.exponent - 2.0) + fit.halfWidth95);
  };

  std::string text = std::string(summaryHeader()) + "\n";
  for (size_t k = 0; k < configs.size(); ++k) {
    const RunConfig& c = configs[k];
    const nlohmann::json key = toJson(c);
    std::string line = spec.name + "," + configColumns(key);
    const nlohmann::json& run = rows[k];
    std::map<std::string, std::string> col;  // result columns; absent ones stay empty
    const auto provenance = [&](const nlohmann::json& prov) {
      col["cpu"] = replaceAll(value(prov, "cpu"), ",", ";");  // a CSV field
      col["other_cpu"] = value(prov, "cpu") != mainCpu ? "1" : "0";
      col["commit"] = value(prov, "git_commit");
      col["dirty"] = value(prov, "git_dirty");
      col["date"] = value(prov, "date");
    };
    std::string n, boxes;
    col["extrapolated"] = "0";
    if (methodDescriptor(c.method.method).reference && c.n > spec.directMaxN) {
      // Extrapolated from the measured throughput of the largest direct run
      n = std::to_string(reached.count({c.scene, c.n}) ? reached[{c.scene, c.n}] : c.n);
      col["status"] = "missing";
      col["extrapolated"] = "1";
      if (const std::vector<size_t> series = measuredDirect(c); !series.empty()) {
        const nlohmann::json* d = &rows[series.back()];  // the largest measured run
        const auto& r = (*d)["result"];
        const double n0 = r["n_reached"].get<double>();
        const double scale = (std::stod(n) / n0) * (std::stod(n) / n0);
        const auto scaled = [&](const char* key) {
          return r.contains(key) ? fmt::format("{:.6g}", r[key].get<double>() * scale) : "";
        };
        col["status"] = "extrapolated";
        col["apply_median_s"] = scaled("apply_median_seconds");
        col["apply_q1_s"] = scaled("apply_q1_seconds");
        col["apply_q3_s"] = scaled("apply_q3_seconds");
        // a scale leaves log errors alone; the extrapolation adds its own
        interval(series.back(), r, scale, col, extrapolationHalf(series, std::stod(n), n0));
        col["timing_rounds"] = value(r, "timing_rounds");
        provenance((*d)["provenance"]);
      }
    } else if (run.is_null()) {
      col["status"] = "missing";
    } else if (run.value("status", "") != "ok") {
      col["status"] = "failed";
      provenance(run["provenance"]);
    } else {
      const auto& r = run["result"];
      const auto& e = r["error"];
      n = value(r, "n_reached");
      boxes = value(r["parameters"], "boxes");
      col["status"] = "ok";
      col["setup_s"] = value(r, "setup_seconds");
      col["apply_median_s"] = value(r, "apply_median_seconds");
      col["apply_q1_s"] = value(r, "apply_q1_seconds");
      col["apply_q3_s"] = value(r, "apply_q3_seconds");
      col["timed_applies"] = r.contains("apply_seconds") ? std::to_string(r["apply_seconds"].size()) : "";
      col["timing_rounds"] = value(r, "timing_rounds");
      interval(k, r, 1.0, col);
      col["error_reference"] = value(e, "reference");
      col["max_abs"] = value(e["all"], "max_abs");
      col["mean_abs"] = value(e["all"], "mean_abs");
      col["rel_l2"] = value(e["all"], "rel_l2");
      if (r.contains("converged_error") && !r["converged_error"].is_null()) {
        const auto& v = r["converged_error"];
        col["conv_tol"] = value(v, "tolerance");
        col["conv_iterations"] = v.contains("failed") ? "failed" : value(v, "iterations");
        if (v.contains("all")) {
          col["conv_max_abs"] = value(v["all"], "max_abs");
          col["conv_mean_abs"] = value(v["all"], "mean_abs");
          col["conv_rel_l2"] = value(v["all"], "rel_l2");
        }
      }
      if (methodDescriptor(c.method.method).boxes) {
        col["direct_sum"] = r["parameters"].value("direct_sum", false) ? "1" : "0";
      }
      col["setup_bytes"] = value(r, "setup_bytes");
      if (run.contains("shard")) col["shard"] = value(run["shard"], "text");
      // The exact near field's own stage and stored pairs (polygon form factor)
      col["near_exact_s"] = r["stages"].contains("near-exact") ? value(r["stages"], "near-exact") : "";
      col["near_exact_pairs"] = value(r["parameters"], "near_exact_pairs");
      if (r.contains("load")) {
        const auto& l = r["load"];
        col["load1_before"] = value(l, "load1_before");
        col["load1_after"] = value(l, "load1_after");
        col["other_runnable"] = value(l, "other_runnable");
        col["remeasured"] = l.value("remeasured", false) ? "1" : "0";
        col["loaded"] = l.value("loaded", false) ? "1" : "0";
      }
      provenance(run["provenance"]);
    }
    line = replaceAll(replaceAll(line, "{N}", n), "{K}", boxes);
    for (const auto& name : resultColumns()) line += "," + col[name];
    line += "," + std::string(farRuleName(c.method.formFactor.farRule));
    line += "," + value(key, "m2l") + "," + value(key, "m2l_tol");
    text += line + "\n";
  }
  writeFileAtomically(out, [&](std::ostream& os) { os << text; });
}

}  // namespace radfmm
