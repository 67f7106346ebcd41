// The radfmm binary's numbers, not only its files: a radiosity against a
// closed form (a sign flip of the near-field correction or a two-sided
// source clamp must fail it), what the user is warned about, `compare` and
// `render` on a known difference, `furnace` on closed and open scenes,
// `run` on a tiny experiment, the chosen K and the OpenMP wait policy.

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <vector>

#include "cli_fixture.hpp"

namespace {

using namespace radfmm::testing;

// A floor (unit square at z = 0, facing +z, rho 0.5), a wall emitter (unit
// square at x = 0, facing +x, E = 1, rho 0) sharing the floor's edge x = 0,
// and a ceiling emitter (unit square at z = 1, E = 1, rho 0) facing +z:
// away from the floor, so with the one-sided kernel of Eq. (2) it gives
// the floor nothing (a two-sided clamp would give it F = 0.199825, the
// parallel plates' value). Nothing else reflects, so the floor's
// area-weighted mean radiosity is exactly rho F(floor -> wall), with F the
// closed form of two perpendicular unit squares with a common edge,
// 0.200044 (reference-data.md's catalogue; Howell C-14). The near pairs
// along the common edge are where the polygon rule's correction of the
// point rule acts (a sign flip of it moves the mean by 2x that correction).
constexpr double kPerpendicularSquares = 0.200044;
const std::string kFloor =
    R"({"type": "quad", "name": "floor", "reflectance": [0.5, 0.5, 0.5],
        "corners": [[0,0,0], [1,0,0], [1,1,0], [0,1,0]]})";
const std::string kFloorUpsideDown =
    R"({"type": "quad", "name": "floor", "reflectance": [0.5, 0.5, 0.5],
        "corners": [[0,0,0], [0,1,0], [1,1,0], [1,0,0]]})";
const std::string kWallLight =
    R"({"type": "quad", "name": "wall", "reflectance": [0, 0, 0], "emission": [1, 1, 1],
        "corners": [[0,0,0], [0,1,0], [0,1,1], [0,0,1]]})";
// A side wall (plane y = 0, facing +y) that the wall light reaches.
const std::string kSide =
    R"({"type": "quad", "name": "side", "reflectance": [0.5, 0.5, 0.5],
        "corners": [[0,0,0], [0,0,1], [1,0,1], [1,0,0]]})";
const std::string kCeilingLightFacingAway =
    R"({"type": "quad", "name": "ceiling", "reflectance": [0, 0, 0], "emission": [1, 1, 1],
        "corners": [[0,0,1], [1,0,1], [1,1,1], [0,1,1]]})";

// A result CSV as its header and rows of fields (no quoting in it).
struct CsvRows {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  size_t column(const std::string& name) const {
    const auto it = std::find(header.begin(), header.end(), name);
    EXPECT_NE(it, header.end()) << name;
    return static_cast<size_t>(it - header.begin());
  }
};

std::vector<std::string> splitCommas(const std::string& line) {
  std::vector<std::string> fields;
  std::stringstream ss(line);
  for (std::string f; std::getline(ss, f, ',');) fields.push_back(f);
  return fields;
}

CsvRows readCsv(const fs::path& file) {
  std::ifstream in(file);
  CsvRows t;
  std::string line;
  if (std::getline(in, line)) t.header = splitCommas(line);
  while (std::getline(in, line)) t.rows.push_back(splitCommas(line));
  return t;
}

void writeCsv(const fs::path& file, const CsvRows& t) {
  std::ofstream out(file);
  const auto join = [&](const std::vector<std::string>& fields) {
    for (size_t k = 0; k < fields.size(); ++k) out << (k ? "," : "") << fields[k];
    out << "\n";
  };
  join(t.header);
  for (const auto& r : t.rows) join(r);
}

// Area-weighted mean of the red radiosity over the patches with rho > 0.
double meanReflectorRadiosity(const fs::path& csv) {
  const CsvRows t = readCsv(csv);
  const size_t area = t.column("area"), rho = t.column("rho_r"), r = t.column("r_r");
  double weighted = 0.0, total = 0.0;
  for (const auto& row : t.rows) {
    if (std::stod(row[rho]) > 0.0) {
      weighted += std::stod(row[area]) * std::stod(row[r]);
      total += std::stod(row[area]);
    }
  }
  return weighted / total;
}

TEST_F(Cli, SolveMatchesTheClosedFormOfPerpendicularSquares) {
  const auto file = write("s.json", scene(kFloor + "," + kWallLight + "," + kCeilingLightFacingAway));
  // The default rule (polygon) and the point rule, both against the closed
  // form. Tolerances: the polygon rule's error is the midpoint rule over
  // the receivers, measured 2.7e-4 relative at N = 1,500 (bound 1%; a sign
  // flip of the near-field correction, point - (exact - point), is off by
  // about 7%); the point rule overestimates near the common edge, measured
  // +3.6% (bound: between 2% and 6%, so that it stays a distinct, checked
  // number).
  for (const char* rule : {"polygon", "point"}) {
    const fs::path out = dir_ / (std::string(rule) + ".csv");
    const RunResult r = run("solve -q --scene " + file.string() +
                            " --n 1500 --precision double --form-factor " + rule + " --out " +
                            out.string());
    ASSERT_EQ(r.exitCode, 0) << r.err;
    const double f = meanReflectorRadiosity(out) / 0.5;
    RecordProperty(std::string("F_") + rule, std::to_string(f));
    if (std::string(rule) == "polygon") {
      EXPECT_NEAR(f, kPerpendicularSquares, 1e-2 * kPerpendicularSquares);
    } else {
      EXPECT_GT(f, 1.02 * kPerpendicularSquares);
      EXPECT_LT(f, 1.06 * kPerpendicularSquares);
    }
  }
}

TEST_F(Cli, ABoxMethodMatchesTheClosedFormToo) {
  // SLFMM with its fitted far field and the polygon near field: within 1%
  // (measured 2.7e-4 relative, as direct: at K = 3 the floor and the wall
  // are near boxes almost everywhere).
  const auto file = write("s.json", scene(kFloor + "," + kWallLight + "," + kCeilingLightFacingAway));
  const fs::path out = dir_ / "r.csv";
  const RunResult r = run("solve --scene " + file.string() +
                          " --n 1500 --method slfmm --boxes 3 --out " + out.string());
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_NEAR(meanReflectorRadiosity(out) / 0.5, kPerpendicularSquares,
              1e-2 * kPerpendicularSquares);
  // The K it used is in the first lines
  EXPECT_NE(r.err.find("setup slfmm, K = 3 (--boxes)"), std::string::npos) << r.err;
}

// mlfmm with extra options on the perpendicular plates: the closed form
// within 1%, as SLFMM above; returns the metrics' parameters (empty, with a
// failure recorded, when the solve failed).
class CliMlfmmPlates : public Cli {
 protected:
  nlohmann::json solvePlates(const std::string& options) {
    const auto file = write("s.json", scene(kFloor + "," + kWallLight + "," + kCeilingLightFacingAway));
    const fs::path out = dir_ / "r.csv", metrics = dir_ / "m.json";
    const RunResult r = run("solve --scene " + file.string() + " --n 1500 --method mlfmm " + options +
                            " --out " + out.string() + " --metrics " + metrics.string());
    EXPECT_EQ(r.exitCode, 0) << r.err;
    if (r.exitCode != 0) return {};
    EXPECT_NEAR(meanReflectorRadiosity(out) / 0.5, kPerpendicularSquares, 1e-2 * kPerpendicularSquares);
    return nlohmann::json::parse(slurp(metrics))["parameters"];
  }
};

TEST_F(CliMlfmmPlates, TheSavedWorkOrderMatchesTheClosedForm) {
  // --mixed-order saved-work spends the same budget (1e-4 per receiver) in
  // another order; the metrics name the order used and show its survey (an
  // option read but not passed on would show none).
  const nlohmann::json p = solvePlates("--mixed-order saved-work");
  ASSERT_FALSE(p.is_null());
  const auto& mixed = p["mixed_criterion"];
  EXPECT_EQ(mixed["order"], "saved-work") << p.dump();
  // and it was used: breadth first surveys nothing (two plates have no
  // mixed pair, so no candidates either way; measured 756 node pairs surveyed)
  EXPECT_GT(mixed["survey_node_pairs_visited"].get<double>(), 0) << mixed.dump();
}

TEST_F(CliMlfmmPlates, PerOffsetM2lMatchesTheClosedForm) {
  // --m2l per-offset (the default) builds the shared-cube tree and its
  // truncated operators; the metrics show the mode, the shared cube and the
  // --m2l-tol given (an option read but not passed on would show the
  // default 1e-5).
  const nlohmann::json p = solvePlates("--m2l per-offset --m2l-tol 1e-6");
  ASSERT_FALSE(p.is_null());
  const auto& per = p["m2l_per_offset"];
  EXPECT_EQ(per["mode"], "per-offset") << per.dump();
  EXPECT_EQ(per["rank_tolerance"].get<double>(), 1e-6) << per.dump();
  EXPECT_TRUE(p["tree"]["shared_cube"].get<bool>());
}

TEST_F(CliMlfmmPlates, OnTheFlyM2lMatchesTheClosedForm) {
  // --m2l on-the-fly (no longer the default) keeps each class's own cube
  // and makes no operators: an option read but not passed on would show
  // per-offset and the shared cube
  const nlohmann::json p = solvePlates("--m2l on-the-fly");
  ASSERT_FALSE(p.is_null());
  const auto& per = p["m2l_per_offset"];
  EXPECT_EQ(per["mode"], "on-the-fly") << per.dump();
  EXPECT_FALSE(p["tree"]["shared_cube"].get<bool>());
  EXPECT_EQ(per["cost_share"].get<double>(), 1.0) << per.dump();
}

TEST_F(Cli, TheChosenKIsPrinted) {
  const auto file = write("s.json", scene(kFloor + "," + kWallLight));
  const RunResult r = run("solve --scene " + file.string() +
                          " --n 1500 --method pre-fmm-s --iterations 1 --out " +
                          (dir_ / "r.csv").string());
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_NE(r.err.find("setup pre-fmm-s, K = "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("(chosen by the cost model"), std::string::npos) << r.err;
}

TEST_F(Cli, WarnsWhenAShapeFacesAwayFromEveryEmitter) {
  // The floor's corners in the other order: its normal points down, away
  // from the wall light, and its radiosity is exactly 0.
  const auto file = write("s.json", scene(kFloorUpsideDown + "," + kWallLight + "," + kSide));
  const fs::path out = dir_ / "r.csv";
  const RunResult r = run("solve -q --scene " + file.string() + " --n 200 --out " + out.string());
  ASSERT_EQ(r.exitCode, 0) << r.err;  // a warning, not an error
  EXPECT_NE(r.err.find("warning: " + file.string() +
                       ": shape 'floor' faces away from every emitter"),
            std::string::npos)
      << r.err;
  EXPECT_EQ(r.err.find("shape 'side'"), std::string::npos) << r.err;
  const CsvRows t = readCsv(out);
  const size_t cz = t.column("cz"), nz = t.column("nz"), red = t.column("r_r");
  for (const auto& row : t.rows) {
    if (std::stod(row[cz]) == 0.0 && std::stod(row[nz]) < 0.0) {
      EXPECT_EQ(std::stod(row[red]), 0.0);
    }
  }
  // The right order: no warning
  const auto good = write("g.json", scene(kFloor + "," + kWallLight + "," + kSide));
  const RunResult g = run("solve -q --scene " + good.string() + " --n 200 --out " + out.string());
  ASSERT_EQ(g.exitCode, 0) << g.err;
  EXPECT_EQ(g.err.find("warning"), std::string::npos) << g.err;
}

TEST_F(Cli, WarnsWhenTheEmittersLightNothing) {
  // Only the ceiling light, facing away from the floor
  const auto file = write("s.json", scene(kFloor + "," + kCeilingLightFacingAway));
  const RunResult r = run("scene --scene " + file.string() + " --n 200 --out " +
                          (dir_ / "s.ply").string());
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_NE(r.err.find("the emitters light nothing"), std::string::npos) << r.err;
  const auto dark = write("d.json", scene(kFloor));
  const RunResult d = run("scene --scene " + dark.string() + " --n 200 --out " +
                          (dir_ / "s.ply").string());
  ASSERT_EQ(d.exitCode, 0) << d.err;
  EXPECT_NE(d.err.find("no shape emits"), std::string::npos) << d.err;
}

TEST_F(Cli, CompareAndRenderReportTheSameKnownDifference) {
  const auto file = write("s.json", scene(kPlate + "," + kOpposite));
  const fs::path a = dir_ / "a.csv", b = dir_ / "b.csv";
  ASSERT_EQ(run("solve -q --scene " + file.string() + " --n 200 --iterations 2 --out " +
                a.string()).exitCode, 0);
  // b = a with patch 5's red raised by 0.25 and patch 9's blue by 0.05 (the
  // CSV keeps 10 significant digits: the differences are exact far below
  // the 5 that compare prints)
  CsvRows t = readCsv(a);
  const size_t red = t.column("r_r"), blue = t.column("r_b");
  t.rows[5][red] = fmt::format("{:.17g}", std::stod(t.rows[5][red]) + 0.25);
  t.rows[9][blue] = fmt::format("{:.17g}", std::stod(t.rows[9][blue]) + 0.05);
  writeCsv(b, t);
  const auto n = static_cast<double>(t.rows.size());
  const RunResult c = run("compare " + b.string() + " " + a.string() + " --json " +
                          (dir_ / "e.json").string());
  ASSERT_EQ(c.exitCode, 0) << c.err;
  EXPECT_NE(c.out.find(fmt::format("{:<8} {:>12.4e} {:>12.4e}", "all", 0.25, 0.30 / (3 * n))),
            std::string::npos)
      << c.out;
  EXPECT_NE(c.out.find(fmt::format("{:<8} {:>12.4e} {:>12.4e}", "r", 0.25, 0.25 / n)),
            std::string::npos)
      << c.out;
  const RunResult r = run("render --scene " + file.string() + " --n 200 --width 32 --radiosity " +
                          b.string() + " --error-against " + a.string() + " --out " +
                          (dir_ / "e.png").string());
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_NE(r.err.find(fmt::format("max_abs {:.4e}, mean_abs {:.4e}", 0.25, 0.30 / (3 * n))),
            std::string::npos)
      << r.err;
}

TEST_F(Cli, FurnaceOnAClosedAndAnOpenScene) {
  const std::string scenes = std::string(RADFMM_SOURCE_DIR) + "/scenes/";
  // Closed (B closed, polygon rule): row sums within 1.5e-3 of 1 on
  // average, no open-scene note; -q keeps the summary
  const RunResult closed =
      run("furnace -q --scene " + scenes + "b_closed.json --n 600 --json " +
          (dir_ / "c.json").string());
  ASSERT_EQ(closed.exitCode, 0) << closed.err;
  EXPECT_NE(closed.out.find("row sums: min"), std::string::npos) << closed.out;
  EXPECT_NE(closed.out.find("furnace (rho 0.5, 6 steps"), std::string::npos) << closed.out;
  EXPECT_EQ(closed.out.find("open scene"), std::string::npos) << closed.out;
  EXPECT_NE(slurp(dir_ / "c.json").find("\"closed\": true"), std::string::npos);
  // Open (two facing plates): said on stdout and warned on stderr, exit 0
  const auto plates = write("s.json", scene(kPlate + "," + kOpposite));
  const RunResult open = run("furnace -q --scene " + plates.string() + " --n 200 --json " +
                             (dir_ / "o.json").string());
  ASSERT_EQ(open.exitCode, 0) << open.err;
  EXPECT_NE(open.out.find("open scene: mean row sum"), std::string::npos) << open.out;
  EXPECT_NE(open.err.find("furnace identity needs a closed scene"), std::string::npos) << open.err;
  EXPECT_NE(slurp(dir_ / "o.json").find("\"closed\": false"), std::string::npos);
}

TEST_F(Cli, RunATinyExperiment) {
  const auto file = write("t.json", R"({"format": "radfmm-experiment", "version": 1, "name": "t",
      "scenes": ["a"], "n": [300], "methods": ["direct", "slfmm"], "iterations": 2})");
  const std::string args = "run " + file.string() + " --results " + (dir_ / "results").string() +
                           " --scenes " + std::string(RADFMM_SOURCE_DIR) + "/scenes";
  const RunResult r = run(args);
  ASSERT_EQ(r.exitCode, 0) << r.err;
  const std::string summary = slurp(dir_ / "results" / "t" / "summary.csv");
  // A header and one row per configuration, each run
  ASSERT_FALSE(summary.empty()) << r.out << r.err;
  EXPECT_EQ(std::count(summary.begin(), summary.end(), '\n'), 3) << summary;
  EXPECT_NE(summary.find("direct"), std::string::npos) << summary;
  EXPECT_NE(summary.find("slfmm"), std::string::npos) << summary;
  EXPECT_EQ(summary.find("failed"), std::string::npos) << summary;
  // A missing scene folder fails the run with a non-zero status
  const RunResult bad = run("run " + file.string() + " --results " +
                            (dir_ / "results2").string() + " --scenes " + (dir_ / "none").string());
  EXPECT_NE(bad.exitCode, 0) << bad.err;
}

TEST_F(Cli, RunShardsMergeAndTheSummaryWaitsForAll) {
  const auto file = write("t.json", R"({"format": "radfmm-experiment", "version": 1, "name": "t",
      "scenes": ["a"], "n": [300, 400], "methods": ["direct", "slfmm"], "iterations": 2})");
  const std::string base = "run " + file.string() + " --results " + (dir_ / "results").string() +
                           " --scenes " + std::string(RADFMM_SOURCE_DIR) + "/scenes";
  const fs::path summary = dir_ / "results" / "t" / "summary.csv";
  // Bad shards: exit 2, one line naming the option, nothing run
  for (const std::string bad : {"2/2", "0/0", "-1/3", "x", "1/", "1/2/3"}) {
    const RunResult r = run(base + " --shard " + bad);
    EXPECT_EQ(r.exitCode, 2) << bad << ": " << r.err;
    EXPECT_EQ(r.err.rfind("radfmm: error: --shard '" + bad + "'", 0), 0u) << r.err;
    EXPECT_FALSE(fs::exists(dir_ / "results" / "t")) << bad;
  }
  const RunResult both = run(base + " --shard 0/2 --summary-only");
  EXPECT_EQ(both.exitCode, 2) << both.err;
  EXPECT_NE(both.err.find("--shard and --summary-only exclude each other"), std::string::npos);
  // Shard 0 of 2: half the configurations, no summary; --summary-only
  // then fails naming a missing one
  const RunResult first = run(base + " --shard 0/2");
  ASSERT_EQ(first.exitCode, 0) << first.err;
  EXPECT_NE(first.err.find("t shard 0/2: 2 run"), std::string::npos) << first.err;
  EXPECT_FALSE(fs::exists(summary));
  const RunResult early = run(base + " --summary-only");
  EXPECT_EQ(early.exitCode, 3) << early.err;
  EXPECT_NE(early.err.find("2 of 4 configurations have no run"), std::string::npos) << early.err;
  EXPECT_NE(early.err.find("a N=300 slfmm"), std::string::npos) << early.err;
  EXPECT_FALSE(fs::exists(summary));
  // Shard 1 runs the other half, nothing twice; then the summary has every row
  const RunResult second = run(base + " --shard 1/2");
  ASSERT_EQ(second.exitCode, 0) << second.err;
  EXPECT_NE(second.err.find("t shard 1/2: 2 run, 0 reused"), std::string::npos) << second.err;
  // ... and the direct references of both sizes, which shard 0 computed, it reads
  EXPECT_NE(first.err.find("direct references: 2 computed, 0 read"), std::string::npos) << first.err;
  EXPECT_NE(second.err.find("direct references: 0 computed, 2 read"), std::string::npos) << second.err;
  const RunResult last = run(base + " --summary-only");
  ASSERT_EQ(last.exitCode, 0) << last.err;
  const std::string text = slurp(summary);
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 5) << text;
  EXPECT_EQ(text.find(",missing,"), std::string::npos) << text;
  EXPECT_EQ(text.find(",failed,"), std::string::npos) << text;
  // Run whole again: every configuration reused
  const RunResult again = run(base);
  EXPECT_NE(again.err.find("0 run, 4 reused"), std::string::npos) << again.err;
}

TEST_F(Cli, OmpWaitPolicyIsPassiveWhenUnset) {
  // OMP_DISPLAY_ENV=verbose makes libgomp print its settings as it
  // initialises (before main), the binary re-executes itself with
  // OMP_WAIT_POLICY=passive, so the last block printed is the one it runs
  // with. libgomp shows an unset policy as 'PASSIVE' too, but spins
  // 300,000 times before sleeping: GOMP_SPINCOUNT '0' is what passive means
  // (measured with libgomp of GCC 12).
  const auto last = [](const std::string& text, const std::string& key) {
    const size_t at = text.rfind(key);
    return at == std::string::npos ? std::string("(missing)")
                                   : text.substr(at, text.find('\n', at) - at);
  };
  const RunResult r = run("--version", "env -u OMP_WAIT_POLICY OMP_DISPLAY_ENV=verbose");
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_EQ(last(r.err, "GOMP_SPINCOUNT = "), "GOMP_SPINCOUNT = '0'") << r.err;
  // A policy the user sets is kept
  const RunResult active = run("--version", "env OMP_WAIT_POLICY=active OMP_DISPLAY_ENV=verbose");
  ASSERT_EQ(active.exitCode, 0) << active.err;
  EXPECT_EQ(last(active.err, "OMP_WAIT_POLICY = "), "OMP_WAIT_POLICY = 'ACTIVE'") << active.err;
}

}  // namespace
