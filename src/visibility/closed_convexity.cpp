#include "visibility/closed_convexity.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <numbers>
#include <numeric>

namespace radfmm {

namespace {

// (e) A triangle whose angle at v0 has a sine below this is a sliver: the
// direction of (v1 - v0) x (v2 - v0) then carries a rounding error of up to
// about 4 eps / sine, 4.4e-12 here, so that it and the stored normal (the
// same product in world units) agree within kNormalAgreement.
constexpr double kSliverSine = 1e-4;
constexpr double kNormalAgreement = 1e-11;
// (b) cos(a, n) at least this for every triangle of a star: the star's
// triangles then make an angle of at least asin(1e-3) with a, so that their
// projections' angles at the vertex are computed to ~1e-12 (the normals'
// error is 1e-11, far below the margin).
constexpr double kStarCosine = 1e-3;
// A star's cycle is found in O(k^2) (k ~ 6 on a generator's mesh); a vertex
// with more triangles (a cone's apex fan) is left to the scan
constexpr int kMaxStar = 256;
// Shewchuk, "Adaptive precision floating-point arithmetic and fast robust
// geometric predicates" (1997), orient3d's first error bound:
// |computed - exact| <= this times the permanent, for double inputs
// without underflow (a bound above kNoUnderflow makes any underflowed
// product, at most 2^-1074 each, irrelevant).
constexpr double kEps = 0.5 * std::numeric_limits<double>::epsilon();
constexpr double kOrient3dBound = (7.0 + 56.0 * kEps) * kEps;
constexpr double kNoUnderflow = 1e-280;

// Signs of behindSign
constexpr int kInFront = -1, kOnPlane = 0, kBehind = 1, kUncertain = 2;

// Where d lies against the plane of the counter-clockwise triangle a, b, c:
// the exact sign of (a - d) . ((b - d) x (c - d)) (positive: behind, the
// side opposite its front normal), or kUncertain where rounding could
// change it. kOnPlane only when the four points share one coordinate
// exactly (a box's face in the kernel frame: the differences are exact
// zeros, Sterbenz), so that an exactly flat crease is known flat.
int behindSign(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) {
  const Vec3 ad = a - d, bd = b - d, cd = c - d;
  for (int axis = 0; axis < 3; ++axis) {
    if (ad[axis] == 0.0 && bd[axis] == 0.0 && cd[axis] == 0.0) return kOnPlane;
  }
  const double bxcy = bd.x() * cd.y(), cxby = cd.x() * bd.y();
  const double cxay = cd.x() * ad.y(), axcy = ad.x() * cd.y();
  const double axby = ad.x() * bd.y(), bxay = bd.x() * ad.y();
  const double det = ad.z() * (bxcy - cxby) + bd.z() * (cxay - axcy) + cd.z() * (axby - bxay);
  const double permanent = (std::abs(bxcy) + std::abs(cxby)) * std::abs(ad.z()) +
                           (std::abs(cxay) + std::abs(axcy)) * std::abs(bd.z()) +
                           (std::abs(axby) + std::abs(bxay)) * std::abs(cd.z());
  const double bound = kOrient3dBound * permanent;
  if (!(bound > kNoUnderflow)) return kUncertain;
  if (det > bound) return kBehind;
  if (-det > bound) return kInFront;
  return kUncertain;
}

int root(std::vector<int>& parent, int v) {
  while (parent[static_cast<std::size_t>(v)] != v) {
    parent[static_cast<std::size_t>(v)] = parent[static_cast<std::size_t>(parent[static_cast<std::size_t>(v)])];
    v = parent[static_cast<std::size_t>(v)];
  }
  return v;
}

// A triangle at a vertex v: (v, next, prev) in the triangle's order
struct Corner {
  int next = 0, prev = 0, face = 0;
};

}  // namespace

WeldedTriangles weldTriangles(const std::vector<Vec3>& vertices) {
  // One sort of (point, corner) records, not of indices into the points:
  // the comparisons then read memory in order
  struct Record {
    Vec3 point;
    int corner;
  };
  std::vector<Record> records(vertices.size());
  for (std::size_t c = 0; c < vertices.size(); ++c) records[c] = {vertices[c], static_cast<int>(c)};
  std::sort(records.begin(), records.end(), [](const Record& r, const Record& s) {
    const Vec3& a = r.point;
    const Vec3& b = s.point;
    return a.x() != b.x() ? a.x() < b.x() : a.y() != b.y() ? a.y() < b.y() : a.z() < b.z();
  });
  WeldedTriangles w;
  w.corner.resize(vertices.size());
  for (const Record& r : records) {
    if (w.points.empty() || r.point != w.points.back()) w.points.push_back(r.point);
    w.corner[static_cast<std::size_t>(r.corner)] = static_cast<int>(w.points.size()) - 1;
  }
  return w;
}

ClosedConvexity closedConvexity(const std::vector<Vec3>& vertices, const WeldedTriangles& welded,
                                const std::vector<Vec3>& normals, double tolerance) {
  const std::size_t triangles = normals.size();
  if (triangles < 4 || vertices.size() != 3 * triangles || welded.corner.size() != vertices.size()) {
    return ClosedConvexity::Unproved;
  }

  // (e) The stored normals are the vertices' own: every stored plane then
  // lies within 2 kNormalAgreement * diameter <= tolerance / 4 of the exact one
  Vec3 lo = vertices[0], hi = lo;
  for (const Vec3& v : vertices) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  const double diameter = (hi - lo).norm();
  if (!std::isfinite(diameter) || 8.0 * kNormalAgreement * diameter > tolerance) {
    return ClosedConvexity::Unproved;
  }
  std::vector<Vec3> unit(triangles);
  for (std::size_t f = 0; f < triangles; ++f) {
    const Vec3 e1 = vertices[3 * f + 1] - vertices[3 * f], e2 = vertices[3 * f + 2] - vertices[3 * f];
    const Vec3 c = e1.cross(e2);
    const double norm = c.norm();
    if (!(norm >= kSliverSine * e1.norm() * e2.norm()) || !(norm > 0.0)) return ClosedConvexity::Unproved;
    unit[f] = c / norm;
    if (!((unit[f] - normals[f]).norm() <= kNormalAgreement)) return ClosedConvexity::Unproved;
  }

  // (d) Each welded point's triangles as corners (v, next, prev)
  const std::vector<Vec3>& points = welded.points;
  const std::vector<int>& id = welded.corner;
  const int n = static_cast<int>(points.size());
  std::vector<int> start(static_cast<std::size_t>(n) + 1, 0);
  for (int v : id) ++start[static_cast<std::size_t>(v) + 1];
  std::partial_sum(start.begin(), start.end(), start.begin());
  std::vector<Corner> corners(vertices.size());
  std::vector<int> fill(start.begin(), start.end() - 1);
  std::vector<int> parent(static_cast<std::size_t>(n));
  std::iota(parent.begin(), parent.end(), 0);
  for (std::size_t f = 0; f < triangles; ++f) {
    const int a = id[3 * f], b = id[3 * f + 1], c = id[3 * f + 2];
    if (a == b || b == c || c == a) return ClosedConvexity::Unproved;
    const int face = static_cast<int>(f);
    corners[static_cast<std::size_t>(fill[static_cast<std::size_t>(a)]++)] = {b, c, face};
    corners[static_cast<std::size_t>(fill[static_cast<std::size_t>(b)]++)] = {c, a, face};
    corners[static_cast<std::size_t>(fill[static_cast<std::size_t>(c)]++)] = {a, b, face};
    parent[static_cast<std::size_t>(root(parent, b))] = root(parent, a);
    parent[static_cast<std::size_t>(root(parent, c))] = root(parent, a);
  }
  // Connected: two closed convex pieces are each convex, their union not
  const int first = root(parent, 0);
  for (int v = 1; v < n; ++v) {
    if (root(parent, v) != first) return ClosedConvexity::Unproved;
  }

  bool behind = false, inFront = false;  // some crease convex seen from outside, from inside
  std::vector<int> ring, faces;
  for (int v = 0; v < n; ++v) {
    const int begin = start[static_cast<std::size_t>(v)];
    const int k = start[static_cast<std::size_t>(v) + 1] - begin;
    const Corner* star = corners.data() + begin;
    if (k < 3 || k > kMaxStar) return ClosedConvexity::Unproved;
    // The star as one cycle: the triangle after (v, p, q) is (v, q, r). With
    // every next and every prev once at v, each edge at v has exactly two
    // triangles, oppositely oriented (closed, oriented, manifold at v)
    for (int i = 0; i < k; ++i) {
      for (int j = i + 1; j < k; ++j) {
        if (star[i].next == star[j].next || star[i].prev == star[j].prev) return ClosedConvexity::Unproved;
      }
    }
    ring.clear();
    faces.clear();
    int e = 0;
    for (int step = 0; step < k; ++step) {
      if (step > 0 && e == 0) return ClosedConvexity::Unproved;  // two cones meet at v
      ring.push_back(star[e].next);
      faces.push_back(star[e].face);
      int after = -1;
      for (int j = 0; j < k; ++j) {
        if (star[j].next == star[e].prev) after = j;
      }
      if (after < 0) return ClosedConvexity::Unproved;
      e = after;
    }
    if (e != 0) return ClosedConvexity::Unproved;
    const Vec3& x = points[static_cast<std::size_t>(v)];
    const auto at = [&](int i) -> const Vec3& {
      return points[static_cast<std::size_t>(ring[static_cast<std::size_t>((i + k) % k)])];
    };

    // (a) Each edge once, at its lower end: the crease between (v, p_i-1, p_i) and (v, p_i, p_i+1)
    for (int i = 0; i < k; ++i) {
      if (ring[static_cast<std::size_t>(i)] < v) continue;
      const int sign = behindSign(x, at(i), at(i + 1), at(i - 1));
      if (sign == kUncertain) return ClosedConvexity::Unproved;
      behind = behind || sign == kBehind;
      inFront = inFront || sign == kInFront;
    }
    if (behind && inFront) return ClosedConvexity::Unproved;

    // (b) One direction in front of every triangle of the star
    Vec3 a = Vec3::Zero();
    for (int f : faces) a += unit[static_cast<std::size_t>(f)];
    const double aNorm = a.norm();
    if (!(aNorm > 0.0)) return ClosedConvexity::Unproved;  // normals that cancel: no such direction
    for (int f : faces) {
      if (!(a.dot(unit[static_cast<std::size_t>(f)]) >= kStarCosine * aNorm)) return ClosedConvexity::Unproved;
    }

    // (c) The star covers the plane normal to a once: its angles sum to 2 pi
    // (each in (0, pi) exactly, by (b); a double cover would give 4 pi)
    const Vec3 axis = a / aNorm;
    const auto projected = [&](const Vec3& p) {
      const Vec3 r = p - x;
      return Vec3(r - r.dot(axis) * axis);
    };
    double turned = 0.0;
    for (int i = 0; i < k; ++i) {
      const Vec3 r0 = projected(at(i)), r1 = projected(at(i + 1));
      const double angle = std::atan2(axis.dot(r0.cross(r1)), r0.dot(r1));
      if (!(angle > 0.0)) return ClosedConvexity::Unproved;
      turned += angle;
    }
    if (!(std::abs(turned - 2.0 * std::numbers::pi) < std::numbers::pi)) return ClosedConvexity::Unproved;
  }
  // A closed surface is never flat at every crease; guarded all the same
  if (behind && !inFront) return ClosedConvexity::Outward;
  if (inFront && !behind) return ClosedConvexity::Inward;
  return ClosedConvexity::Unproved;
}

}  // namespace radfmm
