#pragma once
// What one shape's own triangles prove about it (issue 12, part 5; issue
// 11): planar (every vertex on one plane), convex seen from outside (every
// vertex behind every one of its triangles' planes: a sphere, a closed box)
// or from inside (every vertex in front: a room), and, for a pair of shapes,
// that they cannot face each other at all. The occlusion audit
// (occlusion_audit.hpp) builds on these facts; the fast methods read the
// last one alone (shape_facing.hpp), without the audit's occluder search.

#include <vector>

#include "scene/patches.hpp"
#include "visibility/support_tree.hpp"

namespace radfmm {

// Slack of every inequality, in kernel-frame units (the scene spans
// [-1, 1]): rounding of vertices that lie on a plane by construction (a
// quad's grid, two walls sharing an edge, a triangle's own vertices on its
// plane), far below any real offset (scene B's 3.2 mm non-planar wall is
// 1e-2 here).
constexpr double kShapeTolerance = 1e-9;

struct ShapeGeometry {
  std::vector<Vec3> vertices;  // 3 per triangle, kernel frame
  std::vector<Vec3> normals;   // 1 per triangle
  SupportTree support{{}};     // over the vertices
  Vec3 centre = Vec3::Zero();
  bool planar = false;
  Vec3 planeNormal = Vec3::Zero();
  double planeOffset = 0.0;    // planeNormal . x on the plane
  bool convexOutward = false;  // every vertex behind every triangle's plane
  bool convexInward = false;   // every vertex in front of every triangle's plane

  double maxAlong(const Vec3& u) const { return support.maxAlong(u); }
  double minAlong(const Vec3& u) const { return -support.maxAlong(-u); }
  // Every vertex of `other` in front of (>= -tol) every triangle plane of this shape.
  bool containsInFront(const ShapeGeometry& other) const;
};

// One per shape value 0 .. shapes - 1 of patches.shape (empty where a shape
// has no patch); the per-shape facts in parallel over the shapes.
std::vector<ShapeGeometry> shapeGeometries(const Patches& patches, int shapes);

// shapeGeometries' answer as one type, which SharedShapeGeometries
// (visibility/shared_shape_geometries.hpp) declares forward so that its
// readers need not include this header.
struct ShapeGeometries {
  std::vector<ShapeGeometry> shapes;
};

// s and t cannot exchange: no point of one is in front of the other
// (`same`: s is t). A shape with itself when planar or convex from outside;
// two shapes when one lies wholly behind (or on) the other's plane, the
// other planar. For every patch pair (i on s, j on t) it bounds both clamps
// of Eq. (2) by the slack: n_i.(c_j - c_i) <= tol or -n_j.(c_j - c_i) <= tol
// (the centres are convex combinations of vertices), so the point kernel,
// the quadrature rules and the exact factor of the pair are 0 where no
// vertex lies in front of the plane. Where one lies within tol of its front
// (a shape bent by rounding), the point kernel is at most
// A_j tol^2 / (pi r^4), but the exact (polygon) factor of two adjacent
// triangles only O(tol / h), h their size: about 1e-8 at tol = 1e-9, which
// the skip drops. Bit-identity with the old near field is measured (scenes A
// and B, tests/test_zero_by_shape.cpp), not guaranteed.
bool cannotFace(const ShapeGeometry& s, const ShapeGeometry& t, bool same);

}  // namespace radfmm
