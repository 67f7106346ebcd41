#include "render/radiosity_input.hpp"

#include "analysis/errors.hpp"
#include "io/result_csv.hpp"

namespace radfmm {

RgbField readRadiosityFor(const std::filesystem::path& file, const Patches& patches,
                          const std::string& sceneLabel) {
  ResultTable table = readResultCsv(file);
  ResultTable scene;
  scene.id.resize(static_cast<size_t>(patches.size()));
  for (Index i = 0; i < patches.size(); ++i) scene.id[static_cast<size_t>(i)] = i;
  scene.centre = patches.centre;
  checkSamePatches(table, scene, file.string(), "the scene " + sceneLabel);
  return std::move(table.radiosity);
}

}  // namespace radfmm
