#include "visibility/occlusion_audit.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "core/timer.hpp"
#include "visibility/shape_geometry.hpp"

namespace radfmm {

namespace {

// Fixed directions tried as separating-plane normals, besides the
// pair-specific ones.
constexpr int kFixedDirections = 64;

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

// A plane with o on its closed low side and s, t on the closed high side
// along u.
bool separates(const Vec3& u, const ShapeGeometry& o, const ShapeGeometry& s,
               const ShapeGeometry& t) {
  const double norm = u.norm();
  if (!(norm > 0.0)) return false;
  const Vec3 unit = u / norm;
  return o.maxAlong(unit) <= std::min(s.minAlong(unit), t.minAlong(unit)) + kShapeTolerance;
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
  return auditOcclusion(SharedShapeGeometries(patches), shapeNames);
}

OcclusionAudit auditOcclusion(const SharedShapeGeometries& shapes,
                              const std::vector<std::string>& shapeNames) {
  if (!shapes.valid() || static_cast<int>(shapeNames.size()) < shapes.shapes()) {
    throw std::invalid_argument("auditOcclusion: a patch without a shape, or a shape without a name");
  }
  Timer timer;
  OcclusionAudit audit;
  audit.shapes = static_cast<int>(shapeNames.size());
  const int n = audit.shapes;
  audit.needsRays.assign(static_cast<std::size_t>(n * n), 0);
  audit.cutters.assign(static_cast<std::size_t>(n * n), {});
  // Named shapes beyond the patches' have no triangles: empty, as every reader expects
  const std::vector<ShapeGeometry>& made = shapes.get().shapes;
  static const ShapeGeometry kEmpty;
  const auto geometry = [&](int k) -> const ShapeGeometry& {
    return k < static_cast<int>(made.size()) ? made[static_cast<std::size_t>(k)] : kEmpty;
  };
  for (int k = 0; k < n; ++k) audit.convexOutward.push_back(geometry(k).convexOutward ? 1 : 0);
  // Directions: fixed ones and every planar shape's normal, both ways
  std::vector<Vec3> directions = fixedDirections();
  for (const ShapeGeometry& s : made) {
    if (!s.planar) continue;
    directions.push_back(s.planeNormal);
    directions.push_back(-s.planeNormal);
  }
  std::vector<std::string> reason(static_cast<std::size_t>(n * n));
  std::vector<int> cutBy(static_cast<std::size_t>(n * n), -1);
#pragma omp parallel for schedule(dynamic, 1)
  for (int s = 0; s < n; ++s) {
    for (int t = s; t < n; ++t) {
      const ShapeGeometry& gs = geometry(s);
      const ShapeGeometry& gt = geometry(t);
      if (gs.vertices.empty() || gt.vertices.empty() || cannotFace(gs, gt, s == t)) continue;
      // Every shape that may cut (the far field's culling needs them all);
      // the first one found is the reason given
      std::vector<int>& cut = audit.cutters[static_cast<std::size_t>(s * n + t)];
      for (int o = 0; o < n; ++o) {
        if (!mayCut(geometry(o), gs, gt, o == s, o == t, directions)) continue;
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
