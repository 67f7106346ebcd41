// The radfmm binary end to end: a good solve writes its files, compare and
// --version work. Bad input of every kind is in test_cli_bad_input.cpp.

#include "cli_fixture.hpp"

namespace {

using namespace radfmm::testing;

TEST_F(Cli, SolveWritesResultMetricsAndMesh) {
  const auto file = write("s.json", scene(kPlate + "," + kOpposite));
  const RunResult r = run("solve --scene " + file.string() + " --n 200 --iterations 2 --out " +
                    (dir_ / "r.csv").string() + " --metrics " + (dir_ / "m.json").string() +
                    " --ply " + (dir_ / "s.ply").string());
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_TRUE(fs::exists(dir_ / "r.csv"));
  EXPECT_TRUE(fs::exists(dir_ / "m.json"));
  EXPECT_TRUE(fs::exists(dir_ / "s.ply"));
  const std::string csv = slurp(dir_ / "r.csv");
  EXPECT_EQ(csv.substr(0, csv.find('\n')),
            "id,cx,cy,cz,nx,ny,nz,area,rho_r,rho_g,rho_b,e_r,e_g,e_b,r_r,r_g,r_b");
  const std::string metrics = slurp(dir_ / "m.json");
  for (const char* key : {"\"setup_seconds\"", "\"apply_seconds\"", "\"update_sizes\"",
                          "\"git_commit\"", "\"peak_memory_bytes\"", "\"threads\""}) {
    EXPECT_NE(metrics.find(key), std::string::npos) << key;
  }
  // The same result compared with itself has zero error.
  const RunResult c = run("compare " + (dir_ / "r.csv").string() + " " + (dir_ / "r.csv").string());
  ASSERT_EQ(c.exitCode, 0) << c.err;
  EXPECT_NE(c.out.find("0.0000e+00"), std::string::npos) << c.out;
}

TEST_F(Cli, BoxMethodWithSampledApplyError) {
  const auto file = write("s.json", scene(kPlate + "," + kOpposite));
  const RunResult r = run(
      "solve --scene " + file.string() +
      " --n 2000 --method slfmm --boxes 4 --proxies 20 --checks 80 --s-proxy subset"
      " --s-check icosa-xyz --r-proxy icosa --r-check subset --iterations 2 --sample-error 50"
      " --out " + (dir_ / "r.csv").string() + " --metrics " + (dir_ / "m.json").string());
  ASSERT_EQ(r.exitCode, 0) << r.err;
  const std::string metrics = slurp(dir_ / "m.json");
  for (const char* key : {"\"sampled_apply_error\"", "\"s_fits\"", "\"r_fits\"",
                          "\"condition_number\"", "\"M2L\"", "\"P2P\"", "\"L2P\""}) {
    EXPECT_NE(metrics.find(key), std::string::npos) << key;
  }
  EXPECT_NE(r.err.find("sampled receivers"), std::string::npos) << r.err;
}

TEST_F(Cli, MlfmmCarryingTheBandReportsBothReferences) {
  // mlfmm's default under the polygon rule carries the band
  // (methods/band_model.hpp): its sampled error is against direct with the
  // rule and, beside it, against the moment rule it carries; --band sum
  // has the first alone. Both runs say which they did.
  const auto file = write("s.json", scene(kPlate + "," + kOpposite));
  for (const std::string band : {"carry", "sum"}) {
    const auto metrics = dir_ / ("m-" + band + ".json");
    const RunResult r = run("solve --scene " + file.string() + " --n 2000 --method mlfmm --band " + band +
                            " --iterations 2 --sample-error 50 --out " + (dir_ / "r.csv").string() +
                            " --metrics " + metrics.string());
    ASSERT_EQ(r.exitCode, 0) << r.err;
    const std::string m = slurp(metrics);
    EXPECT_NE(m.find("\"band_model\": \"" + band + "\""), std::string::npos) << band;
    EXPECT_EQ(m.find("\"against_moment_rule\"") != std::string::npos, band == "carry") << band;
    EXPECT_EQ(r.err.find("against --far-rule moment") != std::string::npos, band == "carry") << r.err;
  }
}

TEST_F(Cli, CompareRefusesDifferentScenes) {
  const auto file = write("s.json", scene(kPlate + "," + kOpposite));
  ASSERT_EQ(run("solve -q --scene " + file.string() + " --n 200 --iterations 1 --out " +
                (dir_ / "a.csv").string()).exitCode, 0);
  ASSERT_EQ(run("solve -q --scene " + file.string() + " --n 800 --iterations 1 --out " +
                (dir_ / "b.csv").string()).exitCode, 0);
  const RunResult c = run("compare " + (dir_ / "a.csv").string() + " " + (dir_ / "b.csv").string());
  EXPECT_NE(c.exitCode, 0);
  EXPECT_NE(c.err.find("patches"), std::string::npos) << c.err;
}

TEST_F(Cli, VersionNamesTheCommit) {
  const RunResult r = run("--version");
  EXPECT_EQ(r.exitCode, 0);
  EXPECT_NE(r.out.find("commit"), std::string::npos) << r.out;
}

class CliRender : public Cli {
 protected:
  void SetUp() override {
    Cli::SetUp();
    scene_ = write("s.json", scene(kPlate + "," + kOpposite));
    ASSERT_EQ(run("solve -q --scene " + scene_.string() + " --n 200 --iterations 2 --out " +
                  (dir_ / "r.csv").string()).exitCode, 0);
  }
  RunResult render(const std::string& args) {
    return run("render -q --scene " + scene_.string() + " --out " + (dir_ / "r.png").string() +
               " " + args);
  }
  fs::path scene_;
};

TEST_F(CliRender, WritesAPngOfTheAskedSize) {
  const RunResult r = render("--n 200 --radiosity " + (dir_ / "r.csv").string() +
                             " --width 64 --height 48 --samples 2 --smooth --gamma --boxes 2");
  ASSERT_EQ(r.exitCode, 0) << r.err;
  const std::string png = slurp(dir_ / "r.png");
  ASSERT_GT(png.size(), 24u);
  // IHDR: width and height big-endian at bytes 16 and 20.
  const auto be32 = [&](size_t at) {
    return (static_cast<unsigned char>(png[at]) << 24) |
           (static_cast<unsigned char>(png[at + 1]) << 16) |
           (static_cast<unsigned char>(png[at + 2]) << 8) | static_cast<unsigned char>(png[at + 3]);
  };
  EXPECT_EQ(png.substr(1, 3), "PNG");
  EXPECT_EQ(be32(16), 64);
  EXPECT_EQ(be32(20), 48);
}

TEST_F(CliRender, ErrorMapAndSurfaceViewsRun) {
  const std::string csv = (dir_ / "r.csv").string();
  EXPECT_EQ(render("--n 200 --radiosity " + csv + " --error-against " + csv + " --width 64")
                .exitCode, 0);
  const RunResult r = render("--n 200 --width 64 --boxes 2 --surface s-check --s-check icosa");
  EXPECT_EQ(r.exitCode, 0) << r.err;
  EXPECT_TRUE(fs::exists(dir_ / "r.png"));
}

TEST_F(CliRender, RefusesAnOutputThatIsNotPng) {
  const auto out = dir_ / "r.jpg";
  const RunResult r = run("render -q --scene " + scene_.string() + " --n 200 --out " + out.string());
  EXPECT_EQ(r.exitCode, 2) << r.err;
  EXPECT_NE(r.err.find(".png"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out));
}

struct BadRender {
  const char* name;
  std::string args;
  std::string expected;  // a piece of the message that names the problem
};

// What gtest prints for a case: its name and arguments, not a hex dump.
void PrintTo(const BadRender& b, std::ostream* os) { *os << b.name << ": render " << b.args; }

class CliRenderBad : public CliRender, public ::testing::WithParamInterface<BadRender> {};

TEST_P(CliRenderBad, ExitsTwoNamingTheProblemAndWritesNothing) {
  const BadRender& b = GetParam();
  std::string args = b.args;
  const std::string csv = (dir_ / "r.csv").string();
  for (size_t at; (at = args.find("RESULT")) != std::string::npos;) args.replace(at, 6, csv);
  const RunResult r = render(args);
  EXPECT_EQ(r.exitCode, 2) << r.err;  // InputError
  EXPECT_NE(r.err.find(b.expected), std::string::npos) << "stderr: " << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "r.png"));
}

INSTANTIATE_TEST_SUITE_P(
    Cases, CliRenderBad,
    ::testing::Values(
        BadRender{"MissingRadiosity", "--n 200 --radiosity /nonexistent/r.csv",
                  "/nonexistent/r.csv"},
        BadRender{"RadiosityOfAnotherN", "--n 800 --radiosity RESULT", "r.csv"},
        BadRender{"ErrorWithoutRadiosity", "--n 200 --error-against RESULT", "--radiosity"},
        BadRender{"SurfaceWithoutBoxes", "--n 200 --surface s-proxy", "--boxes"},
        BadRender{"UnknownSurface", "--n 200 --boxes 2 --surface q-proxy", "--surface"},
        BadRender{"UnknownStrategy", "--n 200 --boxes 2 --surface s-proxy --s-proxy cube",
                  "--s-proxy"},
        BadRender{"ZeroWidth", "--n 200 --width 0", "--width"},
        BadRender{"TooManySamples", "--n 200 --width 4000 --samples 8", "--samples"},
        BadRender{"CameraAlongUp", "--n 200 --camera 0,0,5,0,0,0 --up 0,0,1", "camera"}),
    [](const auto& info) { return std::string(info.param.name); });

}  // namespace
