#pragma once
// What every box method shares: the box grid over the patch centres (kernel
// frame), and the patches sorted by box as a point cloud for the pair loops
// and as double-precision Surfaces for the fits.

#include <vector>

#include "boxes/box_grid.hpp"
#include "kernel/p2p.hpp"
#include "surfaces/surface.hpp"

namespace radfmm {

template <typename Real>
struct BoxLayout {
  BoxGrid grid;              // in the kernel frame
  PointCloud<Real> sorted;   // patches in box order (grid.order)
  Surface sortedSurface;     // the same in double, for the fits

  int boxes() const { return grid.boxes(); }
  Index begin(int b) const { return grid.begin[static_cast<size_t>(b)]; }
  Index end(int b) const { return grid.begin[static_cast<size_t>(b) + 1]; }
  // The patches of box b as a Surface (rows of sortedSurface).
  Surface boxSurface(int b) const;
};

template <typename Real>
BoxLayout<Real> makeBoxLayout(const Patches& patches, int k);

// A triangle set as a point cloud (kernel frame already).
template <typename Real>
PointCloud<Real> toPointCloud(const Surface& s);

}  // namespace radfmm
