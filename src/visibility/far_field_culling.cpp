// The far classifier's culling proof (far_field_classifier.hpp): the shapes
// that may cut the segments between two groups, and whether a triangle of
// one of them reaches into the groups' capsule, by a tree of bounding
// spheres over each shape's triangles.

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numeric>

#include "visibility/far_field_detail.hpp"
#include "visibility/plane_crossings.hpp"

namespace radfmm {

namespace {

// How far outside a triangle the crossings must all lie (kernel frame):
// above the float rounding of the traced points (~6e-8), so that a ray the
// tracer casts in floats cannot graze the triangle the proof cleared.
constexpr double kCrossingMargin = 1e-6;

// Distance from x to the segment [p, q].
double distanceToSegment(const Vec3& x, const Vec3& p, const Vec3& q) {
  const Vec3 d = q - p;
  const double len2 = d.squaredNorm();
  const double t = len2 > 0.0 ? std::clamp((x - p).dot(d) / len2, 0.0, 1.0) : 0.0;
  return (p + t * d - x).norm();
}

}  // namespace

int FarFieldClassifier::SphereTree::make(int begin, int end) {
  Node node;
  node.begin = begin;
  node.end = end;
  Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  for (int k = begin; k < end; ++k) {
    lo = lo.cwiseMin(centre[static_cast<std::size_t>(k)]);
    hi = hi.cwiseMax(centre[static_cast<std::size_t>(k)]);
  }
  node.centre = 0.5 * (lo + hi);
  node.nlo = Vec3::Constant(std::numeric_limits<double>::infinity());
  node.nhi = -node.nlo;
  node.dlo = std::numeric_limits<double>::infinity();
  node.dhi = -node.dlo;
  for (int k = begin; k < end; ++k) {
    const auto u = static_cast<std::size_t>(k);
    node.radius = std::max(node.radius, (centre[u] - node.centre).norm() + radius[u]);
    node.nlo = node.nlo.cwiseMin(normal[u]);
    node.nhi = node.nhi.cwiseMax(normal[u]);
    const double d = offset[u] - normal[u].dot(node.centre);
    node.dlo = std::min(node.dlo, d);
    node.dhi = std::max(node.dhi, d);
  }
  const int self = static_cast<int>(nodes.size());
  nodes.push_back(node);
  if (end - begin > 4) {
    int axis = 0;
    (hi - lo).maxCoeff(&axis);
    std::vector<int> order(static_cast<std::size_t>(end - begin));
    std::iota(order.begin(), order.end(), begin);
    const int mid = (end - begin) / 2;
    std::nth_element(order.begin(), order.begin() + mid, order.end(), [&](int a, int b) {
      return centre[static_cast<std::size_t>(a)][axis] < centre[static_cast<std::size_t>(b)][axis];
    });
    std::vector<Vec3> c, nn;
    std::vector<double> r, o;
    std::vector<std::array<Vec3, 3>> v;
    std::vector<Index> ids;
    for (int k : order) {
      c.push_back(centre[static_cast<std::size_t>(k)]);
      r.push_back(radius[static_cast<std::size_t>(k)]);
      nn.push_back(normal[static_cast<std::size_t>(k)]);
      o.push_back(offset[static_cast<std::size_t>(k)]);
      v.push_back(corner[static_cast<std::size_t>(k)]);
      ids.push_back(id[static_cast<std::size_t>(k)]);
    }
    std::copy(c.begin(), c.end(), centre.begin() + begin);
    std::copy(r.begin(), r.end(), radius.begin() + begin);
    std::copy(nn.begin(), nn.end(), normal.begin() + begin);
    std::copy(o.begin(), o.end(), offset.begin() + begin);
    std::copy(v.begin(), v.end(), corner.begin() + begin);
    std::copy(ids.begin(), ids.end(), id.begin() + begin);
    const int left = make(begin, begin + mid);
    const int right = make(begin + mid, end);
    nodes[static_cast<std::size_t>(self)].left = left;
    nodes[static_cast<std::size_t>(self)].right = right;
  }
  return self;
}

bool FarFieldClassifier::SphereTree::oneSide(const Node& n,
                                             const std::array<Vec3, 16>& corners) {
  bool front = true, back = true;
  for (const Vec3& x : corners) {
    const Vec3 d = x - n.centre;
    double lo = 0.0, hi = 0.0;
    for (int k = 0; k < 3; ++k) {
      const double u = n.nlo[k] * d[k], v = n.nhi[k] * d[k];
      lo += std::min(u, v);
      hi += std::max(u, v);
    }
    front = front && lo - n.dhi >= -kPlaneTolerance;
    back = back && hi - n.dlo <= kPlaneTolerance;
    if (!front && !back) return false;
  }
  return true;
}

bool FarFieldClassifier::SphereTree::reaches(const Vec3& p, const Vec3& q, double r,
                                             const std::array<Vec3, 16>& corners,
                                             const BoxPairHull& hull, const Group& a,
                                             const Group& b) const {
  if (nodes.empty()) return false;
  // Whether the plane (n, o) has points of `points` strictly below and above
  const auto straddled = [](const Vec3& n, double o, std::span<const Vec3> points) {
    bool below = false, above = false;
    for (const Vec3& x : points) {
      const double h = n.dot(x) - o;
      below = below || h < -kPlaneTolerance;
      above = above || h > kPlaneTolerance;
      if (below && above) return true;
    }
    return false;
  };
  const double length = (p - q).norm() + 2.0 * r;  // bounds every segment's
  std::vector<int> stack{0};
  while (!stack.empty()) {
    const Node& n = nodes[static_cast<std::size_t>(stack.back())];
    stack.pop_back();
    if (distanceToSegment(n.centre, p, q) >= r + n.radius) continue;
    if (hull.separatesSphere(n.centre, n.radius, kPlaneTolerance)) continue;
    if (oneSide(n, corners)) continue;
    if (n.left < 0) {
      for (int k = n.begin; k < n.end; ++k) {
        const auto u = static_cast<std::size_t>(k);
        if (distanceToSegment(centre[u], p, q) >= r + radius[u]) continue;
        const std::array<Vec3, 3>& t = corner[u];
        if (hull.separatesTriangle(t[0], t[1], t[2], kPlaneTolerance)) continue;
        if (!straddled(normal[u], offset[u], corners)) continue;
        // The boxes' corners straddle the plane; do the vertices?
        const auto [alo, ahi] = groupHeights(normal[u], offset[u], a);
        const auto [blo, bhi] = groupHeights(normal[u], offset[u], b);
        if (std::min(alo, blo) >= -kPlaneTolerance || std::max(ahi, bhi) <= kPlaneTolerance) continue;
        // Both groups have patches strictly across: the segments that can
        // cross the plane run from A's patches strictly on side sa to B's
        // strictly on the other (a point on the closed same side as its
        // partner makes no crossing but at an end)
        bool cuts = false;
        for (const double sa : {1.0, -1.0}) {
          if (!(sa > 0.0 ? ahi > kPlaneTolerance : alo < -kPlaneTolerance) ||
              !(sa > 0.0 ? blo < -kPlaneTolerance : bhi > kPlaneTolerance)) {
            continue;
          }
          Vec3 aLo, aHi, bLo, bHi;  // the boxes of those patches (none: no crossing)
          if (!acrossBox(normal[u], offset[u], -sa, a.vertices, a.triangles, aLo, aHi) ||
              !acrossBox(normal[u], offset[u], sa, b.vertices, b.triangles, bLo, bHi)) {
            continue;
          }
          if (BoxPairHull(aLo, aHi, bLo, bHi).separatesTriangle(t[0], t[1], t[2], kPlaneTolerance)) continue;
          // One group wholly strictly on its side, the other a hair across?
          const double aDepth = sa > 0.0 ? ahi : -alo, aNear = sa > 0.0 ? alo : -ahi;
          const double bDepth = sa > 0.0 ? -blo : bhi, bNear = sa > 0.0 ? -bhi : blo;
          if (bNear > kPlaneTolerance &&
              crossingClear(aDepth, bNear, gapTriangleBox(t, normal[u], aLo, aHi), length)) {
            continue;
          }
          if (aNear > kPlaneTolerance &&
              crossingClear(bDepth, aNear, gapTriangleBox(t, normal[u], bLo, bHi), length)) {
            continue;
          }
          // The crossings of those segments with the plane all outside T
          // (plane_crossings.hpp), the strict group's box clipped to its
          // distance from the plane, the other's patches' box to its side
          std::array<Vec3, 20> x, y;
          // (No crossing found is rounding, not a proof: not cleared. The
          // margin grows as a shallow segment's crossing moves with rounding)
          if (bNear > kPlaneTolerance) {
            const int nx = clipBox(aLo, aHi, normal[u], offset[u], sa, 0.0, x);
            const int ny = clipBox(b.lo, b.hi, normal[u], offset[u], -sa, bNear, y);
            if (nx > 0 && ny > 0 &&
                crossingsMissTriangle(t, normal[u], offset[u], {x.data(), static_cast<std::size_t>(nx)},
                                      {y.data(), static_cast<std::size_t>(ny)},
                                      kCrossingMargin + kFloatSlack * length / bNear)) {
              continue;
            }
          }
          if (aNear > kPlaneTolerance) {
            const int nx = clipBox(bLo, bHi, normal[u], offset[u], -sa, 0.0, x);
            const int ny = clipBox(a.lo, a.hi, normal[u], offset[u], sa, aNear, y);
            if (nx > 0 && ny > 0 &&
                crossingsMissTriangle(t, normal[u], offset[u], {x.data(), static_cast<std::size_t>(nx)},
                                      {y.data(), static_cast<std::size_t>(ny)},
                                      kCrossingMargin + kFloatSlack * length / aNear)) {
              continue;
            }
          }
          cuts = true;
          break;
        }
        if (cuts) return true;
      }
      continue;
    }
    stack.push_back(n.left);
    stack.push_back(n.right);
  }
  return false;
}

// Whether group g has vertices strictly on both sides of planar shape s's
// plane (wholly behind it, g faces no patch of s: nothing to cut).
bool FarFieldClassifier::straddles(int g, int s) const {
  const Plane& p = planes_[static_cast<std::size_t>(s)];
  const Group& gr = groupData_[static_cast<std::size_t>(g)];
  if (std::abs(p.normal.dot(gr.centre) - p.offset) > gr.radius + kPlaneTolerance) return false;
  const KernelFrame& frame = scene_.frame();
  bool below = false, above = false;
  for (Index i : group(g)) {
    for (int c = 0; c < 3; ++c) {
      const Vec3 v = frame.fromWorld(Vec3(patches_.vertices(i, 3 * c), patches_.vertices(i, 3 * c + 1),
                                          patches_.vertices(i, 3 * c + 2)));
      const double h = p.normal.dot(v) - p.offset;
      below = below || h < -kPlaneTolerance;
      above = above || h > kPlaneTolerance;
      if (below && above) return true;
    }
  }
  return false;
}

// Whether group g lies strictly in front of the plane of every triangle
// of shape s in group `other` (by g's bounding sphere).
bool FarFieldClassifier::inFrontOfFaces(int g, int other, int s) const {
  const Group& gr = groupData_[static_cast<std::size_t>(g)];
  const KernelFrame& frame = scene_.frame();
  for (Index j : group(other)) {
    if (patches_.shape[static_cast<std::size_t>(j)] != s) continue;
    const Vec3 n = patches_.normal.row(j).transpose();
    const Vec3 v = frame.fromWorld(Vec3(patches_.vertices(j, 0), patches_.vertices(j, 1), patches_.vertices(j, 2)));
    if (n.dot(gr.centre - v) <= gr.radius + kPlaneTolerance) return false;
  }
  return true;
}

std::vector<int> FarFieldClassifier::cuttersOf(int a, int b) const {
  std::vector<int> out;
  for (int s : groupData_[static_cast<std::size_t>(a)].shapes) {
    for (int t : groupData_[static_cast<std::size_t>(b)].shapes) {
      const auto& c = audit_.cuttersOf(s, t);
      out.insert(out.end(), c.begin(), c.end());
    }
  }
  // The audit clears a pair's own shapes for segments between facing
  // points; a triangle that runs behind the other shape's plane (a floor
  // triangle under a block's side) has sample points that do not face it,
  // and there the shape itself may cut. A non-planar shape of its own is
  // the audit's cutter already.
  for (const auto& [g, other] : {std::pair{a, b}, std::pair{b, a}}) {
    for (int s : groupData_[static_cast<std::size_t>(other)].shapes) {
      if (planes_[static_cast<std::size_t>(s)].planar && straddles(g, s)) out.push_back(s);
      // The same for a shape convex from outside (the audit's fact 2): a
      // sample point behind one of its faces sees that face through the
      // shape (a ceiling triangle reaching over a hanging lamp, against
      // the lamp's side: V = 0.75 on scene D at N = 1,500, culled before)
      if (!audit_.convexOutward.empty() && audit_.convexOutward[static_cast<std::size_t>(s)] &&
          !inFrontOfFaces(g, other, s)) {
        out.push_back(s);
      }
    }
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

bool FarFieldClassifier::culled(int a, int b) const {
  const Group& ga = groupData_[static_cast<std::size_t>(a)];
  const Group& gb = groupData_[static_cast<std::size_t>(b)];
  const double r = std::max(ga.radius, gb.radius);
  std::array<Vec3, 16> corners;
  const std::array<Vec3, 8> ca = boxCorners(ga.lo, ga.hi), cb = boxCorners(gb.lo, gb.hi);
  std::copy(ca.begin(), ca.end(), corners.begin());
  std::copy(cb.begin(), cb.end(), corners.begin() + 8);
  const BoxPairHull hull(ga.lo, ga.hi, gb.lo, gb.hi);
  // A shape of one group only that reaches is given a second, finer look
  // (ownShapeClear), after every other shape has been cleared
  std::vector<std::pair<int, int>> own;  // (shape, its group)
  for (int o : cuttersOf(a, b)) {
    if (!shapeTrees_[static_cast<std::size_t>(o)].reaches(ga.centre, gb.centre, r, corners, hull, ga, gb)) {
      continue;
    }
    const bool inA = std::binary_search(ga.shapes.begin(), ga.shapes.end(), o);
    const bool inB = std::binary_search(gb.shapes.begin(), gb.shapes.end(), o);
    if (inA == inB) return false;
    own.emplace_back(o, inA ? a : b);
  }
  for (const auto& [o, g] : own) {
    if (!ownShapeClear(g, g == a ? b : a, o)) return false;
  }
  return true;
}

}  // namespace radfmm
