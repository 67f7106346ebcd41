#pragma once
// The renderer's primary rays: nearest hits against triangle meshes, on the
// Embree scene of visibility/embree_scene (which the occlusion queries of
// the visibility term share).

#include "visibility/embree_scene.hpp"

namespace radfmm {

struct RayHit {
  bool hit = false;
  unsigned geometry = 0;  // the id addMesh returned
  Index triangle = 0;     // row of that mesh's faces
  double distance = 0.0;  // along the unit direction
  // Barycentric coordinates: the point is (1 - u - v) v0 + u v1 + v v2.
  double u = 0.0, v = 0.0;
};

class RayCaster {
 public:
  RayCaster();

  // Adds a triangle mesh (both sides hit) and returns its geometry id, in
  // order from 0. vertices #V by 3; faces #F by 3, rows of vertices.
  unsigned addMesh(const Vec3Field& vertices, const Eigen::Matrix<int, Eigen::Dynamic, 3>& faces) {
    return scene_.addMesh(vertices, faces);
  }
  // Builds the acceleration structure; after it, intersect, and no addMesh.
  void commit() { scene_.commit(); }
  // The nearest hit along origin + t direction, t > 0; direction unit.
  // Thread-safe after commit.
  RayHit intersect(const Vec3& origin, const Vec3& direction) const;

 private:
  EmbreeScene scene_;
};

}  // namespace radfmm
