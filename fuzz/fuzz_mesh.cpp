// libFuzzer target: the mesh file readers, OBJ, OFF, PLY and STL through
// OpenMesh after our checks (fuzz_inputs.hpp). Each run writes its input to
// one scratch file per process, in /dev/shm where there is one.

#include <unistd.h>

#include <cstddef>
#include <cstdlib>
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>

#include "fuzz_inputs.hpp"

namespace {

std::filesystem::path scratchFile() {
  const std::filesystem::path shm = "/dev/shm";
  const std::filesystem::path dir =
      std::filesystem::is_directory(shm) ? shm : std::filesystem::temp_directory_path();
  return dir / ("radfmm-fuzz-mesh-" + std::to_string(::getpid()));
}

// The scratch files go when the run ends (a crash leaves them, with the input).
void removeScratchFiles() {
  std::error_code ignored;
  for (const char* ext : {".obj", ".off", ".ply", ".stl"}) {
    std::filesystem::remove(scratchFile().string() + ext, ignored);
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::filesystem::path scratch = [] {
    std::atexit(removeScratchFiles);
    return scratchFile();
  }();
  radfmm::fuzz::runMeshInput(std::string_view(reinterpret_cast<const char*>(data), size), scratch);
  return 0;
}
