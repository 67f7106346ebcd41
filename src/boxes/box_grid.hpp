#pragma once
// The box structure of the pre-FMM and SLFMM (method.md, section 2; the
// seed's Figure 3): the bounding cube of the patch centres divided into K^3
// boxes, patches sorted by box, only non-empty boxes kept, and for each box
// its neighbourhood (itself and up to 26 neighbours). Every other box is far.

#include <array>
#include <vector>

#include "core/types.hpp"

namespace radfmm {

struct BoxGrid {
  int k = 1;                 // boxes per axis
  Vec3 lo = Vec3::Zero();    // corner of the bounding cube
  double halfWidth = 0.0;    // h: half the side of one box

  // Non-empty boxes b = 0..B-1, in lexicographic (x, y, z) cell order.
  std::vector<std::array<int, 3>> cell;  // #B, integer cell coordinates
  std::vector<Index> begin;              // #B+1: patches of box b are order[begin[b] .. begin[b+1])
  std::vector<Index> order;              // #N: patch ids sorted by box (stable: id order inside a box)
  std::vector<int> boxOfPatch;           // #N: non-empty box index of each patch id
  std::vector<std::vector<int>> near;    // #B: neighbourhood, ascending, the box itself included

  int boxes() const { return static_cast<int>(cell.size()); }
  Index patchesIn(int b) const { return begin[b + 1] - begin[b]; }
  Vec3 centre(int b) const;
  // The radius of the sphere through a box's corners, sqrt(3) h (method.md, section 3).
  double outerRadius() const;
};

// K >= 1. Centres are #N by 3. The cube is the bounding box of the centres
// made cubic (its largest side) and grown by a relative 1e-9 so that no
// centre sits on the far faces.
BoxGrid makeBoxGrid(const Vec3Field& centres, int k);

}  // namespace radfmm
