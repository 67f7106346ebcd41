#include "fuzz_inputs.hpp"

#include <array>
#include <cstdio>
#include <string>

#include "core/error.hpp"
#include "scene/generate.hpp"
#include "scene/mesh_file.hpp"
#include "scene/scene_file.hpp"

namespace radfmm::fuzz {

namespace {

constexpr std::array<const char*, 4> kMeshExtensions = {".obj", ".off", ".ply", ".stl"};

Outcome refused(const InputError& e) {
  if (std::string_view(e.what()).find('\n') != std::string_view::npos) {
    throw FuzzFinding(std::string("InputError of more than one line: ") + e.what());
  }
  return Outcome::Refused;
}

void requireFinite(const Patches& patches) {
  if (!patches.centre.allFinite() || !patches.normal.allFinite() || !patches.area.allFinite() ||
      !(patches.area.array() > 0.0).all()) {
    throw FuzzFinding("a loaded scene has a patch with a non-finite or non-positive value");
  }
}

}  // namespace

Outcome runSceneInput(std::string_view bytes, const std::filesystem::path& meshDir) {
  try {
    const SceneDescription scene = parseScene(std::string(bytes), "fuzz.json", meshDir);
    const GeneratedScene generated = generateScene(scene, kFuzzTriangles);
    requireFinite(generated.patches);
    return Outcome::Loaded;
  } catch (const InputError& e) {
    return refused(e);
  }
}

Outcome runMeshInput(std::string_view bytes, const std::filesystem::path& scratch) {
  if (bytes.empty()) return Outcome::Refused;
  const auto format = static_cast<unsigned char>(bytes.front()) % kMeshExtensions.size();
  const std::filesystem::path file = scratch.string() + kMeshExtensions[format];
  // C stdio: the smallest write that keeps every byte, NULs included
  std::FILE* out = std::fopen(file.c_str(), "wb");
  if (out == nullptr) throw std::runtime_error("cannot write " + file.string());
  const std::size_t body = bytes.size() - 1;
  const bool written = std::fwrite(bytes.data() + 1, 1, body, out) == body;
  if (std::fclose(out) != 0 || !written) throw std::runtime_error("cannot write " + file.string());
  try {
    const MeshSpec mesh = readMeshFile(file, Affine3x4::Identity(), "fuzz");
    const SceneMesh refined = refineMesh(mesh, 1);
    if (static_cast<Index>(refined.n_faces()) != 4 * mesh.faces.rows() || !mesh.vertices.allFinite()) {
      throw FuzzFinding("a loaded mesh refines to the wrong count or has a non-finite vertex");
    }
    return Outcome::Loaded;
  } catch (const InputError& e) {
    return refused(e);
  }
}

}  // namespace radfmm::fuzz
