#include "kernel/point_cloud.hpp"

#include <numbers>

#include "kernel/triangle_quadrature.hpp"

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

void secondMomentInFrame(const Patches& patches, const KernelFrame& frame, Index id, double m[6]) {
  double v[9], trace;
  for (int k = 0; k < 3; ++k) {
    const Vec3 p = frame.fromWorld(Vec3(patches.vertices(id, 3 * k), patches.vertices(id, 3 * k + 1),
                                        patches.vertices(id, 3 * k + 2)));
    for (int d = 0; d < 3; ++d) v[3 * k + d] = p[d];
  }
  secondMoment(v, m, trace);
}

template <typename Real>
void setSecondMoments(PointCloud<Real>& cloud, const Patches& patches, const KernelFrame& frame,
                      std::span<const Index> order) {
  const auto n = static_cast<std::size_t>(cloud.size());
  for (auto& m : cloud.moment) m.resize(n);
  cloud.momentInvSize2.assign(n, static_cast<Real>(kNoMomentRamp));
  for (std::size_t r = 0; r < n; ++r) {
    double m[6];
    secondMomentInFrame(patches, frame, order.empty() ? static_cast<Index>(r) : order[r], m);
    for (std::size_t e = 0; e < 6; ++e) cloud.moment[e][r] = static_cast<Real>(m[e]);
  }
}

template void setSecondMoments(PointCloud<float>&, const Patches&, const KernelFrame&, std::span<const Index>);
template void setSecondMoments(PointCloud<double>&, const Patches&, const KernelFrame&, std::span<const Index>);
template PointCloud<float> makePointCloud(const Patches&, const KernelFrame&);
template PointCloud<double> makePointCloud(const Patches&, const KernelFrame&);

}  // namespace radfmm
