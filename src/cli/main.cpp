// radfmm: radiosity of diffuse triangle scenes, by the direct sum and (in
// later versions) the kernel-independent fast multipole method.

#include <fmt/core.h>

#include <CLI/CLI.hpp>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <iostream>

#include "cli/commands.hpp"
#include "core/build_info.hpp"
#include "core/error.hpp"
#include "parallel/mpi_session.hpp"

// Exit codes: 0 success, 1 usage error (CLI11), 2 bad input, 3 numerical
// failure of the solve, 4 anything else.
constexpr int kExitUsage = 1;
constexpr int kExitInput = 2;
constexpr int kExitSolve = 3;
constexpr int kExitInternal = 4;

// OpenMP threads sleep rather than spin while they wait (OMP_WAIT_POLICY
// passive) unless the user set a policy: on a shared machine spinning
// threads take the cores the working ones need (the Makefile's comment has
// the measurement). libgomp reads its environment in a constructor that
// runs before main, so setenv alone comes too late: the binary re-executes
// itself once with the variable set (checked by the CLI test
// OmpWaitPolicyIsPassiveWhenUnset through OMP_DISPLAY_ENV).
void preferPassiveOpenMpWaits(char** argv) {
  if (std::getenv("OMP_WAIT_POLICY") != nullptr) return;
  ::setenv("OMP_WAIT_POLICY", "passive", 1);
  ::execv("/proc/self/exe", argv);
  // No /proc (or exec refused): run on with libgomp's default policy
}

// An error's exit code; under several MPI ranks the whole job ends with it
// (the other ranks may be waiting for this one in a collective).
int exitCode(int code) {
  std::fflush(stderr);
  radfmm::mpiAbortIfRanks(code);
  return code;
}

int main(int argc, char** argv) {
  preferPassiveOpenMpWaits(argv);
  // After the re-execution: MPI is initialised once, in the process that runs
  const radfmm::MpiSession mpi(argc, argv);
  CLI::App app{
      "radfmm: radiosity of diffuse triangle scenes (method.md, Eq. 1-6).\n"
      "Generate a scene's mesh, solve for every patch's radiosity by Jacobi iteration over\n"
      "a gather operator (y = F x), compare results, and render them.\n"
      "Run `radfmm SUBCOMMAND --help`."};
  app.require_subcommand(1);
  app.set_version_flag("--version", radfmm::versionLine() + "\nMPI: " + radfmm::mpiLibraryVersion());
  radfmm::cli::addSceneCommand(app);
  radfmm::cli::addSolveCommand(app);
  radfmm::cli::addCompareCommand(app);
  radfmm::cli::addRunCommand(app);
  radfmm::cli::addFitCommand(app);
  radfmm::cli::addFurnaceCommand(app);
  radfmm::cli::addRenderCommand(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // CLI11 prints the message; its own codes (105 conversion, 108 excludes,
    // ...) become the one usage code, 0 for --help and --version
    return app.exit(e) == 0 ? 0 : kExitUsage;
  } catch (const radfmm::InputError& e) {
    fmt::print(stderr, "radfmm: error: {}\n", e.what());
    return exitCode(kExitInput);
  } catch (const radfmm::SolveError& e) {
    fmt::print(stderr, "radfmm: solve failed: {}\n", e.what());
    return exitCode(kExitSolve);
  } catch (const std::exception& e) {
    fmt::print(stderr, "radfmm: internal error: {}\n", e.what());
    return exitCode(kExitInternal);
  }
  return 0;
}
