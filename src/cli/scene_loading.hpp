#pragma once
// What `scene` and `solve` share: read the scene file, refuse an N the
// machine cannot hold, generate the mesh, and tell the user what was built.

#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "scene/generate.hpp"

namespace radfmm::cli {

// Lighting warnings (analysis/lighting_check.hpp) go to stderr even when
// `quiet`: the run goes on, but its result is probably not what was meant.
GeneratedScene loadAndGenerate(const std::filesystem::path& sceneFile, long n, bool quiet);

// ", K = 7 (chosen by the cost model; ...)" for a box method's parameters
// (GatherOperator::parameters()), "" for direct: the chosen K is printed
// in the first lines of every command that builds an operator.
std::string boxCountNote(const nlohmann::json& parameters);

}  // namespace radfmm::cli
