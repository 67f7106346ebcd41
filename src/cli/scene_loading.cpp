#include "cli/scene_loading.hpp"

#include <fmt/core.h>

#include "analysis/lighting_check.hpp"
#include "core/error.hpp"
#include "core/physical_memory.hpp"
#include "core/timer.hpp"
#include "scene/scene_file.hpp"

namespace radfmm::cli {

// Upper estimate of the memory one patch takes through a solve: the
// OpenMesh mesh while generating, patch data, kernel arrays, iterates and
// output buffers (measured peak RSS is about 1 KB per patch for direct).
constexpr double kBytesPerPatch = 2048.0;

namespace {

void refuseIfTooLarge(long n) {
  if (n <= 0) throw InputError(fmt::format("--n must be positive, got {}", n));
  const double physical = physicalMemoryBytes();
  const double needed = kBytesPerPatch * static_cast<double>(n);
  if (needed > physical) {
    throw InputError(fmt::format(
        "--n {}: needs about {:.1f} GiB, more than this machine's {:.1f} GiB of memory", n,
        needed / (1 << 30), physical / (1 << 30)));
  }
}

}  // namespace

GeneratedScene loadAndGenerate(const std::filesystem::path& sceneFile, long n, bool quiet) {
  refuseIfTooLarge(n);
  const SceneDescription description = loadScene(sceneFile);
  Timer timer;
  // What only generation finds (a radius of 1e300 overflows the mesh) names
  // the shape; the file is added here
  GeneratedScene scene = [&] {
    try {
      return generateScene(description, n);
    } catch (const InputError& e) {
      throw InputError(fmt::format("{}: {}", sceneFile.string(), e.what()));
    }
  }();
  if (!quiet) {
    fmt::print(stderr, "scene {}: {} shapes, N = {} triangles (asked {}), generated in {:.2f} s\n",
               sceneFile.string(), scene.shapes.size(), scene.reached, scene.requested,
               timer.seconds());
    for (const auto& s : scene.shapes) {
      fmt::print(stderr, "  {:<16} {:<7} {:>9} triangles (target {:>9}) {}\n", s.name, s.type,
                 s.reached, s.target, s.detail);
    }
    for (const auto& m : scene.messages) fmt::print(stderr, "  note: {}\n", m);
  }
  // Printed with --quiet too: the run goes on, but its result is probably
  // not what the user meant
  for (const std::string& w :
       lightingWarnings(checkLighting(scene.patches, static_cast<int>(scene.shapeNames.size())),
                        scene.shapeNames)) {
    fmt::print(stderr, "radfmm: warning: {}: {}\n", sceneFile.string(), w);
  }
  return scene;
}

std::string boxCountNote(const nlohmann::json& parameters) {
  if (!parameters.contains("boxes")) return "";
  const bool chosen = parameters.value("boxes_chosen_by_cost_model", false);
  return fmt::format(", K = {} ({})", parameters["boxes"].get<int>(),
                     chosen ? "chosen by the cost model; --boxes K fixes it" : "--boxes");
}

}  // namespace radfmm::cli
