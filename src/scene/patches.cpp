#include "scene/patches.hpp"

#include <fmt/format.h>

#include <cmath>

#include "core/error.hpp"

namespace radfmm {

// A triangle is degenerate when twice its area is below this fraction of its
// longest edge squared (an aspect ratio beyond ~1e12): its normal is then
// numerically meaningless. Slivers of aspect 1e6 stay valid.
constexpr double kDegenerateRelativeArea = 1e-12;

Patches makePatches(const Eigen::Matrix<double, Eigen::Dynamic, 9>& vertices,
                    const RgbField& rho, const RgbField& emission, std::vector<int> shape,
                    const std::vector<std::string>& shapeNames) {
  const Index n = vertices.rows();
  Patches p;
  p.vertices = vertices;
  p.rho = rho;
  p.emission = emission;
  p.shape = std::move(shape);
  p.centre.resize(n, 3);
  p.normal.resize(n, 3);
  p.area.resize(n);
  for (Index i = 0; i < n; ++i) {
    const Vec3 v0 = vertices.row(i).segment<3>(0).transpose();
    const Vec3 v1 = vertices.row(i).segment<3>(3).transpose();
    const Vec3 v2 = vertices.row(i).segment<3>(6).transpose();
    const Vec3 cross = (v1 - v0).cross(v2 - v0);
    const double twiceArea = cross.norm();
    const double longest =
        std::max({(v1 - v0).squaredNorm(), (v2 - v1).squaredNorm(), (v0 - v2).squaredNorm()});
    const auto name = [&] {
      const int s = p.shape[static_cast<size_t>(i)];
      return s >= 0 && static_cast<size_t>(s) < shapeNames.size() ? shapeNames[s]
                                                                  : fmt::format("#{}", s);
    };
    if (!std::isfinite(twiceArea) || !std::isfinite(longest)) {
      throw InputError(fmt::format("shape '{}': triangle {} has a non-finite vertex", name(), i));
    }
    if (!(twiceArea > kDegenerateRelativeArea * longest)) {
      throw InputError(
          fmt::format("shape '{}': triangle {} is degenerate (zero area)", name(), i));
    }
    p.centre.row(i) = ((v0 + v1 + v2) / 3.0).transpose();
    p.normal.row(i) = (cross / twiceArea).transpose();
    p.area(i) = 0.5 * twiceArea;
  }
  return p;
}

KernelFrame kernelFrame(const Patches& patches) {
  KernelFrame frame;
  if (patches.size() == 0) return frame;
  const Vec3 lo = patches.centre.colwise().minCoeff().transpose();
  const Vec3 hi = patches.centre.colwise().maxCoeff().transpose();
  frame.origin = 0.5 * (lo + hi);
  const double half = 0.5 * (hi - lo).maxCoeff();
  // A single patch (or all centres coincident) has no extent: use its size.
  frame.scale = half > 0.0 ? half : std::sqrt(patches.area.maxCoeff());
  if (!(frame.scale > 0.0)) frame.scale = 1.0;
  return frame;
}

}  // namespace radfmm
