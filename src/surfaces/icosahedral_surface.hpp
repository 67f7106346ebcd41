#pragma once
// Icosahedral proxy and check surfaces (method.md, section 3): an
// icosahedron whose faces are split into four, k times, with the new vertices
// pushed out to the sphere (Loop-style geodesic subdivision), so the 20 * 4^k
// triangles are nearly equal and spread evenly over all directions.

#include "core/types.hpp"
#include "surfaces/surface.hpp"

namespace radfmm {

// The smallest level k >= 0 with 20 * 4^k >= count (method.md, "Counts"):
// 80 -> 1, 81 -> 2, 320 -> 2, anything up to 20 -> 0.
int icosahedralLevelFor(Index count);

// 20 * 4^level triangles whose vertices lie on the sphere (centre, radius).
// Each triangle is carried as a sample of the sphere:
//   centre  the flat triangle's centroid pushed radially onto the sphere, so
//           that every sample sits exactly at `radius` (the seed's surface
//           radius is a distance from the box centre; the flat centroids
//           would sit up to 20% inside it at level 0, 1.5% at level 2);
//   normal  radial: towards the centre when `facingCentre`, else outward
//           (the flat face normals differ from it by under 1 degree at level 2);
//   area    the flat triangle's area, so the areas sum to just under 4 pi r^2.
// Deterministic: by icosahedron face, then by child in subdivision order.
// `patch` is left empty. level in [0, 12]; radius > 0.
Surface icosahedralSurface(const Vec3& centre, double radius, int level, bool facingCentre);

// The flat triangles behind icosahedralSurface(centre, radius, level, ...),
// row i the triangle of sample i: #T by 9, vertices v0, v1, v2 (on the
// sphere), counter-clockwise seen from outside. For drawing the surfaces.
Eigen::Matrix<double, Eigen::Dynamic, 9> icosahedralTriangles(const Vec3& centre, double radius,
                                                              int level);

}  // namespace radfmm
