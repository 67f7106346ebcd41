// `radfmm scene`: generate a scene's mesh at about N triangles and write it
// with per-face colours (reflectance; emitters by their emission) for
// MeshLab or Blender.

#include "cli/commands.hpp"
#include "cli/output_paths.hpp"
#include "cli/scene_loading.hpp"

namespace radfmm::cli {

namespace {

struct SceneArgs {
  std::string scene;
  long n = 0;
  std::string out;
  bool quiet = false;
};

}  // namespace

void addSceneCommand(CLI::App& app) {
  auto args = std::make_shared<SceneArgs>();
  CLI::App* cmd = app.add_subcommand(
      "scene", "Generate a scene's triangle mesh at about N triangles and write it as PLY");
  cmd->add_option("--scene", args->scene, "Scene file (JSON, see scenes/README.md)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--n", args->n,
                  "About how many triangles in all, emitters included; distributed over the "
                  "shapes by area")
      ->required();
  cmd->add_option("--out", args->out, "Output mesh (.ply) with per-face colours")->required();
  cmd->add_flag("--quiet,-q", args->quiet, "Print nothing but errors");
  cmd->callback([args] {
    checkOutputPath(args->out, "--out", ".ply");
    const GeneratedScene scene = loadAndGenerate(args->scene, args->n, args->quiet);
    writeColouredMesh(scene, displayColour(scene.patches), args->out);
  });
}

}  // namespace radfmm::cli
