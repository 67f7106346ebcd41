#include "visibility/plane_crossings.hpp"

#include <algorithm>
#include <limits>

namespace radfmm {

int clipBox(const Vec3& lo, const Vec3& hi, const Vec3& n, double o, double sign, double c,
            std::array<Vec3, 20>& out) {
  std::array<Vec3, 8> corner;
  std::array<double, 8> h;
  for (int k = 0; k < 8; ++k) {
    corner[static_cast<std::size_t>(k)] = Vec3(k & 1 ? hi[0] : lo[0], k & 2 ? hi[1] : lo[1], k & 4 ? hi[2] : lo[2]);
    h[static_cast<std::size_t>(k)] = sign * (n.dot(corner[static_cast<std::size_t>(k)]) - o) - c;
  }
  int m = 0;
  for (int k = 0; k < 8; ++k) {
    if (h[static_cast<std::size_t>(k)] >= 0.0) out[static_cast<std::size_t>(m++)] = corner[static_cast<std::size_t>(k)];
  }
  // The 12 edges: corners k and k | bit, for each bit not in k
  for (int k = 0; k < 8; ++k) {
    for (int bit = 1; bit < 8; bit <<= 1) {
      if (k & bit) continue;
      const auto a = static_cast<std::size_t>(k), b = static_cast<std::size_t>(k | bit);
      if ((h[a] < 0.0) == (h[b] < 0.0)) continue;
      out[static_cast<std::size_t>(m++)] = corner[a] + (h[a] / (h[a] - h[b])) * (corner[b] - corner[a]);
    }
  }
  return m;
}

bool crossingsMissTriangle(const std::array<Vec3, 3>& t, const Vec3& n, double o,
                           std::span<const Vec3> p, std::span<const Vec3> q, double margin) {
  if (p.empty() || q.empty()) return true;
  for (int k = 0; k < 3; ++k) {
    const Vec3& a = t[static_cast<std::size_t>(k)];
    const Vec3& b = t[static_cast<std::size_t>((k + 1) % 3)];
    const Vec3& c = t[static_cast<std::size_t>((k + 2) % 3)];
    Vec3 m = (b - a).cross(n);
    const double len = m.norm();
    if (len == 0.0) continue;
    m /= len;
    if (m.dot(c - a) > 0.0) m = -m;  // outward
    bool all = true;
    for (const Vec3& x : p) {
      const double hx = n.dot(x) - o;
      for (const Vec3& y : q) {
        const double hy = n.dot(y) - o;
        const Vec3 z = x + (hx / (hx - hy)) * (y - x);
        if (m.dot(z - a) <= margin) {
          all = false;
          break;
        }
      }
      if (!all) break;
    }
    if (all) return true;
  }
  return false;
}

}  // namespace radfmm
