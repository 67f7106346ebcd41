#pragma once
// Index tables of the cube's axes shared by the flat leaves' weights, the
// leaf weights and the in-plane P2P kernel.

namespace radfmm {

// The axes other than k, in increasing order: otherAxis(k, 0) < otherAxis(k, 1)
constexpr int otherAxis(int k, int which) {
  constexpr int other[3][2] = {{1, 2}, {0, 2}, {0, 1}};
  return other[k][which];
}

// Index of (i, j) in a packed half moment (xx, xy, xz, yy, yz, zz), as
// kernel/triangle_quadrature's secondMoment packs it
constexpr int packedMomentIndex(int i, int j) {
  constexpr int index[3][3] = {{0, 1, 2}, {1, 3, 4}, {2, 4, 5}};
  return index[i][j];
}

}  // namespace radfmm
