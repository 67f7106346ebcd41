#pragma once
// One fuzz input through a loader, shared by the libFuzzer targets
// (fuzz_scene.cpp, fuzz_mesh.cpp) and the regression test that replays the
// committed corpus (tests/test_fuzz_corpus.cpp).
//
// An input passes when it loads or is refused with an InputError of one
// line. Anything else is a finding: another exception leaves these
// functions, and a broken promise (a loaded scene with a non-finite patch,
// a message of two lines) throws FuzzFinding. Sanitizers report the rest.

#include <filesystem>
#include <stdexcept>
#include <string_view>

namespace radfmm::fuzz {

struct FuzzFinding : std::logic_error {
  using std::logic_error::logic_error;
};

// How an input ended: loaded, or refused as bad input.
enum class Outcome { Loaded, Refused };

// Patches a fuzzed scene is generated at: enough for every shape type's
// smallest level and a few refinements.
inline constexpr long kFuzzTriangles = 200;

// The bytes as a scene file (parseScene), mesh paths relative to `meshDir`;
// a scene that loads is generated at kFuzzTriangles.
Outcome runSceneInput(std::string_view bytes, const std::filesystem::path& meshDir);

// The first byte picks the format ('0' obj, '1' off, '2' ply, '3' stl; any
// byte, modulo 4), the rest is the file, written to `scratch` + extension
// (OpenMesh reads files by name) and read by readMeshFile; a mesh that loads
// is refined once.
Outcome runMeshInput(std::string_view bytes, const std::filesystem::path& scratch);

}  // namespace radfmm::fuzz
