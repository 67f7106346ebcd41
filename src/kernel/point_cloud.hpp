#pragma once
// Patch centres and normals as flat arrays in the kernel frame
// (scene/patches.hpp): the structure-of-arrays layout the pair loops read.

#include <vector>

#include "scene/patches.hpp"

namespace radfmm {

template <typename Real>
struct PointCloud {
  std::vector<Real> x, y, z;     // centre, kernel frame
  std::vector<Real> nx, ny, nz;  // unit normal
  std::vector<Real> areaOverPi;  // A_j / (pi scale^2): the factor of Eq. (2) outside the kernel

  Index size() const { return static_cast<Index>(x.size()); }
  std::size_t bytes() const { return 7 * x.size() * sizeof(Real); }
};

template <typename Real>
PointCloud<Real> makePointCloud(const Patches& patches, const KernelFrame& frame);

extern template PointCloud<float> makePointCloud(const Patches&, const KernelFrame&);
extern template PointCloud<double> makePointCloud(const Patches&, const KernelFrame&);

}  // namespace radfmm
