// The culling proof's second look at a cutter that is a shape of one of
// the two groups (far_field_classifier.hpp, culled): a nearly planar wall
// (scene C's measured left wall, a twisted quad ~3 mm off planar) against
// the room in front of it. At the group level its own triangles fail the
// plane test: the group's wall vertices lie on both sides of the planes
// of the wall's other triangles. Per wall patch i of the group, a triangle
// T of the wall (not i itself: the tracer never counts the end triangles)
// cuts no segment from i to the other group B when
//
//  1. some axis separates T from the hull of i's box and B's box;
//  2. i and B lie on one closed side of T's plane (culled's own test);
//  3. T lies on the closed back side of i's plane and B on its closed
//     front side: a segment from i to B meets that plane only at its end
//     on i, or lies in it (B's patch in i's plane: no exchange), and T
//     meets the closed front side only in the plane (a ridge between i
//     and T);
//  4. B is strictly on one side of T's plane, at least D from it, and i
//     reaches at most delta to the other side: a segment from x on i
//     (at depth eta <= delta) to y in B crosses the plane at t = eta /
//     (eta + h(y)) <= delta / D of its length L, within delta L / D of x;
//     T farther than that from i (by bounding spheres) cuts none. (Two
//     wall triangles far apart, each plane slicing the other's.)
//
// The group's patches off the shape are tried together, as a group.

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "visibility/far_field_detail.hpp"

namespace radfmm {

namespace {

// Patches of the shape in a group beyond which the per-patch look is not
// tried (the pair is then refined or traced, as before): it costs a
// traversal of the shape's tree per patch.
constexpr std::size_t kOwnPatchCap = 256;

// A lower bound on the distance between triangle T (unit normal nT,
// plane nT . x = oT) and the part of triangle t (unit normal nt) on the
// side of T's plane opposite to `sign` (sign > 0: where h < 0): that part
// clipped out (at most 4 corners), then the best separation along the
// in-plane normals of both polygons' edges and the line of their centres.
// Infinite where no part of t lies there.
double gapToFarPart(const std::array<Vec3, 3>& T, const Vec3& nT, double oT, double sign,
                    const std::array<Vec3, 3>& t, const Vec3& nt) {
  std::array<Vec3, 4> part;
  int m = 0;
  for (int k = 0; k < 3; ++k) {
    const Vec3& a = t[static_cast<std::size_t>(k)];
    const Vec3& b = t[static_cast<std::size_t>((k + 1) % 3)];
    const double ha = sign * (nT.dot(a) - oT), hb = sign * (nT.dot(b) - oT);
    if (ha <= 0.0) part[static_cast<std::size_t>(m++)] = a;
    if ((ha < 0.0 && hb > 0.0) || (ha > 0.0 && hb < 0.0)) {
      part[static_cast<std::size_t>(m++)] = a + (ha / (ha - hb)) * (b - a);
    }
  }
  if (m == 0) return std::numeric_limits<double>::infinity();
  const auto along = [&](const Vec3& d) {
    double plo = std::numeric_limits<double>::infinity(), phi = -plo, tlo = plo, thi = -plo;
    for (int k = 0; k < m; ++k) {
      const double x = d.dot(part[static_cast<std::size_t>(k)]);
      plo = std::min(plo, x);
      phi = std::max(phi, x);
    }
    for (const Vec3& v : T) {
      tlo = std::min(tlo, d.dot(v));
      thi = std::max(thi, d.dot(v));
    }
    return std::max(plo - thi, tlo - phi);
  };
  double gap = -std::numeric_limits<double>::infinity();
  for (int k = 0; k < 3; ++k) {
    const Vec3 d = nT.cross(T[static_cast<std::size_t>((k + 1) % 3)] - T[static_cast<std::size_t>(k)]);
    if (d.squaredNorm() > 0.0) gap = std::max(gap, along(d.normalized()));
  }
  for (int k = 0; k < m; ++k) {
    const Vec3 d = nt.cross(part[static_cast<std::size_t>((k + 1) % m)] - part[static_cast<std::size_t>(k)]);
    if (d.squaredNorm() > 0.0) gap = std::max(gap, along(d.normalized()));
  }
  return gap;
}

}  // namespace

bool FarFieldClassifier::SphereTree::reachesFromPatch(Index self, const std::array<Vec3, 3>& t,
                                                      const Vec3& n, const Group& other) const {
  if (nodes.empty()) return false;
  Vec3 lo = t[0].cwiseMin(t[1]).cwiseMin(t[2]), hi = t[0].cwiseMax(t[1]).cwiseMax(t[2]);
  const BoxPairHull hull(lo, hi, other.lo, other.hi);
  std::array<Vec3, 16> corners;
  const std::array<Vec3, 8> ca = boxCorners(lo, hi), cb = boxCorners(other.lo, other.hi);
  std::copy(ca.begin(), ca.end(), corners.begin());
  std::copy(cb.begin(), cb.end(), corners.begin() + 8);
  const Vec3 c = (t[0] + t[1] + t[2]) / 3.0;
  const double r = std::max({(t[0] - c).norm(), (t[1] - c).norm(), (t[2] - c).norm()});
  const double length = (c - other.centre).norm() + r + other.radius;  // bounds every segment's
  const double o = n.dot(t[0]);
  // Test 3's half for B: B on the closed front side of i's plane
  const bool otherInFront = groupHeights(n, o, other).first >= -kPlaneTolerance;
  std::vector<int> stack{0};
  while (!stack.empty()) {
    const Node& node = nodes[static_cast<std::size_t>(stack.back())];
    stack.pop_back();
    if (hull.separatesSphere(node.centre, node.radius, kPlaneTolerance)) continue;
    if (oneSide(node, corners)) continue;
    if (node.left < 0) {
      for (int k = node.begin; k < node.end; ++k) {
        const auto u = static_cast<std::size_t>(k);
        if (id[u] == self) continue;
        const std::array<Vec3, 3>& s = corner[u];
        // 1. the shaft
        if (hull.separatesTriangle(s[0], s[1], s[2], kPlaneTolerance)) continue;
        // 2. T's plane: i and B on one closed side
        const auto [ilo, ihi] = heightRange(normal[u], offset[u], t);
        const auto [blo, bhi] = groupHeights(normal[u], offset[u], other);
        if (std::min(ilo, blo) >= -kPlaneTolerance || std::max(ihi, bhi) <= kPlaneTolerance) continue;
        // 3. i's plane: T behind, B in front
        if (otherInFront && heightRange(n, o, s).second <= kPlaneTolerance) continue;
        // 4. B strictly on one side, i barely on the other: T out of reach
        // of the crossings from the part of i across the plane
        if (blo > kPlaneTolerance || bhi < -kPlaneTolerance) {
          const double sign = blo > kPlaneTolerance ? 1.0 : -1.0;
          const double gap = std::max((centre[u] - c).norm() - radius[u] - r,
                                      gapToFarPart(s, normal[u], offset[u], sign, t, n));
          const double delta = std::max(0.0, sign > 0.0 ? -ilo : ihi), near = sign > 0.0 ? blo : -bhi;
          if (crossingClear(delta, near, gap, length)) continue;
        }
        return true;
      }
      continue;
    }
    stack.push_back(node.left);
    stack.push_back(node.right);
  }
  return false;
}

// Whether shape s, a shape of group g and not of `other`, cuts no segment
// between the two: per patch of g on s (reachesFromPatch), and g's other
// patches as one group.
bool FarFieldClassifier::ownShapeClear(int g, int other, int s) const {
  const KernelFrame& frame = scene_.frame();
  const auto vertex = [&](Index i, int c) {
    return frame.fromWorld(Vec3(patches_.vertices(i, 3 * c), patches_.vertices(i, 3 * c + 1),
                                patches_.vertices(i, 3 * c + 2)));
  };
  const Group& go = groupData_[static_cast<std::size_t>(other)];
  const SphereTree& tree = shapeTrees_[static_cast<std::size_t>(s)];
  std::vector<Index> on, off;
  for (Index i : group(g)) (patches_.shape[static_cast<std::size_t>(i)] == s ? on : off).push_back(i);
  if (on.size() > kOwnPatchCap) return false;
  for (Index i : on) {
    const std::array<Vec3, 3> t = {vertex(i, 0), vertex(i, 1), vertex(i, 2)};
    if (tree.reachesFromPatch(i, t, patches_.normal.row(i).transpose(), go)) return false;
  }
  if (off.empty()) return true;
  // The rest as a group of its own: its box, centre, radius and vertices
  Group rest;
  rest.lo = Vec3::Constant(std::numeric_limits<double>::infinity());
  rest.hi = -rest.lo;
  for (Index i : off) {
    const auto k = static_cast<std::uint32_t>(rest.vertices.size());
    rest.triangles.push_back({k, k + 1, k + 2});
    for (int c = 0; c < 3; ++c) {
      rest.vertices.push_back(vertex(i, c));
      rest.lo = rest.lo.cwiseMin(rest.vertices.back());
      rest.hi = rest.hi.cwiseMax(rest.vertices.back());
    }
  }
  rest.centre = 0.5 * (rest.lo + rest.hi);
  for (const Vec3& v : rest.vertices) rest.radius = std::max(rest.radius, (v - rest.centre).norm());
  std::array<Vec3, 16> corners;
  const std::array<Vec3, 8> ca = boxCorners(rest.lo, rest.hi), cb = boxCorners(go.lo, go.hi);
  std::copy(ca.begin(), ca.end(), corners.begin());
  std::copy(cb.begin(), cb.end(), corners.begin() + 8);
  const BoxPairHull hull(rest.lo, rest.hi, go.lo, go.hi);
  return !tree.reaches(rest.centre, go.centre, std::max(rest.radius, go.radius), corners, hull, rest, go);
}

}  // namespace radfmm
