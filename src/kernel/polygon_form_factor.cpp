#include "kernel/polygon_form_factor.hpp"

#include <array>
#include <cmath>
#include <numbers>

namespace radfmm {

namespace {

using Vec = std::array<double, 3>;

Vec sub(const double* p, const double* q) { return {p[0] - q[0], p[1] - q[1], p[2] - q[2]}; }
double dot(const Vec& a, const Vec& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
double dot(const Vec& a, const double* b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
Vec cross(const Vec& a, const Vec& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
double norm(const Vec& a) { return std::sqrt(dot(a, a)); }

// A triangle clipped by a plane has at most four vertices.
struct Polygon {
  std::array<Vec, 4> v{};
  int size = 0;
};

// Sutherland-Hodgman against the half-space n . a >= 0, on vertices a_k
// already taken relative to the receiver point.
Polygon clipToFront(const std::array<Vec, 3>& a, const double* n) {
  Polygon out;
  for (int k = 0; k < 3; ++k) {
    const Vec& p = a[static_cast<size_t>(k)];
    const Vec& q = a[static_cast<size_t>((k + 1) % 3)];
    const double hp = dot(p, n);
    const double hq = dot(q, n);
    if (hp >= 0.0) out.v[static_cast<size_t>(out.size++)] = p;
    if ((hp >= 0.0) != (hq >= 0.0)) {
      // The edge crosses the plane: add the crossing point
      const double t = hp / (hp - hq);
      out.v[static_cast<size_t>(out.size++)] = {p[0] + t * (q[0] - p[0]), p[1] + t * (q[1] - p[1]),
                                                p[2] + t * (q[2] - p[2])};
    }
  }
  return out;
}

}  // namespace

double polygonFormFactor(const double x[3], const double n[3], const double v[9]) {
  // Receiver behind or on the source's plane: the source shows it its back
  const Vec e1 = sub(v + 3, v);
  const Vec e2 = sub(v + 6, v);
  const Vec sourceNormal = cross(e1, e2);  // not normalised: only its sign is used
  const std::array<Vec, 3> a = {sub(v, x), sub(v + 3, x), sub(v + 6, x)};
  if (!(-dot(sourceNormal, a[0]) > 0.0)) return 0.0;

  // The part of the source in front of the receiver's tangent plane
  const Polygon front = clipToFront(a, n);
  if (front.size < 3) return 0.0;

  // Lambert's contour integral, each edge's angle by atan2 (accurate for
  // tiny and nearly degenerate triangles, where acos of a dot product is not)
  double sum = 0.0;
  for (int k = 0; k < front.size; ++k) {
    const Vec& ak = front.v[static_cast<size_t>(k)];
    const Vec& bk = front.v[static_cast<size_t>((k + 1) % front.size)];
    const Vec c = cross(bk, ak);
    const double s = norm(c);
    // An edge through the receiver point (or of zero length) spans no angle
    if (!(s > 1e-300)) continue;
    const double gamma = std::atan2(s, dot(ak, bk));
    sum += gamma * dot(c, n) / s;
  }
  const double f = sum * (0.5 * std::numbers::inv_pi);
  // The exact value lies in [0, 1]; rounding can leave it a few ulps outside
  return f < 0.0 ? 0.0 : (f > 1.0 ? 1.0 : f);
}

}  // namespace radfmm
