#include "visibility/shape_geometry.hpp"

#include <cmath>

#include "visibility/closed_convexity.hpp"

namespace radfmm {

bool ShapeGeometry::containsInFront(const ShapeGeometry& other) const {
  for (std::size_t f = 0; f < normals.size(); ++f) {
    if (other.support.anyAbove(-normals[f], -normals[f].dot(vertices[3 * f]) + kShapeTolerance)) {
      return false;
    }
  }
  return true;
}

std::vector<ShapeGeometry> shapeGeometries(const Patches& patches, int shapes) {
  const KernelFrame frame = kernelFrame(patches);
  std::vector<ShapeGeometry> g(static_cast<std::size_t>(shapes));
  for (Index i = 0; i < patches.size(); ++i) {
    ShapeGeometry& s = g[static_cast<std::size_t>(patches.shape[static_cast<std::size_t>(i)])];
    for (int c = 0; c < 3; ++c) {
      s.vertices.push_back(frame.fromWorld(Vec3(patches.vertices(i, 3 * c),
                                                patches.vertices(i, 3 * c + 1),
                                                patches.vertices(i, 3 * c + 2))));
    }
    s.normals.push_back(patches.normal.row(i).transpose());
  }
#pragma omp parallel for schedule(dynamic, 1)
  for (int k = 0; k < shapes; ++k) {
    ShapeGeometry& s = g[static_cast<std::size_t>(k)];
    if (s.vertices.empty()) continue;
    for (const Vec3& v : s.vertices) s.centre += v;
    s.centre /= static_cast<double>(s.vertices.size());
    // Planar: every vertex on the first triangle's plane, every triangle facing its way
    const Vec3 n = s.normals[0];
    const double a = n.dot(s.vertices[0]);
    s.planar = true;
    for (const Vec3& v : s.vertices) s.planar = s.planar && std::abs(n.dot(v) - a) <= kShapeTolerance;
    for (const Vec3& m : s.normals) s.planar = s.planar && m.dot(n) > 0.0;
    if (s.planar) {
      s.planeNormal = n;
      s.planeOffset = a;
    }
    // Convex from outside or from inside; not asked of a planar shape (it
    // is neither), where every vertex lies on every plane, so that no
    // support query could stop early: O(#triangles^2), 21 s for scene B's
    // walls at N = 1e5
    // The distinct points once, for the support tree and the convexity proof
    WeldedTriangles welded = weldTriangles(s.vertices);
    s.support = SupportTree(welded.points);
    if (s.planar) continue;
    // A closed convex mesh proved so in linear time (a sphere: one support
    // query per triangle cost O(sqrt n) each, most of the audit); the other
    // direction, or both where that proof does not apply (a border, a
    // rotated box's rounded flat creases), by the scan per triangle, whose
    // answers these are either way: a convex shape's first query finds a
    // vertex well behind its plane and ends the scan of "inward"
    const ClosedConvexity closed = closedConvexity(s.vertices, welded, s.normals, kShapeTolerance);
    const bool scanOut = closed != ClosedConvexity::Outward;
    const bool scanIn = closed != ClosedConvexity::Inward;
    bool out = true, in = true;
    for (std::size_t f = 0; f < s.normals.size() && ((out && scanOut) || (in && scanIn)); ++f) {
      const Vec3& m = s.normals[f];
      const double b = m.dot(s.vertices[3 * f]);
      out = out && (!scanOut || !s.support.anyAbove(m, b + kShapeTolerance));
      in = in && (!scanIn || !s.support.anyAbove(-m, -b + kShapeTolerance));
    }
    s.convexOutward = out;
    s.convexInward = in;
  }
  return g;
}

bool cannotFace(const ShapeGeometry& s, const ShapeGeometry& t, bool same) {
  if (same) return s.planar || s.convexOutward;
  const auto behind = [](const ShapeGeometry& plane, const ShapeGeometry& other) {
    return plane.planar &&
           !other.support.anyAbove(plane.planeNormal, plane.planeOffset + kShapeTolerance);
  };
  return behind(s, t) || behind(t, s);
}

}  // namespace radfmm
