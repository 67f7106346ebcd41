#pragma once
// What `scene` and `solve` share: read the scene file, refuse an N the
// machine cannot hold, generate the mesh, and tell the user what was built.

#include <filesystem>

#include "scene/generate.hpp"

namespace radfmm::cli {

GeneratedScene loadAndGenerate(const std::filesystem::path& sceneFile, long n, bool quiet);

}  // namespace radfmm::cli
