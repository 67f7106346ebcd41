#include "visibility/far_field_classifier.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>

namespace radfmm {

FarClassCounts& FarClassCounts::operator+=(const FarClassCounts& o) {
  interactions += o.interactions;
  culled += o.culled;
  visible += o.visible;
  hidden += o.hidden;
  provedHidden += o.provedHidden;
  partial += o.partial;
  rays += o.rays;
  return *this;
}

namespace {

// The audit's slack for vertices on a plane (occlusion_audit.cpp), in
// kernel-frame units.
constexpr double kPlaneTolerance = 1e-9;

// Distance from x to the segment [p, q].
double distanceToSegment(const Vec3& x, const Vec3& p, const Vec3& q) {
  const Vec3 d = q - p;
  const double len2 = d.squaredNorm();
  const double t = len2 > 0.0 ? std::clamp((x - p).dot(d) / len2, 0.0, 1.0) : 0.0;
  return (p + t * d - x).norm();
}

}  // namespace

// A binary tree of bounding spheres over one shape's triangles.
struct FarFieldClassifier::SphereTree {
  struct Node {
    Vec3 centre = Vec3::Zero();
    double radius = 0.0;
    Vec3 nlo = Vec3::Zero(), nhi = Vec3::Zero();  // the box of its triangles' normals
    int begin = 0, end = 0, left = -1, right = -1;
  };
  std::vector<Vec3> centre;
  std::vector<double> radius;
  std::vector<Vec3> normal;     // each triangle's plane: normal . x = offset
  std::vector<double> offset;
  std::vector<Node> nodes;

  void build() {
    if (!centre.empty()) make(0, static_cast<int>(centre.size()));
  }

  int make(int begin, int end) {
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

  // Whether some triangle's sphere meets the capsule of radius r around
  // [p, q] while its plane has some of `corners` (the two groups' boxes)
  // strictly on either side: a triangle whose plane has both boxes on one
  // closed side meets a segment between them only where the segment
  // touches the plane, at an end (its own patch or one coplanar with it,
  // within the untraced ends' margin) or along it (both patches in the
  // plane: no exchange), so it cuts none (a room's nearly planar wall
  // against the pairs in front of it).
  // Whether every triangle of node n has all corners on one closed side
  // of its plane, by bounds: h = n_k . (x - a_k) for a vertex a_k of
  // triangle k is n_k . (x - c) within the node's radius of it, and
  // n_k . (x - c) lies in the range of the node's normal box.
  static bool oneSide(const Node& n, const std::array<Vec3, 16>& corners) {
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

  bool reaches(const Vec3& p, const Vec3& q, double r, const std::array<Vec3, 16>& corners) const {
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
};

struct FarFieldClassifier::Group {
  Vec3 lo = Vec3::Zero(), hi = Vec3::Zero();  // the vertices' bounding box, kernel frame
  Vec3 centre = Vec3::Zero();  // of the vertices' bounding box, kernel frame
  double radius = 0.0;         // to the farthest vertex
  std::vector<int> shapes;     // ascending, distinct
  std::vector<Index> samples;  // patch ids
};

FarFieldClassifier::FarFieldClassifier(const Patches& patches, const OcclusionScene& scene,
                                       const OcclusionAudit& audit, std::vector<Index> ids,
                                       std::vector<Index> begin, const PairVisibility* visibility,
                                       std::function<bool(Index, Index)> mayExchange,
                                       std::function<bool(Index, Index)> nearTerms, double nearReach)
    : patches_(patches),
      visibility_(visibility),
      mayExchange_(std::move(mayExchange)),
      nearTerms_(std::move(nearTerms)),
      nearReach_(nearReach),
      scene_(scene),
      audit_(audit),
      ids_(std::move(ids)),
      begin_(std::move(begin)) {
  const KernelFrame& frame = scene_.frame();
  const auto vertex = [&](Index i, int c) {
    return frame.fromWorld(Vec3(patches.vertices(i, 3 * c), patches.vertices(i, 3 * c + 1),
                                patches.vertices(i, 3 * c + 2)));
  };
  // One sphere per triangle, into its shape's tree
  shapeTrees_.resize(static_cast<std::size_t>(audit_.shapes));
  for (Index i = 0; i < patches.size(); ++i) {
    if (patches.shape[static_cast<std::size_t>(i)] >= audit_.shapes) {
      throw std::invalid_argument("FarFieldClassifier: a patch's shape is not in the audit");
    }
    const Vec3 a = vertex(i, 0), b = vertex(i, 1), c = vertex(i, 2);
    const Vec3 m = (a + b + c) / 3.0;
    SphereTree& t = shapeTrees_[static_cast<std::size_t>(patches.shape[static_cast<std::size_t>(i)])];
    t.centre.push_back(m);
    t.radius.push_back(std::max({(a - m).norm(), (b - m).norm(), (c - m).norm()}));
    const Vec3 n = patches.normal.row(i).transpose();
    t.normal.push_back(n);
    t.offset.push_back(n.dot(a));
  }
#pragma omp parallel for schedule(dynamic, 1)
  for (int s = 0; s < audit_.shapes; ++s) shapeTrees_[static_cast<std::size_t>(s)].build();
  // Each planar shape's plane (the audit's test: every vertex on the first
  // triangle's plane, every triangle facing its way)
  planes_.assign(static_cast<std::size_t>(audit_.shapes), Plane{});
  std::vector<int> first(static_cast<std::size_t>(audit_.shapes), -1);
  for (Index i = 0; i < patches.size(); ++i) {
    const auto s = static_cast<std::size_t>(patches.shape[static_cast<std::size_t>(i)]);
    Plane& p = planes_[s];
    const Vec3 n = patches.normal.row(i).transpose();
    if (first[s] < 0) {
      first[s] = static_cast<int>(i);
      p.planar = true;
      p.normal = n;
      p.offset = n.dot(vertex(i, 0));
    }
    for (int c = 0; c < 3; ++c) {
      p.planar = p.planar && std::abs(p.normal.dot(vertex(i, c)) - p.offset) <= kPlaneTolerance;
    }
    p.planar = p.planar && n.dot(p.normal) > 0.0;
  }
  convexPolygons();

  // Each group's sphere, shapes and sample patches
  const int count = groups();
  groupData_.resize(static_cast<std::size_t>(std::max(count, 0)));
  static const std::array<Vec3, 8> diagonals = {
      Vec3(1, 1, 1),  Vec3(1, 1, -1),  Vec3(1, -1, 1),  Vec3(1, -1, -1),
      Vec3(-1, 1, 1), Vec3(-1, 1, -1), Vec3(-1, -1, 1), Vec3(-1, -1, -1)};
#pragma omp parallel for schedule(dynamic, 16)
  for (int g = 0; g < count; ++g) {
    Group& out = groupData_[static_cast<std::size_t>(g)];
    const std::span<const Index> members = group(g);
    if (members.empty()) continue;
    Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
    Vec3 mean = Vec3::Zero();
    for (Index i : members) {
      for (int c = 0; c < 3; ++c) {
        lo = lo.cwiseMin(vertex(i, c));
        hi = hi.cwiseMax(vertex(i, c));
      }
      mean += frame.fromWorld(patches.centre.row(i).transpose());
      out.shapes.push_back(patches.shape[static_cast<std::size_t>(i)]);
    }
    mean /= static_cast<double>(members.size());
    out.lo = lo;
    out.hi = hi;
    out.centre = 0.5 * (lo + hi);
    for (Index i : members) {
      for (int c = 0; c < 3; ++c) out.radius = std::max(out.radius, (vertex(i, c) - out.centre).norm());
    }
    std::sort(out.shapes.begin(), out.shapes.end());
    out.shapes.erase(std::unique(out.shapes.begin(), out.shapes.end()), out.shapes.end());
    // Samples: the extreme centroids along the diagonals, and the one nearest the mean
    std::array<Index, 9> pick;
    std::array<double, 9> best;
    best.fill(-std::numeric_limits<double>::infinity());
    for (Index i : members) {
      const Vec3 c = frame.fromWorld(patches.centre.row(i).transpose());
      for (std::size_t d = 0; d < diagonals.size(); ++d) {
        if (const double s = diagonals[d].dot(c); s > best[d]) {
          best[d] = s;
          pick[d] = i;
        }
      }
      if (const double s = -(c - mean).squaredNorm(); s > best[8]) {
        best[8] = s;
        pick[8] = i;
      }
    }
    out.samples.assign(pick.begin(), pick.end());
    std::sort(out.samples.begin(), out.samples.end());
    out.samples.erase(std::unique(out.samples.begin(), out.samples.end()), out.samples.end());
  }
}

FarFieldClassifier::~FarFieldClassifier() = default;

std::span<const Index> FarFieldClassifier::group(int g) const {
  const auto first = static_cast<std::size_t>(begin_[static_cast<std::size_t>(g)]);
  const auto last = static_cast<std::size_t>(begin_[static_cast<std::size_t>(g) + 1]);
  return {ids_.data() + first, last - first};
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

// Each planar shape's convex hull in its plane; convex when its
// triangles' areas add up to the hull's (a shape with a hole or a notch,
// a wall with a doorway, falls short)
void FarFieldClassifier::convexPolygons() {
  const KernelFrame& frame = scene_.frame();
  std::vector<std::vector<std::array<double, 2>>> points(planes_.size());
  std::vector<double> area(planes_.size(), 0.0);
  for (Plane& p : planes_) {
    if (!p.planar) continue;
    const Vec3 axis = std::abs(p.normal[0]) < 0.9 ? Vec3::UnitX() : Vec3::UnitY();
    p.u = p.normal.cross(axis).normalized();
    p.v = p.normal.cross(p.u);
  }
  for (Index i = 0; i < patches_.size(); ++i) {
    const auto s = static_cast<std::size_t>(patches_.shape[static_cast<std::size_t>(i)]);
    const Plane& p = planes_[s];
    if (!p.planar) continue;
    Vec3 c[3];
    for (int k = 0; k < 3; ++k) {
      c[k] = frame.fromWorld(Vec3(patches_.vertices(i, 3 * k), patches_.vertices(i, 3 * k + 1),
                                  patches_.vertices(i, 3 * k + 2)));
      points[s].push_back({p.u.dot(c[k]), p.v.dot(c[k])});
    }
    area[s] += 0.5 * (c[1] - c[0]).cross(c[2] - c[0]).norm();
  }
  for (std::size_t s = 0; s < planes_.size(); ++s) {
    Plane& p = planes_[s];
    auto& pts = points[s];
    if (!p.planar || pts.size() < 3) continue;
    // Andrew's monotone chain, counter-clockwise, collinear points dropped
    std::sort(pts.begin(), pts.end());
    pts.erase(std::unique(pts.begin(), pts.end()), pts.end());
    const auto cross = [](const std::array<double, 2>& o, const std::array<double, 2>& a,
                          const std::array<double, 2>& b) {
      return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0]);
    };
    std::vector<std::array<double, 2>> hull(2 * pts.size());
    std::size_t k = 0;
    for (std::size_t i = 0; i < pts.size(); ++i) {
      while (k >= 2 && cross(hull[k - 2], hull[k - 1], pts[i]) <= 0) --k;
      hull[k++] = pts[i];
    }
    for (std::size_t i = pts.size() - 1, t = k + 1; i > 0; --i) {
      while (k >= t && cross(hull[k - 2], hull[k - 1], pts[i - 1]) <= 0) --k;
      hull[k++] = pts[i - 1];
    }
    hull.resize(k - 1);
    double hullArea = 0.0;
    for (std::size_t i = 0; i < hull.size(); ++i) {
      const auto& a = hull[i];
      const auto& b = hull[(i + 1) % hull.size()];
      hullArea += 0.5 * (a[0] * b[1] - a[1] * b[0]);
      p.size = std::max(p.size, std::hypot(b[0] - hull[0][0], b[1] - hull[0][1]));
    }
    // Areas agree to rounding: 1e-9 relative is far above double's
    // rounding of sums of this size and far below any hole or notch
    if (hull.size() >= 3 && std::abs(hullArea - area[s]) <= 1e-9 * hullArea) {
      p.convex = true;
      p.hull = std::move(hull);
    }
  }
}

namespace {

// The eight corners of a box.
std::array<Vec3, 8> boxCorners(const Vec3& lo, const Vec3& hi) {
  std::array<Vec3, 8> c;
  for (int k = 0; k < 8; ++k) {
    c[static_cast<std::size_t>(k)] = Vec3(k & 1 ? hi[0] : lo[0], k & 2 ? hi[1] : lo[1], k & 4 ? hi[2] : lo[2]);
  }
  return c;
}

// The part of convex polygon `poly` (in order) where n . x - offset <= 0
// (Sutherland-Hodgman against one plane).
std::vector<Vec3> clipBehind(const std::vector<Vec3>& poly, const Vec3& n, double offset) {
  std::vector<Vec3> out;
  for (std::size_t k = 0; k < poly.size(); ++k) {
    const Vec3& p = poly[k];
    const Vec3& q = poly[(k + 1) % poly.size()];
    const double hp = n.dot(p) - offset, hq = n.dot(q) - offset;
    if (hp <= 0.0) out.push_back(p);
    if ((hp < 0.0 && hq > 0.0) || (hp > 0.0 && hq < 0.0)) out.push_back(p + hp / (hp - hq) * (q - p));
  }
  return out;
}

}  // namespace

bool FarFieldClassifier::provedHidden(int a, int b) const {
  const Group& ga = groupData_[static_cast<std::size_t>(a)];
  const Group& gb = groupData_[static_cast<std::size_t>(b)];
  if (ga.shapes.empty() || gb.shapes.empty()) return false;
  // Near-field terms are added whatever the lists hold: not for such pairs
  if (nearTerms_ && (ga.centre - gb.centre).norm() - ga.radius - gb.radius <= nearReach_) return false;
  // A shape pair the audit clears keeps V = 1 in the per-pair rule
  for (int s : ga.shapes) {
    for (int t : gb.shapes) {
      if (!audit_.needs(s, t)) return false;
    }
  }
  const std::vector<int> cutters = cuttersOf(a, b);
  return hiddenByOneShape(a, b, cutters) || enclosed(a, b, cutters) || enclosed(b, a, cutters);
}

// Group g enclosed by a convex solid that every segment to `other` leaves
// through a face covered by a shape: g lies on one planar shape P (a
// floor) and strictly behind the planes of some convex planar cutters
// (a block's top and sides); the solid K is the part of their half-spaces
// in front of P; each of its faces but P's is covered by its shape's
// polygon (clipped from the plane, bounded, inside the shape's hull); the
// other group lies in front of P and in front of one of the planes,
// outside K (both by margins that keep the crossing off the untraced
// ends). A segment from g then leaves K, not through P
// (it moves away from P's plane at once), so through a covered face: it
// is cut. The floor under C's blocks against the room.
bool FarFieldClassifier::enclosed(int g, int other, const std::vector<int>& cutters) const {
  const Group& gg = groupData_[static_cast<std::size_t>(g)];
  const Group& go = groupData_[static_cast<std::size_t>(other)];
  if (gg.shapes.size() != 1) return false;
  const Plane& base = planes_[static_cast<std::size_t>(gg.shapes.front())];
  if (!base.planar) return false;
  const std::array<Vec3, 8> cg = boxCorners(gg.lo, gg.hi), co = boxCorners(go.lo, go.hi);
  // The other group on the closed front side of the base plane, g on it
  // (one of its points on the plane is coplanar with g: no exchange)
  for (const Vec3& x : co) {
    if (base.normal.dot(x) - base.offset < -kPlaneTolerance) return false;
  }
  // The faces: convex cutters with g strictly behind, by a margin that
  // keeps every crossing off the untraced ends (kSegmentEnds)
  double longest = 0.0;
  for (const Vec3& x : cg) {
    for (const Vec3& y : co) longest = std::max(longest, (y - x).norm());
  }
  const double inside = 10.0 * static_cast<double>(kSegmentEnds) * longest;
  std::vector<int> faces;
  for (int s : cutters) {
    const Plane& p = planes_[static_cast<std::size_t>(s)];
    if (!p.convex) continue;
    bool behind = true;
    for (const Vec3& x : cg) behind = behind && p.normal.dot(x) - p.offset < -inside;
    if (behind) faces.push_back(s);
  }
  if (faces.empty()) return false;
  // The other group outside: in front of one face's plane by the margin,
  // so that the crossing is off the segment's far end too
  bool outside = false;
  for (int s : faces) {
    const Plane& p = planes_[static_cast<std::size_t>(s)];
    bool front = true;
    for (const Vec3& x : co) front = front && p.normal.dot(x) - p.offset > inside;
    outside = outside || front;
  }
  if (!outside) return false;
  // Each face of K on a face's plane: a large square there, clipped by the
  // other faces' half-spaces and the base's front; bounded, and covered
  const double big = 4.0 * (longest + gg.radius + go.radius);
  for (int s : faces) {
    const Plane& p = planes_[static_cast<std::size_t>(s)];
    const Vec3 c = gg.centre - (p.normal.dot(gg.centre) - p.offset) * p.normal;
    std::vector<Vec3> poly = {c + big * (p.u + p.v), c + big * (p.v - p.u), c - big * (p.u + p.v),
                              c + big * (p.u - p.v)};
    poly = clipBehind(poly, -base.normal, -base.offset);
    for (int t : faces) {
      if (t == s || poly.empty()) continue;
      const Plane& q = planes_[static_cast<std::size_t>(t)];
      poly = clipBehind(poly, q.normal, q.offset);
    }
    // No face there: K lies behind the plane (within reach of any segment
    // from g, which stays within `longest` of g, well inside the square)
    if (poly.size() < 3) continue;
    // Covered: every vertex inside the shape's hull (a relative 1e-6 of
    // slack for the corners the faces share), which also bounds it
    const double slack = 1e-6 * p.size;
    for (const Vec3& x : poly) {
      const double xu = p.u.dot(x), xv = p.v.dot(x);
      for (std::size_t e = 0; e < p.hull.size(); ++e) {
        const auto& h0 = p.hull[e];
        const auto& h1 = p.hull[(e + 1) % p.hull.size()];
        const double ex = h1[0] - h0[0], ey = h1[1] - h0[1];
        if ((ex * (xv - h0[1]) - ey * (xu - h0[0])) / std::hypot(ex, ey) < -slack) return false;
      }
    }
  }
  return true;
}

bool FarFieldClassifier::hiddenByOneShape(int a, int b, const std::vector<int>& cutters) const {
  const Group& ga = groupData_[static_cast<std::size_t>(a)];
  const Group& gb = groupData_[static_cast<std::size_t>(b)];
  const std::array<Vec3, 8> ca = boxCorners(ga.lo, ga.hi), cb = boxCorners(gb.lo, gb.hi);
  // The crossing's parameter on a segment, kept off the untraced ends
  // (kSegmentEnds) by ten times their length
  const double tEnds = 10.0 * static_cast<double>(kSegmentEnds);
  for (int s : cutters) {
    const Plane& p = planes_[static_cast<std::size_t>(s)];
    if (!p.convex) continue;
    std::array<double, 8> ha, hb;
    double aLo = INFINITY, aHi = -INFINITY, bLo = INFINITY, bHi = -INFINITY;
    for (std::size_t k = 0; k < 8; ++k) {
      ha[k] = p.normal.dot(ca[k]) - p.offset;
      hb[k] = p.normal.dot(cb[k]) - p.offset;
      aLo = std::min(aLo, ha[k]);
      aHi = std::max(aHi, ha[k]);
      bLo = std::min(bLo, hb[k]);
      bHi = std::max(bHi, hb[k]);
    }
    // Strictly on opposite sides, a as the positive one
    double sign = 1.0;
    if (aLo > kPlaneTolerance && bHi < -kPlaneTolerance) {
      sign = 1.0;
    } else if (bLo > kPlaneTolerance && aHi < -kPlaneTolerance) {
      sign = -1.0;
    } else {
      continue;
    }
    const double nearA = sign > 0 ? aLo : -aHi, farA = sign > 0 ? aHi : -aLo;
    const double nearB = sign > 0 ? -bHi : bLo, farB = sign > 0 ? -bLo : bHi;
    // t = h_a / (h_a + |h_b|) over the boxes lies in [tLo, tHi]
    const double tLo = nearA / (nearA + farB), tHi = farA / (farA + nearB);
    if (tLo < tEnds || tHi > 1.0 - tEnds) continue;
    // Every corner segment's crossing inside the polygon by the margin:
    // 1e-5 of its size is far above float rounding in the kernel frame
    const double margin = 1e-5 * p.size;
    bool inside = true;
    for (std::size_t i = 0; i < 8 && inside; ++i) {
      for (std::size_t j = 0; j < 8 && inside; ++j) {
        const double t = ha[i] / (ha[i] - hb[j]);
        const Vec3 x = ca[i] + t * (cb[j] - ca[i]);
        const double xu = p.u.dot(x), xv = p.v.dot(x);
        for (std::size_t e = 0; e < p.hull.size() && inside; ++e) {
          const auto& h0 = p.hull[e];
          const auto& h1 = p.hull[(e + 1) % p.hull.size()];
          const double ex = h1[0] - h0[0], ey = h1[1] - h0[1];
          // Counter-clockwise: the inside is to the left, by the distance
          const double d = (ex * (xv - h0[1]) - ey * (xu - h0[0])) / std::hypot(ex, ey);
          inside = d >= margin;
        }
      }
    }
    if (inside) return true;
  }
  return false;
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

FarClass FarFieldClassifier::classify(int a, int b, FarClassCounts& counts,
                                      long long exactPairsCap) const {
  ++counts.interactions;
  if (culled(a, b)) {
    ++counts.culled;
    return FarClass::Visible;
  }
  if (visibility_ && provedHidden(a, b)) {
    ++counts.hidden;
    ++counts.provedHidden;
    return FarClass::Hidden;
  }
  // One centroid segment per sample pair that faces (the point rule's
  // test: each centre in front of the other's plane)
  std::vector<SegmentQuery> queries;
  const auto facing = [&](Index i, Index j) {
    double hi = 0.0, hj = 0.0;
    for (int d = 0; d < 3; ++d) {
      const double e = patches_.centre(j, d) - patches_.centre(i, d);
      hi += patches_.normal(i, d) * e;
      hj -= patches_.normal(j, d) * e;
    }
    return hi > 0.0 && hj > 0.0;
  };
  for (Index i : groupData_[static_cast<std::size_t>(a)].samples) {
    for (Index j : groupData_[static_cast<std::size_t>(b)].samples) {
      if (i == j || !facing(i, j)) continue;
      queries.push_back(scene_.query(i, patches_.centre.row(i).transpose(), j,
                                     patches_.centre.row(j).transpose()));
    }
  }
  if (queries.empty()) {  // no sample pair faces: nothing proved either way
    ++counts.partial;
    return FarClass::Partial;
  }
  std::vector<std::uint8_t> hit(queries.size());
  scene_.occluded(queries, hit);
  counts.rays += static_cast<long long>(queries.size());
  const auto cut = std::count(hit.begin(), hit.end(), std::uint8_t{1});
  if (cut < static_cast<long>(hit.size())) {
    ++counts.partial;
    return FarClass::Partial;
  }
  // Every sample segment cut. Hidden only when exact: the per-pair rule's
  // own k segments cut for every pair that may exchange light, so that
  // dropping the pair changes nothing the per-pair rule would give. (A
  // sampled test was not enough: the centroids and corner quarters of each
  // patch against the other box's samples called pairs hidden that the
  // rule sees a little of, 7.0e-3 of error on scene C at N = 2,034 against
  // direct with k = 16.) The rays are the ones a partial pair costs anyway.
  const auto pairs = static_cast<long long>(group(a).size()) * static_cast<long long>(group(b).size());
  if (!visibility_ || (exactPairsCap >= 0 && pairs > exactPairsCap)) {
    ++counts.partial;
    return FarClass::Partial;
  }
  // Traced in chunks: the first free segment ends the check (partial)
  constexpr std::size_t kChunk = 4096;
  const auto allCut = [&] {
    hit.assign(queries.size(), 0);
    scene_.occluded(queries, hit);
    counts.rays += static_cast<long long>(queries.size());
    queries.clear();
    return std::count(hit.begin(), hit.end(), std::uint8_t{1}) == static_cast<long>(hit.size());
  };
  queries.clear();
  for (Index i : group(a)) {
    for (Index j : group(b)) {
      if (i == j || (mayExchange_ && !mayExchange_(i, j) && !mayExchange_(j, i))) continue;
      // A shape pair the audit clears keeps V = 1 in the per-pair rule: it
      // exchanges light whatever the rays say, so the pair is not hidden
      // ... and one with near-field terms keeps them whatever the lists say
      if (!audit_.needs(patches_.shape[static_cast<std::size_t>(i)],
                        patches_.shape[static_cast<std::size_t>(j)]) ||
          (nearTerms_ && (nearTerms_(i, j) || nearTerms_(j, i)))) {
        ++counts.partial;
        return FarClass::Partial;
      }
      visibility_->appendQueries(std::min(i, j), std::max(i, j), queries);
      if (queries.size() >= kChunk && !allCut()) {
        ++counts.partial;
        return FarClass::Partial;
      }
    }
  }
  if (allCut()) {
    ++counts.hidden;
    return FarClass::Hidden;
  }
  ++counts.partial;
  return FarClass::Partial;
}

}  // namespace radfmm
