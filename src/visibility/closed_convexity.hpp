#pragma once
// A linear-time proof that a closed triangle mesh bounds a convex body
// (issue 12: the audit's convexity of shape_geometry.hpp spent one support
// query per triangle, O(sqrt n) each on a sphere, most of the audit).
//
// The theorem used (Hadamard for smooth surfaces; van Heijenoort, "On
// locally convex manifolds", Comm. Pure Appl. Math. 5, 1952, for any
// locally convex one; Alexandrov, "Convex Polyhedra", for polyhedra): a
// compact connected surface immersed in R^3 that is locally convex at every
// point is the boundary of a convex body. Local convexity at edges alone is
// not enough: a bipyramid over a pentagram has every edge convex, but its
// apexes' stars wind twice around their axes and the surface cuts itself.
// So it is asked of every vertex's star, which is locally convex when
//   (a) every edge at the vertex is convex or flat (the opposite vertex of
//       one triangle behind or on the other's plane: a filtered exact sign,
//       Shewchuk's orient3d error bound, so that no rounding decides it);
//   (b) one direction a has a.n > 0 for every triangle of the star, with a
//       margin far above rounding (the star's projection along a keeps
//       every triangle's orientation);
//   (c) the projected triangles' angles at the vertex sum to 2 pi, not
//       4 pi or more (the star covers a disc once: it is the graph of a
//       concave piecewise linear function over the plane normal to a,
//       hence locally the boundary of a convex body).
// With (d) a closed, connected, oriented 2-manifold (vertices welded by
// their exact coordinates; each vertex's triangles one cycle) the theorem
// gives a convex body whose boundary the mesh is, so every vertex lies
// exactly behind (Outward) or in front of (Inward) every triangle's plane.
// Last, (e) the stored unit normals agree with the vertices' own (1e-11,
// triangles not slivers) so that the same holds of the planes shape_geometry
// uses, within far less than its tolerance.
//
// A mesh failing any step (a border, a crease that rounding could flip,
// a dent, two pieces, a sliver) is Unproved, never "not convex": the caller
// then scans as before, so the answers are those of the scan either way.

#include <vector>

#include "core/types.hpp"

namespace radfmm {

enum class ClosedConvexity {
  Unproved,  // not shown here; the caller decides by a scan
  Outward,   // every vertex behind (or on) every triangle's plane: a sphere, a closed box
  Inward,    // every vertex in front of (or on) every triangle's plane: a closed room
};

// The triangles' corners over their distinct points, equal by exact
// coordinates (a generator's shared vertex is copied bit for bit into each
// of its triangles): corner c of triangle f is points[corner[3 f + c]].
// points: sorted by x, then y, then z (the order SupportTree keeps).
struct WeldedTriangles {
  std::vector<Vec3> points;
  std::vector<int> corner;  // #T * 3
};
WeldedTriangles weldTriangles(const std::vector<Vec3>& vertices);

// vertices: 3 per triangle (#T * 3, in the triangle's order, the front
// normal (v1 - v0) x (v2 - v0)); welded: weldTriangles(vertices); normals:
// #T unit normals. tolerance: the slack of the caller's "behind"
// (kShapeTolerance), which the normals' disagreement times the mesh's
// diameter must stay well below. Linear in #T.
ClosedConvexity closedConvexity(const std::vector<Vec3>& vertices, const WeldedTriangles& welded,
                                const std::vector<Vec3>& normals, double tolerance);

}  // namespace radfmm
