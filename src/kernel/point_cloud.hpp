#pragma once
// Patch centres and normals as flat arrays in the kernel frame
// (scene/patches.hpp): the structure-of-arrays layout the pair loops read.

#include <array>
#include <span>
#include <stdexcept>
#include <vector>

#include "scene/patches.hpp"

namespace radfmm {

template <typename Real>
struct PointCloud {
  std::vector<Real> x, y, z;     // centre, kernel frame
  std::vector<Real> nx, ny, nz;  // unit normal
  std::vector<Real> areaOverPi;  // A_j / (pi scale^2): the factor of Eq. (2) outside the kernel
  // The source triangles' second moments about their centroids, kernel
  // frame, packed (xx, xy, xz, yy, yz, zz) as kernel/triangle_quadrature's
  // secondMoment: empty for point sources (Eq. (2)); set (setSecondMoments),
  // the pair loops take the moment rule for every pair (FarRule::Moment).
  std::array<std::vector<Real>, 6> moment;
  // With moments: 1 / size_j^2 (kernel frame) for the moment term's ramp
  // (kernel/triangle_quadrature's momentRamp; setMomentRamp), or
  // kNoMomentRamp (setSecondMoments' default: the term at every distance).
  std::vector<Real> momentInvSize2;

  Index size() const { return static_cast<Index>(x.size()); }
  bool hasMoments() const { return !moment[0].empty(); }
  std::size_t bytes() const { return (7 + (hasMoments() ? 7 : 0)) * x.size() * sizeof(Real); }
};

// momentInvSize2 without a ramp: momentRamp(r^2 * this) is 1 for any r^2
// above 1e-30 (kernel frame: the scene's half-extent is 1).
constexpr double kNoMomentRamp = 1e30;

// Patch id's triangle's second moment about its centroid in the kernel
// frame, packed as kernel/triangle_quadrature's secondMoment, into m[6].
void secondMomentInFrame(const Patches& patches, const KernelFrame& frame, Index id, double m[6]);

// The cloud's moments from the patches' triangles: row r of the cloud is
// patch order[r] (every patch in its order when `order` is empty).
template <typename Real>
void setSecondMoments(PointCloud<Real>& cloud, const Patches& patches, const KernelFrame& frame,
                      std::span<const Index> order = {});

// The moment term ramped by each source's size (momentRamp): sizes #rows,
// longest edges in the kernel frame, in the cloud's row order. After
// setSecondMoments.
template <typename Real>
void setMomentRamp(PointCloud<Real>& cloud, std::span<const double> sizes) {
  if (cloud.momentInvSize2.size() != sizes.size()) {
    throw std::invalid_argument("setMomentRamp: a size per row of a cloud with moments (setSecondMoments first)");
  }
  for (std::size_t r = 0; r < sizes.size(); ++r) {
    cloud.momentInvSize2[r] = static_cast<Real>(1.0 / (sizes[r] * sizes[r]));
  }
}

template <typename Real>
PointCloud<Real> makePointCloud(const Patches& patches, const KernelFrame& frame);

extern template PointCloud<float> makePointCloud(const Patches&, const KernelFrame&);
extern template PointCloud<double> makePointCloud(const Patches&, const KernelFrame&);
extern template void setSecondMoments(PointCloud<float>&, const Patches&, const KernelFrame&, std::span<const Index>);
extern template void setSecondMoments(PointCloud<double>&, const Patches&, const KernelFrame&, std::span<const Index>);

}  // namespace radfmm
