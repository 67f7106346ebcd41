#pragma once
// A result CSV (io/result_csv.hpp) read back for a scene generated again
// from its file and N: it must hold exactly the scene's patches (same count,
// ids 0..N-1 in order, same centres; analysis/errors.hpp checkSamePatches),
// or the picture would put one scene's values on another's triangles.

#include <filesystem>
#include <string>

#include "scene/patches.hpp"

namespace radfmm {

// #N by 3 radiosity. A missing or unreadable file, or one of another scene
// or N, is an InputError naming `file` (and `sceneLabel`, e.g.
// "scenes/a.json at --n 20000").
RgbField readRadiosityFor(const std::filesystem::path& file, const Patches& patches,
                          const std::string& sceneLabel);

}  // namespace radfmm
