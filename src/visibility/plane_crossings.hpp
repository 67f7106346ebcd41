#pragma once
// Where the segments between two convex sets cross a plane (the far
// field's culling, far_field_culling.cpp): with P on the closed side
// sign . h >= 0 of the plane h(x) = n . x - o = 0 and Q strictly on the
// other, every segment [p, q] crosses the plane once, and the crossings
// lie in the convex hull of the crossings of the segments between P's and
// Q's corners (for a fixed end, the crossing is a central projection of
// the other end from it, which maps convex combinations to convex
// combinations; the far classifier's hidden proof uses the same fact). A
// triangle of the plane that this hull misses cuts none of them.

#include <array>
#include <span>

#include "scene/patches.hpp"

namespace radfmm {

// The corners of the box [lo, hi] clipped to sign (n . x - o) >= c: its
// corners there and its edges' crossings of the plane sign (n . x - o) =
// c; at most 20. Returns how many.
int clipBox(const Vec3& lo, const Vec3& hi, const Vec3& n, double o, double sign, double c,
            std::array<Vec3, 20>& out);

// Whether the crossings of the plane (n, o) by the segments between the
// points p (on the closed side sign . h >= 0) and q (strictly on the other)
// all lie more than `margin` outside the triangle t of that plane, by one
// of its edges' lines.
bool crossingsMissTriangle(const std::array<Vec3, 3>& t, const Vec3& n, double o,
                           std::span<const Vec3> p, std::span<const Vec3> q, double margin);

}  // namespace radfmm
