#pragma once
// Shared by the operator tests: one apply of an operator, a test field, and
// generated scenes cached per (file, N) so that each is built once per test
// binary.

#include <array>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "boxes/box_tree.hpp"
#include "methods/gather_operator.hpp"
#include "scene/generate.hpp"
#include "scene/scene_file.hpp"

namespace radfmm::testing {

inline RgbField applyOnce(GatherOperator& op, const RgbField& x) {
  RgbField y;
  op.apply(x, y);
  return y;
}

// Values in [0.2, 1] varying by patch and channel, so that no channel or
// region is special.
inline RgbField testField(Index n) {
  RgbField x(n, 3);
  for (Index i = 0; i < n; ++i) {
    for (int c = 0; c < 3; ++c) x(i, c) = 0.2 + 0.8 * static_cast<double>((i * 7919 + c * 104729) % 1000) / 1000.0;
  }
  return x;
}

// A #N by 3 field's columns in the tree's row order (tree.order), in Real,
// as the methods' point clouds hold them
template <typename Real>
std::array<std::vector<Real>, 3> sortedRows(const BoxTree& tree, const Vec3Field& f) {
  std::array<std::vector<Real>, 3> out;
  for (Index id : tree.order) {
    for (int d = 0; d < 3; ++d) out[static_cast<size_t>(d)].push_back(static_cast<Real>(f(id, d)));
  }
  return out;
}

// scenes/FILE at N, generated once.
inline const GeneratedScene& cachedScene(const std::string& file, Index n) {
  static std::map<std::pair<std::string, Index>, GeneratedScene> cache;
  auto it = cache.find({file, n});
  if (it == cache.end()) {
    it = cache.emplace(std::pair{file, n},
                       generateScene(loadScene(std::string(RADFMM_SOURCE_DIR) + "/scenes/" + file), n))
             .first;
  }
  return it->second;
}

// A closed cube seen from inside (planar blocks of sources, E = 1) with a
// sphere inside it (curved blocks, facing out), about n patches: the near
// field's reference tests' scene.
inline Patches cubeWithSphere(Index n) {
  return generateScene(parseScene(R"({"format": "radfmm-scene", "version": 1, "shapes": [
      {"type": "box", "min": [-1, -1, -1], "max": [1, 1, 1], "inward": true,
       "reflectance": [0.5, 0.5, 0.5], "emission": [1, 1, 1]},
      {"type": "sphere", "center": [0.3, 0, 0], "radius": 0.4, "reflectance": [0.5, 0.5, 0.5]}]})",
                                  "cube-sphere", "."),
                       n)
      .patches;
}

}  // namespace radfmm::testing
