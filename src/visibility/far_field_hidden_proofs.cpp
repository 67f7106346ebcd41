// The far classifier's hidden proofs with no ray (far_field_classifier.hpp,
// provedHidden): one convex planar shape that every segment between two
// groups crosses inside, or a convex solid of such shapes around one group;
// and the convex hulls of the planar shapes they use.

#include <algorithm>
#include <array>
#include <cmath>

#include "visibility/far_field_detail.hpp"

namespace radfmm {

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

}  // namespace radfmm
