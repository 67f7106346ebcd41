#include "visibility/occlusion_audit.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "core/timer.hpp"
#include "visibility/support_tree.hpp"

namespace radfmm {

namespace {

// Slack of every inequality, in kernel-frame units (the scene spans
// [-1, 1]): rounding of vertices that lie on a plane by construction (a
// quad's grid, two walls sharing an edge), far below any real offset
// (scene B's 3.2 mm non-planar wall is 1e-2 here).
constexpr double kTolerance = 1e-9;
// Fixed directions tried as separating-plane normals, besides the
// pair-specific ones.
constexpr int kFixedDirections = 64;

struct ShapeGeometry {
  std::vector<Vec3> vertices;  // 3 per triangle, kernel frame
  std::vector<Vec3> normals;   // 1 per triangle
  SupportTree support{{}};     // over the vertices
  Vec3 centre = Vec3::Zero();
  bool planar = false;
  Vec3 planeNormal = Vec3::Zero();
  double planeOffset = 0.0;    // planeNormal . x on the plane
  bool convexOutward = false;  // every vertex behind every triangle's plane
  bool convexInward = false;   // every vertex in front of every triangle's plane

  double maxAlong(const Vec3& u) const { return support.maxAlong(u); }
  double minAlong(const Vec3& u) const { return -support.maxAlong(-u); }
  // Every vertex of `other` in front of (>= -tol) every triangle plane of this shape.
  bool containsInFront(const ShapeGeometry& other) const {
    for (std::size_t f = 0; f < normals.size(); ++f) {
      if (other.support.anyAbove(-normals[f], -normals[f].dot(vertices[3 * f]) + kTolerance)) {
        return false;
      }
    }
    return true;
  }
};

std::vector<ShapeGeometry> shapeGeometries(const Patches& patches, int shapes) {
  const KernelFrame frame = kernelFrame(patches);
  std::vector<ShapeGeometry> g(static_cast<std::size_t>(shapes));
  for (Index i = 0; i < patches.size(); ++i) {
    ShapeGeometry& s = g[static_cast<std::size_t>(patches.shape[static_cast<std::size_t>(i)])];
    for (int c = 0; c < 3; ++c) {
      s.vertices.push_back(frame.fromWorld(Vec3(patches.vertices(i, 3 * c),
                                                patches.vertices(i, 3 * c + 1),
                                                patches.vertices(i, 3 * c + 2))));
    }
    s.normals.push_back(patches.normal.row(i).transpose());
  }
#pragma omp parallel for schedule(dynamic, 1)
  for (int k = 0; k < shapes; ++k) {
    ShapeGeometry& s = g[static_cast<std::size_t>(k)];
    if (s.vertices.empty()) continue;
    for (const Vec3& v : s.vertices) s.centre += v;
    s.centre /= static_cast<double>(s.vertices.size());
    // Planar: every vertex on the first triangle's plane, every triangle facing its way
    const Vec3 n = s.normals[0];
    const double a = n.dot(s.vertices[0]);
    s.planar = true;
    for (const Vec3& v : s.vertices) s.planar = s.planar && std::abs(n.dot(v) - a) <= kTolerance;
    for (const Vec3& m : s.normals) s.planar = s.planar && m.dot(n) > 0.0;
    if (s.planar) {
      s.planeNormal = n;
      s.planeOffset = a;
    }
    // Convex from outside or from inside
    s.support = SupportTree(s.vertices);
    bool out = true, in = true;
    for (std::size_t f = 0; f < s.normals.size() && (out || in); ++f) {
      const Vec3& m = s.normals[f];
      const double b = m.dot(s.vertices[3 * f]);
      out = out && !s.support.anyAbove(m, b + kTolerance);
      in = in && !s.support.anyAbove(-m, -b + kTolerance);
    }
    s.convexOutward = out && !s.planar;
    s.convexInward = in && !s.planar;
  }
  return g;
}

// Deterministic, nearly uniform directions: a Fibonacci sphere.
std::vector<Vec3> fixedDirections() {
  std::vector<Vec3> u;
  const double golden = std::numbers::pi * (3.0 - std::sqrt(5.0));
  for (int k = 0; k < kFixedDirections; ++k) {
    const double z = 1.0 - 2.0 * (k + 0.5) / kFixedDirections;
    const double r = std::sqrt(1.0 - z * z);
    u.emplace_back(r * std::cos(golden * k), r * std::sin(golden * k), z);
  }
  return u;
}

// s and t cannot exchange: no point of one is in front of the other.
bool cannotFace(const ShapeGeometry& s, const ShapeGeometry& t, bool same) {
  if (same) return s.planar || s.convexOutward;
  const auto behind = [](const ShapeGeometry& plane, const ShapeGeometry& other) {
    return plane.planar &&
           !other.support.anyAbove(plane.planeNormal, plane.planeOffset + kTolerance);
  };
  return behind(s, t) || behind(t, s);
}

// A plane with o on its closed low side and s, t on the closed high side
// along u.
bool separates(const Vec3& u, const ShapeGeometry& o, const ShapeGeometry& s,
               const ShapeGeometry& t) {
  const double norm = u.norm();
  if (!(norm > 0.0)) return false;
  const Vec3 unit = u / norm;
  return o.maxAlong(unit) <= std::min(s.minAlong(unit), t.minAlong(unit)) + kTolerance;
}

// Whether o may cut a segment between facing points of s and t (facts 1-3
// of the header); `so`, `to`: o is s, o is t.
bool mayCut(const ShapeGeometry& o, const ShapeGeometry& s, const ShapeGeometry& t, bool so,
            bool to, const std::vector<Vec3>& directions) {
  if (so || to) {
    if (o.planar || o.convexOutward) return false;
    const ShapeGeometry& other = so ? t : s;
    return !(o.convexInward && o.containsInFront(other));
  }
  if (o.vertices.empty()) return false;
  // Pair-specific planes first: the capsule direction and centre differences
  const Vec3 d = t.centre - s.centre;
  const double len2 = d.squaredNorm();
  const double along = len2 > 0.0 ? std::clamp((o.centre - s.centre).dot(d) / len2, 0.0, 1.0) : 0.0;
  for (const Vec3& u : {Vec3(s.centre + along * d - o.centre), Vec3(s.centre - o.centre),
                        Vec3(t.centre - o.centre)}) {
    if (separates(u, o, s, t)) return false;
  }
  for (const Vec3& u : directions) {
    if (separates(u, o, s, t)) return false;
  }
  return true;
}

}  // namespace

OcclusionAudit auditOcclusion(const Patches& patches, const std::vector<std::string>& shapeNames) {
  Timer timer;
  OcclusionAudit audit;
  audit.shapes = static_cast<int>(shapeNames.size());
  const int n = audit.shapes;
  audit.needsRays.assign(static_cast<std::size_t>(n * n), 0);
  audit.cutters.assign(static_cast<std::size_t>(n * n), {});
  const std::vector<ShapeGeometry> g = shapeGeometries(patches, n);
  for (const ShapeGeometry& s : g) audit.convexOutward.push_back(s.convexOutward ? 1 : 0);
  // Directions: fixed ones and every planar shape's normal, both ways
  std::vector<Vec3> directions = fixedDirections();
  for (const ShapeGeometry& s : g) {
    if (!s.planar) continue;
    directions.push_back(s.planeNormal);
    directions.push_back(-s.planeNormal);
  }
  std::vector<std::string> reason(static_cast<std::size_t>(n * n));
  std::vector<int> cutBy(static_cast<std::size_t>(n * n), -1);
#pragma omp parallel for schedule(dynamic, 1)
  for (int s = 0; s < n; ++s) {
    for (int t = s; t < n; ++t) {
      const ShapeGeometry& gs = g[static_cast<std::size_t>(s)];
      const ShapeGeometry& gt = g[static_cast<std::size_t>(t)];
      if (gs.vertices.empty() || gt.vertices.empty() || cannotFace(gs, gt, s == t)) continue;
      // Every shape that may cut (the far field's culling needs them all);
      // the first one found is the reason given
      std::vector<int>& cut = audit.cutters[static_cast<std::size_t>(s * n + t)];
      for (int o = 0; o < n; ++o) {
        if (!mayCut(g[static_cast<std::size_t>(o)], gs, gt, o == s, o == t, directions)) continue;
        if (cut.empty()) {
          audit.needsRays[static_cast<std::size_t>(s * n + t)] = 1;
          audit.needsRays[static_cast<std::size_t>(t * n + s)] = 1;
          cutBy[static_cast<std::size_t>(s * n + t)] = o;
          reason[static_cast<std::size_t>(s * n + t)] = fmt::format(
              "'{}' may cut segments between '{}' and '{}'", shapeNames[static_cast<std::size_t>(o)],
              shapeNames[static_cast<std::size_t>(s)], shapeNames[static_cast<std::size_t>(t)]);
        }
        cut.push_back(o);
      }
      if (s != t) audit.cutters[static_cast<std::size_t>(t * n + s)] = cut;
    }
  }
  for (int s = 0; s < n; ++s) {
    for (int t = s; t < n; ++t) {
      if (audit.needs(s, t)) {
        ++audit.pairsNeeding;
        audit.reasons.push_back(reason[static_cast<std::size_t>(s * n + t)]);
      } else {
        ++audit.pairsProved;
      }
    }
  }
  for (int o = 0; o < n; ++o) {
    if (std::find(cutBy.begin(), cutBy.end(), o) != cutBy.end()) {
      audit.occluders.push_back(shapeNames[static_cast<std::size_t>(o)]);
    }
  }
  audit.seconds = timer.seconds();
  return audit;
}

}  // namespace radfmm
