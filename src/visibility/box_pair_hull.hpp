#pragma once
// The convex hull of two axis-aligned boxes (a shaft, after Haines &
// Wallace, "Shaft culling for efficient ray-cast radiosity", 1991), by its
// facet normals: the far field's culling (far_field_culling.cpp) asks
// whether a triangle or a sphere can meet it. Every segment between a
// point of one box and a point of the other lies in the hull, so a
// triangle that some axis separates from the hull cuts none of them.
//
// The facet normals: a facet of conv(A u B) that is a face of neither box
// touches both, and needs three affinely independent points; an axis-
// aligned box touches a plane of normal d in one corner unless some d_k
// = 0, so one box touches it in an edge or a face along some axis k: the
// facet is parallel to e_k, its normal in the coordinate plane of the two
// other axes, and it projects to an edge of the 2-D hull of the boxes'
// projections onto that plane. The axes tried are therefore the three
// coordinate axes and the edge normals of the three projected 2-D hulls
// (at most 4 bridging edges each): with the axes of the far side (a
// triangle's normal, tested by the caller as its plane), a complete
// separating-axis set up to the edge-edge cross products, which are left
// out (an axis not tried only keeps a triangle, never drops one).

#include <array>

#include "scene/patches.hpp"

namespace radfmm {

class BoxPairHull {
 public:
  BoxPairHull(const Vec3& loA, const Vec3& hiA, const Vec3& loB, const Vec3& hiB);

  // Whether some axis has the ball of centre c and radius r strictly
  // outside the hull's slab, by more than `margin`.
  bool separatesSphere(const Vec3& c, double r, double margin) const;
  // The same for the triangle (p, q, s), along the hull's facet normals
  // and the cross products of the triangle's edges with the coordinate axes.
  bool separatesTriangle(const Vec3& p, const Vec3& q, const Vec3& s, double margin) const;

  int axes() const { return count_; }

 private:
  struct Axis {
    Vec3 d = Vec3::Zero();  // unit
    double lo = 0.0, hi = 0.0;  // the hull's extent along d
  };
  void add(const Vec3& d, const std::array<Vec3, 16>& corners);
  // 3 coordinate axes and at most 8 edges per projected hull (8 points)
  std::array<Axis, 27> axis_;
  int count_ = 0;
  std::array<Vec3, 2> centre_, half_;  // the two boxes
};

}  // namespace radfmm
