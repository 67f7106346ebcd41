// `radfmm solve --visibility` from the command line (issue 12, part 5): bad
// values exit 2 with one line naming the option and write nothing; auto's
// decision is printed and recorded; rays with nothing in between give the
// same CSV as none, byte for byte.

#include <nlohmann/json.hpp>

#include "cli_fixture.hpp"

namespace {

using namespace radfmm::testing;

constexpr int kExitInput = 2;  // InputError

class CliVisibility : public Cli {
 protected:
  RunResult solve(const std::string& sceneFile, const std::string& extra,
                  const std::string& out = "r.csv") const {
    return run("solve --scene " + sceneFile + " --n 200 --iterations 2 --out " +
               (dir_ / out).string() + " " + extra);
  }
  std::string source(const std::string& name) const {
    return std::string(RADFMM_SOURCE_DIR) + "/scenes/" + name + ".json";
  }
};

TEST_F(CliVisibility, BadValuesExitTwoNamingTheOption) {
  const fs::path file = write("s.json", scene(kPlate + "," + kOpposite));
  for (const std::string bad :
       {"--visibility ray", "--visibility ''", "--visibility-samples 0",
        "--visibility-samples 3", "--visibility-samples 289",
        "--visibility-samples 4 --visibility none",
        "--visibility-memory -1 --visibility rays", "--visibility-memory 1 --visibility none",
        "--visibility-grain blocks --visibility rays --method mlfmm",
        "--visibility-grain block --visibility rays --method direct",
        "--visibility-grain block --visibility none --method mlfmm"}) {
    const RunResult r = solve(file.string(), bad);
    EXPECT_EQ(r.exitCode, kExitInput) << bad << ": " << r.err;
    const std::string option = bad.substr(0, bad.find(' '));
    EXPECT_NE(r.err.find(option), std::string::npos) << bad << ": " << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << bad << ": " << r.err;
    EXPECT_FALSE(fs::exists(dir_ / "r.csv")) << bad;
  }
}

// Two facing plates: nothing can occlude. rays casts rays and finds no
// occluded pair, so its CSV is none's, byte for byte; auto proves it and
// casts none.
TEST_F(CliVisibility, NothingInBetweenGivesNonesResultAndAutoProvesIt) {
  const fs::path file = write("s.json", scene(kPlate + "," + kOpposite));
  ASSERT_EQ(solve(file.string(), "--visibility none", "none.csv").exitCode, 0);
  const RunResult rays =
      solve(file.string(), "--visibility rays --metrics " + (dir_ / "m.json").string(), "rays.csv");
  ASSERT_EQ(rays.exitCode, 0) << rays.err;
  EXPECT_EQ(slurp(dir_ / "none.csv"), slurp(dir_ / "rays.csv"));
  const auto m = nlohmann::json::parse(slurp(dir_ / "m.json"));
  EXPECT_GT(m["visibility"]["rays"].get<long long>(), 0);
  EXPECT_EQ(m["visibility"]["pairs_hidden"].get<long long>(), 0);
  const RunResult autoRun = solve(
      file.string(), "--visibility auto --metrics " + (dir_ / "a.json").string(), "auto.csv");
  ASSERT_EQ(autoRun.exitCode, 0) << autoRun.err;
  EXPECT_NE(autoRun.err.find("visibility auto: none, proved"), std::string::npos) << autoRun.err;
  EXPECT_EQ(slurp(dir_ / "none.csv"), slurp(dir_ / "auto.csv"));
  const auto a = nlohmann::json::parse(slurp(dir_ / "a.json"));
  EXPECT_EQ(a["visibility"]["decision"], "none");
}

// The default is none (the solve command says why): no ray is cast.
TEST_F(CliVisibility, DefaultIsNone) {
  const RunResult c = solve(source("c"), "--metrics " + (dir_ / "c.json").string(), "c.csv");
  ASSERT_EQ(c.exitCode, 0) << c.err;
  const auto m = nlohmann::json::parse(slurp(dir_ / "c.json"));
  EXPECT_EQ(m["visibility"]["mode"], "none");
  EXPECT_EQ(m["visibility"]["decision"], "none");
}

// The shipped scenes: A proved free of occlusion (so auto's result is
// none's), C needing rays, and the decision on the solve's first lines.
TEST_F(CliVisibility, AutoDecidesNoneForAAndRaysForC) {
  const RunResult a =
      solve(source("a"), "--visibility auto --metrics " + (dir_ / "a.json").string(), "a.csv");
  ASSERT_EQ(a.exitCode, 0) << a.err;
  ASSERT_EQ(solve(source("a"), "--visibility none", "a_none.csv").exitCode, 0);
  EXPECT_EQ(slurp(dir_ / "a.csv"), slurp(dir_ / "a_none.csv"));
  EXPECT_EQ(nlohmann::json::parse(slurp(dir_ / "a.json"))["visibility"]["decision"], "none");
  const RunResult c =
      solve(source("c"), "--visibility auto --metrics " + (dir_ / "c.json").string(), "c.csv");
  ASSERT_EQ(c.exitCode, 0) << c.err;
  EXPECT_NE(c.err.find("visibility auto: rays for"), std::string::npos) << c.err;
  const auto m = nlohmann::json::parse(slurp(dir_ / "c.json"));
  EXPECT_EQ(m["visibility"]["decision"], "rays");
  EXPECT_GT(m["visibility"]["pairs_hidden"].get<long long>(), 0);
}

// mlfmm takes the rays auto asks for: its far node pairs are classified
// and the partial ones refined; the first lines and the metrics say so.
// (Order 1, one interpolation point per node, so that at N = 200 the far
// passes are cheaper than P2P for some pairs and the far field exists.)
TEST_F(CliVisibility, MlfmmClassifiesItsFarFieldOnC) {
  const RunResult ml = solve(source("c"),
                             "--visibility auto --method mlfmm --leaf-size 8 --order 1 --metrics " +
                                 (dir_ / "ml.json").string(),
                             "c_ml.csv");
  ASSERT_EQ(ml.exitCode, 0) << ml.err;
  EXPECT_EQ(ml.err.find("IGNORED"), std::string::npos) << ml.err;
  EXPECT_NE(ml.err.find("visibility far field: "), std::string::npos) << ml.err;
  const auto m = nlohmann::json::parse(slurp(dir_ / "ml.json"));
  EXPECT_EQ(m["visibility"]["decision"], "rays");
  EXPECT_GT(m["visibility"]["far_field"]["interactions"].get<long long>(), 0);
  EXPECT_TRUE(m["parameters"].contains("far_visibility"));
}

// A box method takes them: its far field is classified, and the solve's
// first lines and the metrics give each class's share and the rays.
TEST_F(CliVisibility, BoxMethodClassifiesItsFarFieldOnC) {
  const RunResult box = solve(source("c"),
                              "--visibility auto --method slfmm --boxes 4 --metrics " +
                                  (dir_ / "box.json").string(),
                              "c_box.csv");
  ASSERT_EQ(box.exitCode, 0) << box.err;
  EXPECT_NE(box.err.find("visibility far field: "), std::string::npos) << box.err;
  const auto m = nlohmann::json::parse(slurp(dir_ / "box.json"));
  EXPECT_EQ(m["visibility"]["decision"], "rays");
  const auto& far = m["visibility"]["far_field"];
  EXPECT_GT(far["interactions"].get<long long>(), 0);
  // Every far pair in exactly one class: the shares add up to 1 (to rounding)
  EXPECT_NEAR(far["share_visible"].get<double>() + far["share_hidden"].get<double>() +
                  far["share_partial"].get<double>(),
              1.0, 1e-12);
  EXPECT_GT(far["rays"].get<long long>(), 0);
}

}  // namespace
