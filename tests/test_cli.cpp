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

}  // namespace
