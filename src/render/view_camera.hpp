#pragma once
// A pinhole camera over an image of width x height pixels: the scene file's
// Camera (scene/scene_file.hpp: position, look-at, up, vertical field of
// view) turned into primary rays and, the other way, into the projection of
// points onto the image (for lines drawn over it).
//
// Image coordinates: x to the right, y down, pixel (i, j) covering
// [i, i+1) x [j, j+1), so its centre is (i + 0.5, j + 0.5).

#include <optional>

#include "core/types.hpp"
#include "scene/scene_file.hpp"

namespace radfmm {

struct ProjectedPoint {
  double x = 0.0, y = 0.0;  // image coordinates
  double depth = 0.0;       // along the viewing direction (> 0 in front)
};

class ViewCamera {
 public:
  // An InputError naming `what` (e.g. "--camera") when position equals
  // look_at, up is along the view, or fov_deg is outside (0, 180).
  ViewCamera(const Camera& camera, int width, int height, const char* what = "camera");

  const Vec3& eye() const { return eye_; }
  const Vec3& forward() const { return forward_; }
  int width() const { return width_; }
  int height() const { return height_; }
  // Unit direction of the ray through image point (x, y).
  Vec3 direction(double x, double y) const;
  // Where p lands on the image; nothing for points behind `nearDepth`.
  std::optional<ProjectedPoint> project(const Vec3& p, double nearDepth = 0.0) const;
  // The angle one pixel subtends at the image centre (radians, small-angle).
  double pixelAngle() const { return 2.0 * tanHalfFov_ / height_; }

 private:
  Vec3 eye_, forward_, right_, up_;
  double tanHalfFov_ = 0.0, aspect_ = 1.0;
  int width_ = 0, height_ = 0;
};

// A camera that sees the sphere (centre, radius) whole, looking at its
// centre from the direction `from` looks from (from.position - from.look_at)
// with from's up and field of view, for an image of the given aspect
// (width / height).
Camera framingCamera(const Camera& from, const Vec3& centre, double radius, double aspect);

// For scenes whose file has no camera: y up, looking down -z from in front
// and a little above and to the right, framing the sphere (centre, radius).
Camera defaultCamera(const Vec3& centre, double radius, double aspect);

}  // namespace radfmm
