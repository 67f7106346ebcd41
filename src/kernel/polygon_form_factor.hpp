#pragma once
// The exact form factor from a point to a whole planar triangle (issue 4;
// method.md, section 1): Lambert's contour integral over the part of the
// triangle in front of the receiver's tangent plane,
//
//   F(x, n -> T) = (1 / 2 pi) sum_k gamma_k n . (b_k x a_k) / |a_k x b_k|,
//   a_k = v_k - x,  b_k = v_(k+1) - x,  gamma_k = angle(a_k, b_k),
//
// with the vertices in the triangle's own order (counter-clockwise seen from
// its front, method.md, section 1), hence b x a. Unlike the point rule (2)
// it is bounded (F <= 1 for any triangle) and additive: the factors of the
// triangles of a closed polyhedral room sum to 1 at every receiver.

namespace radfmm {

// x and n: receiver point and unit normal; v: the source triangle's
// vertices v0, v1, v2 (9 numbers). Returns 0 when x is behind or on the
// triangle's plane, or when no part of the triangle is in front of x's
// tangent plane. Finite for any finite input; degenerate (zero-area)
// triangles give 0.
double polygonFormFactor(const double x[3], const double n[3], const double v[9]);

}  // namespace radfmm
