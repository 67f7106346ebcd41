#pragma once
// The far-field classifier's own data (far_field_classifier.hpp), shared by
// its three files: the classifier and its rays (far_field_classifier.cpp),
// the culling proof (far_field_culling.cpp) and the no-ray hidden proofs
// (far_field_hidden_proofs.cpp). Included by those files only.

#include <algorithm>
#include <array>
#include <cstdint>
#include <limits>
#include <span>
#include <utility>
#include <vector>

#include "visibility/box_pair_hull.hpp"
#include "visibility/far_field_classifier.hpp"

namespace radfmm {

// The audit's slack for vertices on a plane (occlusion_audit.cpp), in
// kernel-frame units.
inline constexpr double kPlaneTolerance = 1e-9;

// A binary tree of bounding spheres over one shape's triangles.
struct FarFieldClassifier::SphereTree {
  struct Node {
    Vec3 centre = Vec3::Zero();
    double radius = 0.0;
    Vec3 nlo = Vec3::Zero(), nhi = Vec3::Zero();  // the box of its triangles' normals
    // The range of offset_k - normal_k . centre over its triangles: each
    // plane's height above the node's centre (0 for a planar shape's)
    double dlo = 0.0, dhi = 0.0;
    int begin = 0, end = 0, left = -1, right = -1;
  };
  std::vector<Vec3> centre;
  std::vector<double> radius;
  std::vector<Vec3> normal;     // each triangle's plane: normal . x = offset
  std::vector<double> offset;
  std::vector<std::array<Vec3, 3>> corner;  // each triangle's vertices
  std::vector<Index> id;                    // each triangle's patch
  std::vector<Node> nodes;

  void build() {
    if (!centre.empty()) make(0, static_cast<int>(centre.size()));
  }

  int make(int begin, int end);

  // Whether every triangle of node n has all corners on one closed side
  // of its plane, by bounds: h = n_k . x - offset_k = n_k . (x - c) -
  // (offset_k - n_k . c), the first term in the range of the node's normal
  // box, the second in [dlo, dhi].
  static bool oneSide(const Node& n, const std::array<Vec3, 16>& corners);

  // Whether some triangle may cut a segment between the two groups:
  // its sphere meets the capsule of radius r around [p, q], the hull of
  // the two groups' boxes (box_pair_hull.hpp) meets the triangle, and its
  // plane has points of the two groups strictly on either side, first by
  // `corners` (the boxes' 16), then by the groups' own vertices, and is not out of
  // reach of the crossings (crossingClear).
  // A triangle whose plane has both groups on one closed side meets a
  // segment between them only where the segment touches the plane, at an
  // end (its own patch or one coplanar with it, within the untraced ends'
  // margin) or along it (both patches in the plane: no exchange), so it
  // cuts none (a room's nearly planar wall against the pairs in front of
  // it).
  bool reaches(const Vec3& p, const Vec3& q, double r, const std::array<Vec3, 16>& corners,
               const BoxPairHull& hull, const Group& a, const Group& b) const;

  // Bounds on the heights n . x - o of group g's points: its box's where
  // the box lies strictly on one side (the common case, a group far from
  // the plane: no scan), else its vertices' own range.
  static std::pair<double, double> groupHeights(const Vec3& n, double o, const Group& g);

  // reaches, for the segments from one patch of the tree's own shape
  // (`self`: its corners t and unit normal n) to group `other`, with two
  // more ways to clear a triangle T (far_field_own_shape.cpp).
  bool reachesFromPatch(Index self, const std::array<Vec3, 3>& t, const Vec3& n,
                        const Group& other) const;
};

struct FarFieldClassifier::Group {
  Vec3 lo = Vec3::Zero(), hi = Vec3::Zero();  // the vertices' bounding box, kernel frame
  Vec3 centre = Vec3::Zero();  // of the vertices' bounding box, kernel frame
  double radius = 0.0;         // to the farthest vertex
  std::vector<Vec3> vertices;  // distinct, kernel frame
  std::vector<std::array<std::uint32_t, 3>> triangles;  // each patch's, into vertices
  std::vector<int> shapes;     // ascending, distinct
  std::vector<Index> samples;  // patch ids
};

// min and max of n . x - o over points.
inline std::pair<double, double> heightRange(const Vec3& n, double o, std::span<const Vec3> points) {
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const Vec3& x : points) {
    const double h = n.dot(x) - o;
    lo = std::min(lo, h);
    hi = std::max(hi, h);
  }
  return {lo, hi};
}

// Whether a triangle T cuts no segment from a set S to a set O by where
// those segments cross T's plane: O strictly on one side, at least D from
// it, S at most delta across on the other side. A segment from x in S at
// depth eta <= delta to y in O crosses the plane at t = eta / (eta + h(y))
// <= delta / (delta + D) of its length from x, so
//  - within the part the tracer leaves out (kSegmentEnds of the length at
//    either end, occlusion_scene.hpp: the per-pair rule's rays never see
//    a hit there) when that bound is below 0.9 kSegmentEnds and D is at
//    least kCrossingFloor (the float rounding of the traced points and
//    triangles, ~6e-8 in the kernel frame, moves the crossing's t by about
//    6e-8 / D: below the 1e-5 margin), or
//  - within delta L / (delta + D) of x (L bounds the segments' lengths): T
//    farther than that from S (gap: a lower bound on their distance) cuts
//    none.
// (A nearly planar wall: the floor's edge along it lies a hair behind the
// planes of the wall's triangles that touch it at a corner only.)
inline constexpr double kCrossingFloor = 1e-2;  // kernel-frame units
// The float rounding of the traced points and triangles (about 6e-8 in the
// kernel frame), with room: where a proof turns on a crossing's position,
// it moves by up to this times the segment's length over its far end's
// distance from the plane.
inline constexpr double kFloatSlack = 1e-7;

inline bool crossingClear(double delta, double D, double gap, double length) {
  const double t = delta / (delta + D);
  return (t <= 0.9 * static_cast<double>(kSegmentEnds) && D >= kCrossingFloor) ||
         gap > t * length + kPlaneTolerance + kFloatSlack * (1.0 + length / D);
}

// A lower bound on the distance between the triangle t (unit normal n)
// and the box [lo, hi]: the best separation along the box's axes, the
// triangle's normal and its edges' in-plane normals.
inline double gapTriangleBox(const std::array<Vec3, 3>& t, const Vec3& n, const Vec3& lo, const Vec3& hi) {
  const Vec3 c = 0.5 * (lo + hi), half = 0.5 * (hi - lo);
  const auto along = [&](const Vec3& d) {
    const double m = d.dot(c), r = d.cwiseAbs().dot(half);
    const double u = d.dot(t[0]), v = d.dot(t[1]), w = d.dot(t[2]);
    return std::max(std::min({u, v, w}) - (m + r), (m - r) - std::max({u, v, w}));
  };
  double gap = along(n);
  for (int k = 0; k < 3; ++k) gap = std::max(gap, along(Vec3::Unit(k)));
  for (int k = 0; k < 3; ++k) {
    const Vec3 d = n.cross(t[static_cast<std::size_t>((k + 1) % 3)] - t[static_cast<std::size_t>(k)]);
    if (d.squaredNorm() > 0.0) gap = std::max(gap, along(d.normalized()));
  }
  return gap;
}

// The box of g's patches with a vertex strictly across the plane (n, o)
// from `sign` (sign > 0: below it): every point of g across lies in one of
// them. False where there is none.
inline bool acrossBox(const Vec3& n, double o, double sign, std::span<const Vec3> vertices,
                      std::span<const std::array<std::uint32_t, 3>> triangles, Vec3& lo, Vec3& hi) {
  lo = Vec3::Constant(std::numeric_limits<double>::infinity());
  hi = -lo;
  bool any = false;
  for (const auto& t : triangles) {
    bool across = false;
    for (std::uint32_t k : t) across = across || sign * (n.dot(vertices[k]) - o) < -kPlaneTolerance;
    if (!across) continue;
    any = true;
    for (std::uint32_t k : t) {
      lo = lo.cwiseMin(vertices[k]);
      hi = hi.cwiseMax(vertices[k]);
    }
  }
  return any;
}

inline std::pair<double, double> FarFieldClassifier::SphereTree::groupHeights(const Vec3& n, double o,
                                                                             const Group& g) {
  const double m = n.dot(0.5 * (g.lo + g.hi)) - o, r = n.cwiseAbs().dot(0.5 * (g.hi - g.lo));
  if (m - r > kPlaneTolerance || m + r < -kPlaneTolerance) return {m - r, m + r};
  return heightRange(n, o, g.vertices);
}

// The eight corners of a box.
inline std::array<Vec3, 8> boxCorners(const Vec3& lo, const Vec3& hi) {
  std::array<Vec3, 8> c;
  for (int k = 0; k < 8; ++k) {
    c[static_cast<std::size_t>(k)] = Vec3(k & 1 ? hi[0] : lo[0], k & 2 ? hi[1] : lo[1], k & 4 ? hi[2] : lo[2]);
  }
  return c;
}

}  // namespace radfmm
