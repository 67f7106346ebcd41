#include "visibility/box_pair_hull.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace radfmm {

namespace {

struct Point2 {
  double x, y;
  bool operator<(const Point2& o) const { return x < o.x || (x == o.x && y < o.y); }
  bool operator==(const Point2& o) const { return x == o.x && y == o.y; }
};

double cross(const Point2& o, const Point2& a, const Point2& b) {
  return (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x);
}

}  // namespace

BoxPairHull::BoxPairHull(const Vec3& loA, const Vec3& hiA, const Vec3& loB, const Vec3& hiB) {
  std::array<Vec3, 16> corners;
  for (int k = 0; k < 8; ++k) {
    corners[static_cast<std::size_t>(k)] =
        Vec3(k & 1 ? hiA[0] : loA[0], k & 2 ? hiA[1] : loA[1], k & 4 ? hiA[2] : loA[2]);
    corners[static_cast<std::size_t>(k + 8)] =
        Vec3(k & 1 ? hiB[0] : loB[0], k & 2 ? hiB[1] : loB[1], k & 4 ? hiB[2] : loB[2]);
  }
  centre_ = {0.5 * (loA + hiA), 0.5 * (loB + hiB)};
  half_ = {0.5 * (hiA - loA), 0.5 * (hiB - loB)};
  // The coordinate axes: the boxes' union
  for (int k = 0; k < 3; ++k) add(Vec3::Unit(k), corners);
  // The bridging facets, parallel to axis k: edges of the 2-D hull of the
  // boxes' projections onto the plane of axes i, j (monotone chain)
  for (int k = 0; k < 3; ++k) {
    const int i = (k + 1) % 3, j = (k + 2) % 3;
    std::array<Point2, 8> pts;
    for (int c = 0; c < 4; ++c) {
      pts[static_cast<std::size_t>(c)] = {c & 1 ? hiA[i] : loA[i], c & 2 ? hiA[j] : loA[j]};
      pts[static_cast<std::size_t>(c + 4)] = {c & 1 ? hiB[i] : loB[i], c & 2 ? hiB[j] : loB[j]};
    }
    std::sort(pts.begin(), pts.end());
    const auto n = static_cast<int>(std::unique(pts.begin(), pts.end()) - pts.begin());
    if (n < 2) continue;
    std::array<Point2, 16> hull;
    int h = 0;
    for (int pass = 0; pass < 2; ++pass) {  // lower chain, then upper
      const int start = h;
      for (int s = 0; s < n; ++s) {
        const Point2& p = pts[static_cast<std::size_t>(pass == 0 ? s : n - 1 - s)];
        while (h >= start + 2 && cross(hull[static_cast<std::size_t>(h - 2)],
                                       hull[static_cast<std::size_t>(h - 1)], p) <= 0.0) {
          --h;
        }
        hull[static_cast<std::size_t>(h++)] = p;
      }
      --h;  // the last point starts the other chain
    }
    for (int e = 0; e < h; ++e) {
      const Point2& p = hull[static_cast<std::size_t>(e)];
      const Point2& q = hull[static_cast<std::size_t>((e + 1) % h)];
      const double dx = q.x - p.x, dy = q.y - p.y;
      if (dx == 0.0 || dy == 0.0) continue;  // a coordinate axis: added
      Vec3 d = Vec3::Zero();
      d[i] = dy;
      d[j] = -dx;
      add(d.normalized(), corners);
    }
  }
}

void BoxPairHull::add(const Vec3& d, const std::array<Vec3, 16>& corners) {
  if (count_ >= static_cast<int>(axis_.size())) return;  // cannot happen: 3 + 3 x 8
  Axis& a = axis_[static_cast<std::size_t>(count_++)];
  a.d = d;
  a.lo = a.hi = d.dot(corners[0]);
  for (const Vec3& c : corners) {
    const double s = d.dot(c);
    a.lo = std::min(a.lo, s);
    a.hi = std::max(a.hi, s);
  }
}

bool BoxPairHull::separatesSphere(const Vec3& c, double r, double margin) const {
  for (int k = 0; k < count_; ++k) {
    const Axis& a = axis_[static_cast<std::size_t>(k)];
    const double s = a.d.dot(c);
    if (s + r < a.lo - margin || s - r > a.hi + margin) return true;
  }
  return false;
}

bool BoxPairHull::separatesTriangle(const Vec3& p, const Vec3& q, const Vec3& s,
                                    double margin) const {
  for (int k = 0; k < count_; ++k) {
    const Axis& a = axis_[static_cast<std::size_t>(k)];
    const double u = a.d.dot(p), v = a.d.dot(q), w = a.d.dot(s);
    if (std::max({u, v, w}) < a.lo - margin || std::min({u, v, w}) > a.hi + margin) return true;
  }
  // The cross products of the triangle's edges with the coordinate axes
  // (the boxes' edges, and the bridging facets' edges along them): the
  // hull's extent along d is the boxes' (centre . d -+ half . |d|)
  const std::array<Vec3, 3> edges = {q - p, s - q, p - s};
  for (const Vec3& e : edges) {
    for (int k = 0; k < 3; ++k) {
      const Vec3 c = e.cross(Vec3::Unit(k));
      const double len = c.norm();
      if (len == 0.0) continue;
      const Vec3 d = c / len;
      const double u = d.dot(p), v = d.dot(q), w = d.dot(s);
      double lo = std::numeric_limits<double>::infinity(), hi = -lo;
      for (int b = 0; b < 2; ++b) {
        const double m = d.dot(centre_[static_cast<std::size_t>(b)]);
        const double r = d.cwiseAbs().dot(half_[static_cast<std::size_t>(b)]);
        lo = std::min(lo, m - r);
        hi = std::max(hi, m + r);
      }
      if (std::max({u, v, w}) < lo - margin || std::min({u, v, w}) > hi + margin) return true;
    }
  }
  return false;
}

}  // namespace radfmm
