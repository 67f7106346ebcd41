#pragma once
// One Embree 3 device and scene of triangle meshes (Debian's libembree-dev):
// what the renderer's primary rays (render/ray_caster) and the occlusion
// queries of the visibility term (visibility/occlusion_scene, method.md,
// section 5) both need. Geometry is held in float, as Embree does; callers
// choose the frame the floats are in.

#include <embree3/rtcore.h>

#include "core/types.hpp"

namespace radfmm {

class EmbreeScene {
 public:
  // flags: RTCSceneFlags, e.g. RTC_SCENE_FLAG_ROBUST (watertight) or
  // RTC_SCENE_FLAG_CONTEXT_FILTER_FUNCTION (per-query filters).
  explicit EmbreeScene(int flags);
  ~EmbreeScene();
  EmbreeScene(const EmbreeScene&) = delete;
  EmbreeScene& operator=(const EmbreeScene&) = delete;

  // Adds a triangle mesh (both sides hit) and returns its geometry id, in
  // order from 0. vertices #V by 3 (already in the scene's frame); faces #F
  // by 3, rows of vertices. An out-of-range index is std::invalid_argument.
  unsigned addMesh(const Vec3Field& vertices, const Eigen::Matrix<int, Eigen::Dynamic, 3>& faces);
  // Builds the acceleration structure; after it, queries, and no addMesh.
  void commit();
  bool committed() const { return committed_; }
  RTCScene handle() const { return scene_; }

 private:
  RTCDevice device_ = nullptr;
  RTCScene scene_ = nullptr;
  bool committed_ = false;
};

}  // namespace radfmm
