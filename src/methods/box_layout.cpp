#include "methods/box_layout.hpp"

#include <numbers>

namespace radfmm {

template <typename Real>
Surface BoxLayout<Real>::boxSurface(int b) const {
  const Index first = begin(b), count = end(b) - begin(b);
  Surface s;
  s.centre = sortedSurface.centre.middleRows(first, count);
  s.normal = sortedSurface.normal.middleRows(first, count);
  s.area = sortedSurface.area.segment(first, count);
  return s;
}

template <typename Real>
BoxLayout<Real> makeBoxLayout(const Patches& patches, int k) {
  const KernelFrame frame = kernelFrame(patches);
  const Index n = patches.size();
  BoxLayout<Real> layout;

  // Kernel-frame centres, then the grid over them
  Vec3Field centres(n, 3);
  for (Index i = 0; i < n; ++i) {
    centres.row(i) = frame.fromWorld(patches.centre.row(i).transpose()).transpose();
  }
  layout.grid = makeBoxGrid(centres, k);

  // Patches in box order, as a double Surface and a Real point cloud
  Surface& s = layout.sortedSurface;
  s.centre.resize(n, 3);
  s.normal.resize(n, 3);
  s.area.resize(n);
  for (Index r = 0; r < n; ++r) {
    const Index id = layout.grid.order[static_cast<size_t>(r)];
    s.centre.row(r) = centres.row(id);
    s.normal.row(r) = patches.normal.row(id);
    s.area(r) = frame.areaFromWorld(patches.area(id));
  }
  layout.sorted = toPointCloud<Real>(s);
  return layout;
}

template <typename Real>
PointCloud<Real> toPointCloud(const Surface& s) {
  PointCloud<Real> c;
  const auto n = static_cast<size_t>(s.size());
  for (auto* v : {&c.x, &c.y, &c.z, &c.nx, &c.ny, &c.nz, &c.areaOverPi}) v->resize(n);
  for (size_t i = 0; i < n; ++i) {
    const auto r = static_cast<Index>(i);
    c.x[i] = static_cast<Real>(s.centre(r, 0));
    c.y[i] = static_cast<Real>(s.centre(r, 1));
    c.z[i] = static_cast<Real>(s.centre(r, 2));
    c.nx[i] = static_cast<Real>(s.normal(r, 0));
    c.ny[i] = static_cast<Real>(s.normal(r, 1));
    c.nz[i] = static_cast<Real>(s.normal(r, 2));
    c.areaOverPi[i] = static_cast<Real>(s.area(r) * std::numbers::inv_pi);
  }
  return c;
}

template struct BoxLayout<float>;
template struct BoxLayout<double>;
template BoxLayout<float> makeBoxLayout(const Patches&, int);
template BoxLayout<double> makeBoxLayout(const Patches&, int);
template PointCloud<float> toPointCloud(const Surface&);
template PointCloud<double> toPointCloud(const Surface&);

}  // namespace radfmm
