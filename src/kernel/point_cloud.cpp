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
  for (std::size_t i = 0; i < n; ++i) {
    const auto r = static_cast<Index>(i);
    const Vec3 c = frame.fromWorld(patches.centre.row(r).transpose());
    cloud.x[i] = static_cast<Real>(c.x());
    cloud.y[i] = static_cast<Real>(c.y());
    cloud.z[i] = static_cast<Real>(c.z());
    cloud.nx[i] = static_cast<Real>(patches.normal(r, 0));
    cloud.ny[i] = static_cast<Real>(patches.normal(r, 1));
    cloud.nz[i] = static_cast<Real>(patches.normal(r, 2));
    cloud.areaOverPi[i] = static_cast<Real>(frame.areaFromWorld(patches.area(r)) * std::numbers::inv_pi);
  }
  return cloud;
}

template PointCloud<float> makePointCloud(const Patches&, const KernelFrame&);
template PointCloud<double> makePointCloud(const Patches&, const KernelFrame&);

}  // namespace radfmm
