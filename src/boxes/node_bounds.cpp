#include "boxes/node_bounds.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace radfmm {
namespace {

// Normals summing to less than this fraction of their count have no
// direction worth a cone: opposing walls, a closed surface.
constexpr double kConeDegenerate = 1e-9;

template <class Visit>
void forRows(const BoxTree& tree, int node, Visit visit) {
  const auto u = static_cast<size_t>(node);
  for (Index r = tree.patchBegin[u]; r < tree.patchEnd[u]; ++r) visit(tree.order[static_cast<size_t>(r)]);
}

}  // namespace

BoundingSpheres boundingSpheres(const BoxTree& tree, const Vec3Field& centres) {
  const auto nodes = static_cast<size_t>(tree.nodes());
  BoundingSpheres s{std::vector<Vec3>(nodes, Vec3::Zero()), std::vector<double>(nodes, 0.0)};
  // Each node scans its own rows: O(N x depth) in all
  for (int node = 0; node < tree.nodes(); ++node) {
    if (tree.patchesIn(node) == 0) {
      s.centre[static_cast<size_t>(node)] = tree.centre[static_cast<size_t>(node)];
      continue;
    }
    Vec3 lo = Vec3::Constant(INFINITY), hi = Vec3::Constant(-INFINITY);
    forRows(tree, node, [&](Index id) {
      const Vec3 c = centres.row(id).transpose();
      lo = lo.cwiseMin(c);
      hi = hi.cwiseMax(c);
    });
    const Vec3 mid = 0.5 * (lo + hi);
    double r2 = 0.0;
    forRows(tree, node, [&](Index id) { r2 = std::max(r2, (centres.row(id).transpose() - mid).squaredNorm()); });
    s.centre[static_cast<size_t>(node)] = mid;
    s.radius[static_cast<size_t>(node)] = std::sqrt(r2);
  }
  return s;
}

NormalCones normalCones(const BoxTree& tree, const Vec3Field& normals) {
  const auto nodes = static_cast<size_t>(tree.nodes());
  NormalCones c{std::vector<Vec3>(nodes, Vec3::UnitZ()), std::vector<double>(nodes, 0.0)};
  for (int node = 0; node < tree.nodes(); ++node) {
    const auto u = static_cast<size_t>(node);
    Vec3 sum = Vec3::Zero();
    forRows(tree, node, [&](Index id) { sum += normals.row(id).transpose(); });
    const double len = sum.norm();
    if (!(len > kConeDegenerate * static_cast<double>(tree.patchesIn(node)))) {
      c.halfAngle[u] = tree.patchesIn(node) == 0 ? 0.0 : std::numbers::pi;
      continue;
    }
    const Vec3 axis = sum / len;
    double minCos = 1.0;
    forRows(tree, node, [&](Index id) { minCos = std::min(minCos, axis.dot(normals.row(id).transpose())); });
    c.axis[u] = axis;
    c.halfAngle[u] = std::acos(std::clamp(minCos, -1.0, 1.0));
  }
  return c;
}

}  // namespace radfmm
