#include "render/view_camera.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "core/error.hpp"

namespace radfmm {

namespace {

// An up vector within this sine of the view direction cannot orient the image.
constexpr double kParallelSine = 1e-6;
// Framing leaves this fraction of margin around the sphere.
constexpr double kFramingMargin = 1.05;
// defaultCamera's view direction (towards the camera): in front (+z), a
// little to the right and above, so that boxes and floors show depth.
const Vec3 kDefaultViewFrom = Vec3(0.35, 0.45, 1.0).normalized();

}  // namespace

ViewCamera::ViewCamera(const Camera& camera, int width, int height, const char* what)
    : width_(width), height_(height) {
  if (width < 1 || height < 1) throw std::invalid_argument("ViewCamera: size must be positive");
  const Vec3 view = camera.lookAt - camera.position;
  if (!(view.norm() > 0.0) || !view.allFinite()) {
    throw InputError(fmt::format("{}: position and look_at must differ", what));
  }
  if (!(camera.fovDeg > 0.0 && camera.fovDeg < 180.0)) {
    throw InputError(fmt::format("{}: fov {} is outside (0, 180) degrees", what, camera.fovDeg));
  }
  eye_ = camera.position;
  forward_ = view.normalized();
  const Vec3 side = forward_.cross(camera.up);
  if (!(side.norm() > kParallelSine * camera.up.norm())) {
    throw InputError(fmt::format("{}: up is along the view direction", what));
  }
  right_ = side.normalized();
  up_ = right_.cross(forward_);
  tanHalfFov_ = std::tan(0.5 * camera.fovDeg * std::numbers::pi / 180.0);
  aspect_ = static_cast<double>(width) / height;
}

Vec3 ViewCamera::direction(double x, double y) const {
  const double sx = (2.0 * x / width_ - 1.0) * tanHalfFov_ * aspect_;
  const double sy = (1.0 - 2.0 * y / height_) * tanHalfFov_;
  return (forward_ + sx * right_ + sy * up_).normalized();
}

std::optional<ProjectedPoint> ViewCamera::project(const Vec3& p, double nearDepth) const {
  const Vec3 d = p - eye_;
  const double depth = d.dot(forward_);
  if (!(depth > nearDepth)) return std::nullopt;
  const double sx = d.dot(right_) / (depth * tanHalfFov_ * aspect_);
  const double sy = d.dot(up_) / (depth * tanHalfFov_);
  return ProjectedPoint{0.5 * (sx + 1.0) * width_, 0.5 * (1.0 - sy) * height_, depth};
}

Camera framingCamera(const Camera& from, const Vec3& centre, double radius, double aspect) {
  const Vec3 back = (from.position - from.lookAt).normalized();
  const double halfVertical = 0.5 * from.fovDeg * std::numbers::pi / 180.0;
  const double halfHorizontal = std::atan(std::tan(halfVertical) * aspect);
  const double half = std::min(halfVertical, halfHorizontal);
  Camera c = from;
  c.lookAt = centre;
  c.position = centre + back * (kFramingMargin * radius / std::sin(half));
  return c;
}

Camera defaultCamera(const Vec3& centre, double radius, double aspect) {
  Camera from;
  from.position = kDefaultViewFrom;
  from.lookAt = Vec3::Zero();
  from.up = Vec3::UnitY();
  return framingCamera(from, centre, radius, aspect);
}

}  // namespace radfmm
