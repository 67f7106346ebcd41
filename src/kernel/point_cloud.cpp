#include "kernel/point_cloud.hpp"

#include <numbers>

namespace radfmm {

template <typename Real>
PointCloud<Real> makePointCloud(const Patches& patches, const KernelFrame& frame) {
  const auto n = static_cast<std::size_t>(patches.size());
  PointCloud<Real> cloud;
  for (auto* v : {&cloud.x, &cloud.y, &cloud.z, &cloud.nx, &cloud.ny, &cloud.nz,
                  &cloud.areaOverPi}) {
    v->resize(n);
  }
  const double invScale = 1.0 / frame.scale;
  const double areaFactor = std::numbers::inv_pi * invScale * invScale;
  for (std::size_t i = 0; i < n; ++i) {
    const auto r = static_cast<Index>(i);
    cloud.x[i] = static_cast<Real>((patches.centre(r, 0) - frame.origin.x()) * invScale);
    cloud.y[i] = static_cast<Real>((patches.centre(r, 1) - frame.origin.y()) * invScale);
    cloud.z[i] = static_cast<Real>((patches.centre(r, 2) - frame.origin.z()) * invScale);
    cloud.nx[i] = static_cast<Real>(patches.normal(r, 0));
    cloud.ny[i] = static_cast<Real>(patches.normal(r, 1));
    cloud.nz[i] = static_cast<Real>(patches.normal(r, 2));
    cloud.areaOverPi[i] = static_cast<Real>(patches.area(r) * areaFactor);
  }
  return cloud;
}

template PointCloud<float> makePointCloud(const Patches&, const KernelFrame&);
template PointCloud<double> makePointCloud(const Patches&, const KernelFrame&);

}  // namespace radfmm
