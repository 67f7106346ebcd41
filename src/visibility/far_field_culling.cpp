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

namespace radfmm {

namespace {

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
  for (int k = begin; k < end; ++k) {
    node.radius = std::max(node.radius, (centre[static_cast<std::size_t>(k)] - node.centre).norm() +
                                            radius[static_cast<std::size_t>(k)]);
    node.nlo = node.nlo.cwiseMin(normal[static_cast<std::size_t>(k)]);
    node.nhi = node.nhi.cwiseMax(normal[static_cast<std::size_t>(k)]);
  }
  const int id = static_cast<int>(nodes.size());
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
    for (int k : order) {
      c.push_back(centre[static_cast<std::size_t>(k)]);
      r.push_back(radius[static_cast<std::size_t>(k)]);
      nn.push_back(normal[static_cast<std::size_t>(k)]);
      o.push_back(offset[static_cast<std::size_t>(k)]);
    }
    std::copy(c.begin(), c.end(), centre.begin() + begin);
    std::copy(r.begin(), r.end(), radius.begin() + begin);
    std::copy(nn.begin(), nn.end(), normal.begin() + begin);
    std::copy(o.begin(), o.end(), offset.begin() + begin);
    const int left = make(begin, begin + mid);
    const int right = make(begin + mid, end);
    nodes[static_cast<std::size_t>(id)].left = left;
    nodes[static_cast<std::size_t>(id)].right = right;
  }
  return id;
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
    front = front && lo - n.radius >= -kPlaneTolerance;
    back = back && hi + n.radius <= kPlaneTolerance;
    if (!front && !back) return false;
  }
  return true;
}

bool FarFieldClassifier::SphereTree::reaches(const Vec3& p, const Vec3& q, double r,
                                             const std::array<Vec3, 16>& corners) const {
  if (nodes.empty()) return false;
  std::vector<int> stack{0};
  while (!stack.empty()) {
    const Node& n = nodes[static_cast<std::size_t>(stack.back())];
    stack.pop_back();
    if (distanceToSegment(n.centre, p, q) >= r + n.radius) continue;
    if (oneSide(n, corners)) continue;
    if (n.left < 0) {
      for (int k = n.begin; k < n.end; ++k) {
        const auto u = static_cast<std::size_t>(k);
        if (distanceToSegment(centre[u], p, q) >= r + radius[u]) continue;
        bool below = false, above = false;
        for (const Vec3& x : corners) {
          const double h = normal[u].dot(x) - offset[u];
          below = below || h < -kPlaneTolerance;
          above = above || h > kPlaneTolerance;
        }
        if (below && above) return true;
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
  for (int o : cuttersOf(a, b)) {
    if (shapeTrees_[static_cast<std::size_t>(o)].reaches(ga.centre, gb.centre, r, corners)) return false;
  }
  return true;
}

}  // namespace radfmm
