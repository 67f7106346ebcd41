// radfmm_bench_gate: the pass/fail gate of `make bench-compare`.
//
// Google Benchmark's compare.py prints how two benchmark runs differ and
// computes a Mann-Whitney U test, but it always exits 0 and ignores user
// counters. This tool supplies the verdict:
//
//   merge  pools the JSON of several rounds of one binary (run interleaved
//          with the other binary) into one file for compare.py, with the
//          median over all pooled repetitions as its aggregate;
//   check  reads compare.py's --dump_to_json report and the two pooled
//          files, prints a verdict table and exits 1 when
//            - a benchmark's median real time is more than --threshold slower
//              and the U test's two-sided p-value (compare.py's) is below
//              --alpha, or
//            - a counter whose name contains "error" grew:
//              head > base * (1 + --err-rtol) + --err-atol, or
//            - a head run reported an error (SkipWithError).
//
// Exit codes: 0 pass, 1 regression, 2 bad input or usage.

#include <fmt/core.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cctype>
#include <cmath>
#include <fstream>
#include <iterator>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace {

using nlohmann::json;

constexpr int kExitPass = 0;
constexpr int kExitRegression = 1;
constexpr int kExitInput = 2;

struct InputError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Google Benchmark writes a non-finite counter (a cv of 0/0, an error that
// became NaN) as a bare NaN or Infinity, which strict JSON parsers reject and
// Python's accepts. Quote them outside strings; numberOf() reads them back.
std::string quoteNonFinite(const std::string& text) {
  static const std::vector<std::string> kTokens = {"-Infinity", "Infinity", "-NaN", "NaN"};
  std::string out;
  out.reserve(text.size());
  bool inString = false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (inString) {
      out += c;
      if (c == '\\' && i + 1 < text.size())
        out += text[++i];
      else if (c == '"')
        inString = false;
      continue;
    }
    if (c == '"') inString = true;
    const auto token = std::find_if(kTokens.begin(), kTokens.end(), [&](const std::string& t) {
      return text.compare(i, t.size(), t) == 0;
    });
    if (token != kTokens.end()) {
      out += '"' + *token + '"';
      i += token->size() - 1;
    } else {
      out += c;
    }
  }
  return out;
}

// A counter's value: a JSON number, or a quoted non-finite one.
std::optional<double> numberOf(const json& value) {
  if (value.is_number()) return value.get<double>();
  if (!value.is_string()) return std::nullopt;
  const std::string s = value.get<std::string>();
  if (s == "NaN" || s == "-NaN") return std::numeric_limits<double>::quiet_NaN();
  if (s == "Infinity") return std::numeric_limits<double>::infinity();
  if (s == "-Infinity") return -std::numeric_limits<double>::infinity();
  return std::nullopt;
}

json readJson(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError("cannot open " + path);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  try {
    return json::parse(quoteNonFinite(text));
  } catch (const json::parse_error& e) {
    throw InputError(path + ": " + e.what());
  }
}

void writeJson(const std::string& path, const json& value) {
  std::ofstream out(path);
  out << value.dump(2) << '\n';
  if (!out) throw InputError("cannot write " + path);
}

bool isAggregate(const json& run) { return run.value("run_type", "") == "aggregate"; }

double median(std::vector<double> v) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::sort(v.begin(), v.end());
  const std::size_t m = v.size() / 2;
  return v.size() % 2 == 1 ? v[m] : 0.5 * (v[m - 1] + v[m]);
}

// Counters are the numeric members of a run that Google Benchmark does not
// write itself; the gate watches those whose name contains "error".
bool isErrorCounter(const std::string& key, const json& value) {
  static const std::vector<std::string> kReserved = {"error_occurred", "error_message"};
  if (!numberOf(value)) return false;
  if (std::find(kReserved.begin(), kReserved.end(), key) != kReserved.end()) return false;
  std::string lower = key;
  std::transform(lower.begin(), lower.end(), lower.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return lower.find("error") != std::string::npos;
}

// The repetitions of each benchmark, by run_name, in first-seen order.
struct Runs {
  std::vector<std::string> order;
  std::map<std::string, std::vector<json>> byName;
};

Runs collectRuns(const json& file) {
  Runs runs;
  for (const json& run : file.value("benchmarks", json::array())) {
    if (isAggregate(run)) continue;
    const std::string name = run.value("run_name", run.value("name", ""));
    auto [it, inserted] = runs.byName.try_emplace(name);
    if (inserted) runs.order.push_back(name);
    it->second.push_back(run);
  }
  return runs;
}

// Pool the repetitions of every round into one file, the median over the
// pool as the only aggregate (what compare.py -a prints).
int merge(const std::string& outPath, const std::vector<std::string>& inPaths) {
  json out;
  Runs pooled;
  for (const std::string& path : inPaths) {
    const json file = readJson(path);
    if (out.is_null()) out["context"] = file.value("context", json::object());
    const Runs runs = collectRuns(file);
    for (const std::string& name : runs.order) {
      auto [it, inserted] = pooled.byName.try_emplace(name);
      if (inserted) pooled.order.push_back(name);
      it->second.insert(it->second.end(), runs.byName.at(name).begin(), runs.byName.at(name).end());
    }
  }
  json benchmarks = json::array();
  for (const std::string& name : pooled.order) {
    std::vector<json>& runs = pooled.byName.at(name);
    for (std::size_t i = 0; i < runs.size(); ++i) {
      runs[i]["repetitions"] = runs.size();
      runs[i]["repetition_index"] = i;
      benchmarks.push_back(runs[i]);
    }
  }
  for (const std::string& name : pooled.order) {
    const std::vector<json>& runs = pooled.byName.at(name);
    std::vector<double> real, cpu;
    for (const json& run : runs) {
      if (run.value("error_occurred", false)) continue;
      real.push_back(run.value("real_time", 0.0));
      cpu.push_back(run.value("cpu_time", 0.0));
    }
    if (real.empty()) continue;
    json agg = runs.front();
    for (const auto& [key, value] : runs.front().items())
      if (numberOf(value) && key != "family_index" && key != "per_family_instance_index" &&
          key != "threads" && key != "iterations")
        agg.erase(key);
    agg["name"] = name + "_median";
    agg["run_type"] = "aggregate";
    agg["aggregate_name"] = "median";
    agg["aggregate_unit"] = "time";
    agg["repetitions"] = runs.size();
    agg["real_time"] = median(real);
    agg["cpu_time"] = median(cpu);
    agg["time_unit"] = runs.front().value("time_unit", "ns");
    benchmarks.push_back(agg);
  }
  out["benchmarks"] = benchmarks;
  writeJson(outPath, out);
  return kExitPass;
}

struct GateOptions {
  std::string diffPath, basePath, headPath;
  double threshold = 0.10;
  double alpha = 0.05;
  // Error counters are bitwise repeatable for one binary, but move when a
  // commit reorders sums. Measured on the box benchmarks at N = 5000 between
  // a -march=native and a portable build (other vector width, no FMA; same
  // code): the methods' approximation errors (1e-6 to 1e-2) moved by up to
  // 2.6%, the float direct sum's rounding error (~1e-7, y of order 1) by up
  // to 5.5e-7 absolute (3x). Hence 5% relative, plus 1e-6 absolute (about 8
  // float ulps at 1): less than either is reordering noise, while a real
  // accuracy regression (wrong K, radius or fit cutoff) moves errors by
  // factors.
  double errRtol = 0.05;
  double errAtol = 1e-6;
};

// compare.py's report entry for each benchmark's raw repetitions.
struct TimeDiff {
  std::string unit;
  std::vector<double> base, head;
  bool haveUtest = false;
  double pvalue = 1.0;
};

std::map<std::string, TimeDiff> readDiff(const json& report) {
  if (!report.is_array()) throw InputError("compare.py report is not a JSON array");
  std::map<std::string, TimeDiff> diffs;
  for (const json& entry : report) {
    if (isAggregate(entry)) continue;  // also skips OVERALL_GEOMEAN
    TimeDiff d;
    d.unit = entry.value("time_unit", "");
    for (const json& m : entry.value("measurements", json::array())) {
      d.base.push_back(m.value("real_time", 0.0));
      d.head.push_back(m.value("real_time_other", 0.0));
    }
    const json utest = entry.value("utest", json::object());
    if (utest.contains("time_pvalue") && utest["time_pvalue"].is_number()) {
      d.haveUtest = true;
      d.pvalue = utest["time_pvalue"].get<double>();
    }
    diffs[entry.value("name", "")] = d;
  }
  return diffs;
}

// The largest value of each error counter over a benchmark's repetitions.
std::map<std::string, double> maxErrorCounters(const std::vector<json>& runs) {
  std::map<std::string, double> counters;
  for (const json& run : runs)
    for (const auto& [key, value] : run.items()) {
      if (!isErrorCounter(key, value)) continue;
      const double v = *numberOf(value);
      auto [it, inserted] = counters.try_emplace(key, v);
      // NaN wins: an error that became NaN must not hide behind a max.
      if (!inserted && (std::isnan(v) || v > it->second)) it->second = v;
    }
  return counters;
}

std::string formatTime(double t, const std::string& unit) {
  return std::isnan(t) ? "-" : fmt::format("{:.4g} {}", t, unit);
}

int check(const GateOptions& opt) {
  const std::map<std::string, TimeDiff> diffs = readDiff(readJson(opt.diffPath));
  const Runs base = collectRuns(readJson(opt.basePath));
  const Runs head = collectRuns(readJson(opt.headPath));

  std::vector<std::string> failures;
  int compared = 0;
  constexpr const char* kRow = "{:<34} {:>13} {:>13} {:>9} {:>9}  {}\n";
  fmt::print(kRow, "benchmark / error counter", "base", "head", "change", "p-value", "verdict");
  fmt::print("{}\n", std::string(100, '-'));

  // Every head benchmark in order, then those the head no longer has.
  std::vector<std::string> names = head.order;
  for (const std::string& name : base.order)
    if (!head.byName.count(name)) names.push_back(name);

  for (const std::string& name : names) {
    const bool inBase = base.byName.count(name) > 0, inHead = head.byName.count(name) > 0;
    if (!inBase || !inHead) {
      fmt::print(kRow, name, "", "", "", "",
                 inBase ? "gone from head (not gated)" : "new (no base)");
      continue;
    }
    const std::vector<json>& headRuns = head.byName.at(name);
    const bool headErrored = std::any_of(headRuns.begin(), headRuns.end(), [](const json& r) {
      return r.value("error_occurred", false);
    });
    if (headErrored) {
      fmt::print(kRow, name, "", "", "", "", "FAIL: head run reported an error");
      failures.push_back(name + ": head run reported an error");
      continue;
    }
    const auto d = diffs.find(name);
    if (d == diffs.end()) {
      fmt::print(kRow, name, "", "", "", "", "not in compare.py's report (time unit differs?)");
      failures.push_back(name + ": not compared");
      continue;
    }
    ++compared;

    // Time: median of the pooled repetitions, significance from the U test.
    const double b = median(d->second.base), h = median(d->second.head);
    const double change = h / b - 1.0;
    const bool significant = d->second.haveUtest && d->second.pvalue < opt.alpha;
    std::string verdict = "ok";
    if (change > opt.threshold && significant) {
      verdict = fmt::format("FAIL: > {:+.0f}% slower, significant", 100 * opt.threshold);
      failures.push_back(fmt::format("{}: median {:+.1f}% slower (p = {:.2g})", name, 100 * change,
                                     d->second.pvalue));
    } else if (change > opt.threshold) {
      verdict = "ok (slower, but not significant)";
    } else if (change < -opt.threshold && significant) {
      verdict = "ok (faster)";
    }
    if (!d->second.haveUtest) verdict += " [no U test: too few repetitions]";
    fmt::print(kRow, name, formatTime(b, d->second.unit), formatTime(h, d->second.unit),
               fmt::format("{:+.1f}%", 100 * change),
               d->second.haveUtest ? fmt::format("{:.4f}", d->second.pvalue) : "-", verdict);

    // Error counters: the worst repetition of each side.
    const auto baseErrors = maxErrorCounters(base.byName.at(name));
    for (const auto& [counter, hv] : maxErrorCounters(headRuns)) {
      const auto bv = baseErrors.find(counter);
      if (bv == baseErrors.end()) {
        fmt::print(kRow, "  " + counter, "-", fmt::format("{:.4g}", hv), "", "", "new counter");
        continue;
      }
      const double allowed = bv->second * (1.0 + opt.errRtol) + opt.errAtol;
      const bool grew = std::isnan(hv) ? !std::isnan(bv->second) : hv > allowed;
      const double rel = bv->second != 0.0 ? hv / bv->second - 1.0 : (hv == 0.0 ? 0.0 : INFINITY);
      fmt::print(kRow, "  " + counter, fmt::format("{:.6g}", bv->second), fmt::format("{:.6g}", hv),
                 fmt::format("{:+.3g}%", 100 * rel), "", grew ? "FAIL: error grew" : "ok");
      if (grew)
        failures.push_back(
            fmt::format("{}: {} grew from {:.17g} to {:.17g}", name, counter, bv->second, hv));
    }
  }

  fmt::print("{}\n", std::string(100, '-'));
  if (failures.empty()) {
    fmt::print("bench gate: PASS ({} benchmarks compared)\n", compared);
    return kExitPass;
  }
  fmt::print("bench gate: FAIL ({} failures; {} benchmarks compared)\n", failures.size(), compared);
  for (const std::string& f : failures) fmt::print("  {}\n", f);
  return kExitRegression;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"radfmm_bench_gate: pass/fail gate over Google Benchmark's compare.py"};
  app.require_subcommand(1);

  std::string outPath;
  std::vector<std::string> inPaths;
  auto* mergeCmd = app.add_subcommand("merge", "pool the JSON of several rounds into one file");
  mergeCmd->add_option("--out", outPath, "pooled JSON to write")->required();
  mergeCmd->add_option("inputs", inPaths, "Google Benchmark JSON of each round")->required();

  GateOptions opt;
  auto* checkCmd =
      app.add_subcommand("check", "verdict from compare.py's report; exit 1 on regression");
  checkCmd->add_option("--diff", opt.diffPath, "compare.py --dump_to_json output")->required();
  checkCmd->add_option("--base", opt.basePath, "pooled base JSON")->required();
  checkCmd->add_option("--head", opt.headPath, "pooled head JSON")->required();
  checkCmd->add_option("--threshold", opt.threshold, "relative median slowdown that fails")
      ->capture_default_str();
  checkCmd->add_option("--alpha", opt.alpha, "U-test significance level")->capture_default_str();
  checkCmd->add_option("--err-rtol", opt.errRtol, "relative growth allowed to error counters")
      ->capture_default_str();
  checkCmd->add_option("--err-atol", opt.errAtol, "absolute growth allowed to error counters")
      ->capture_default_str();

  try {
    app.parse(argc, argv);
    if (*mergeCmd) return merge(outPath, inPaths);
    return check(opt);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? kExitPass : kExitInput;
  } catch (const InputError& e) {
    fmt::print(stderr, "radfmm_bench_gate: error: {}\n", e.what());
    return kExitInput;
  } catch (const json::exception& e) {
    fmt::print(stderr, "radfmm_bench_gate: malformed JSON: {}\n", e.what());
    return kExitInput;
  }
}
