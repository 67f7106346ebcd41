#pragma once
// What every box method shares: the box grid over the patch centres (kernel
// frame), the patches sorted by box as a point cloud for the pair loops and
// as double-precision Surfaces for the fits, and index ranges over
// box-ordered arrays (near boxes, far boxes).

#include <utility>
#include <vector>

#include "boxes/box_grid.hpp"
#include "kernel/p2p.hpp"
#include "surfaces/surface.hpp"

namespace radfmm {

// Half-open index ranges [first, second).
using Ranges = std::vector<std::pair<Index, Index>>;

// The ranges of a box-ordered array (box b owns offsets[b] .. offsets[b+1])
// covering the boxes in `boxes` (ascending), adjacent ranges merged.
Ranges rangesOf(const std::vector<Index>& offsets, const std::vector<int>& boxes);
// The ranges covering every box NOT in `excluded` (ascending).
Ranges rangesExcept(const std::vector<Index>& offsets, const std::vector<int>& excluded);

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
