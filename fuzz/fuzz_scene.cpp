// libFuzzer target: the scene file reader and generator (fuzz_inputs.hpp).
// Mesh shapes resolve their files in fuzz/meshes/.

#include <cstddef>
#include <cstdint>
#include <string_view>

#include "fuzz_inputs.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  radfmm::fuzz::runSceneInput(std::string_view(reinterpret_cast<const char*>(data), size),
                              RADFMM_FUZZ_MESH_DIR);
  return 0;
}
