#pragma once
// Shared by the tree and list tests: a generated scene's patch centres in
// the kernel frame (as mlfmm builds its tree from them), its normal-split
// tree and the nodes' bounds.

#include <string>

#include "boxes/admissibility.hpp"
#include "boxes/normal_split.hpp"
#include "scene_fields.hpp"

namespace radfmm::testing {

struct SceneTree {
  Vec3Field centres, normals;
  NormalSplitTree split;
  NodeBoxes boxes;
};

// Scene `file` under scenes/ at N = n (cachedScene), leaves of at most leafSize patches
inline SceneTree sceneTree(const std::string& file, Index n, int leafSize) {
  const Patches& p = cachedScene(file, n).patches;
  const KernelFrame frame = kernelFrame(p);
  SceneTree s;
  s.centres.resize(p.size(), 3);
  for (Index i = 0; i < p.size(); ++i) s.centres.row(i) = frame.fromWorld(p.centre.row(i).transpose()).transpose();
  s.normals = p.normal;
  s.split = normalSplitTree(s.centres, s.normals, leafSize);
  s.boxes = nodeBoxes(s.split.tree, s.centres, s.normals);
  return s;
}

}  // namespace radfmm::testing
