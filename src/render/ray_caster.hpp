#pragma once
// Rays against triangle meshes, by Embree 3 (Debian's libembree-dev): the
// primary rays of the renderer now, the visibility term of the form factor
// later (method.md, section 5). Geometry is held in float, as Embree does.

#include <memory>

#include "core/types.hpp"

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
  ~RayCaster();
  RayCaster(const RayCaster&) = delete;
  RayCaster& operator=(const RayCaster&) = delete;

  // Adds a triangle mesh (both sides hit) and returns its geometry id, in
  // order from 0. vertices #V by 3; faces #F by 3, rows of vertices.
  unsigned addMesh(const Vec3Field& vertices, const Eigen::Matrix<int, Eigen::Dynamic, 3>& faces);
  // Builds the acceleration structure; after it, intersect, and no addMesh.
  void commit();
  // The nearest hit along origin + t direction, t > 0; direction unit.
  // Thread-safe after commit.
  RayHit intersect(const Vec3& origin, const Vec3& direction) const;

 private:
  struct Embree;
  std::unique_ptr<Embree> embree_;
  bool committed_ = false;
};

}  // namespace radfmm
