#pragma once
// The subcommands of `radfmm`, one file each. Each add* registers its
// options on the app and the callback that runs it.

#include <CLI/CLI.hpp>

namespace radfmm::cli {

void addSceneCommand(CLI::App& app);
void addSolveCommand(CLI::App& app);
void addCompareCommand(CLI::App& app);
void addRunCommand(CLI::App& app);
void addFitCommand(CLI::App& app);
void addFurnaceCommand(CLI::App& app);
void addRenderCommand(CLI::App& app);

}  // namespace radfmm::cli
