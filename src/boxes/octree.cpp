#include "boxes/octree.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numeric>

#include <fmt/format.h>

#include "core/error.hpp"

namespace radfmm {
namespace {

// As makeBoxGrid: relative growth of the cube so that max-coordinate centres
// fall inside the last cell rather than on its far face.
constexpr double kCubeGrowth = 1e-9;
constexpr long kFinestCells = 1L << kMaxOctreeDepth;

// Interleaves the bits of three 20-bit coordinates, x most significant in
// each triple: the Morton (Z-order) key, in which every octree node's
// patches are contiguous.
std::uint64_t mortonKey(const std::array<long, 3>& q) {
  std::uint64_t key = 0;
  for (int bit = kMaxOctreeDepth - 1; bit >= 0; --bit) {
    for (int d = 0; d < 3; ++d) key = (key << 1) | static_cast<std::uint64_t>((q[d] >> bit) & 1);
  }
  return key;
}

// The octant (0..7) of a key among the children of a node at `level`.
int octantAt(std::uint64_t key, int level) {
  return static_cast<int>((key >> (3 * (kMaxOctreeDepth - level - 1))) & 7);
}

void appendNode(BoxTree& t, const Vec3& centre, double halfWidth, int level,
                const std::array<int, 3>& cell, int parent, Index begin, Index end) {
  t.centre.push_back(centre);
  t.halfWidth.push_back(halfWidth);
  t.level.push_back(level);
  t.cell.push_back(cell);
  t.parent.push_back(parent);
  t.childBegin.push_back(0);
  t.childEnd.push_back(0);
  t.patchBegin.push_back(begin);
  t.patchEnd.push_back(end);
  t.leafIndex.push_back(-1);
}

}  // namespace

OctreeCube boundingCube(const Vec3Field& centres) {
  OctreeCube c;
  if (centres.rows() > 0) {
    // Bounding cube of the centres, as makeBoxGrid
    const Vec3 cmin = centres.colwise().minCoeff().transpose();
    const Vec3 cmax = centres.colwise().maxCoeff().transpose();
    c.side = (cmax - cmin).maxCoeff();
    if (!(c.side > 0.0)) c.side = 1.0;  // one patch, or all centres coincident
    c.side *= 1.0 + kCubeGrowth;
    c.lo = 0.5 * (cmin + cmax) - Vec3::Constant(0.5 * c.side);
  }
  return c;
}

BoxTree adaptiveOctree(const Vec3Field& centres, int leafSize) {
  return adaptiveOctree(centres, leafSize, boundingCube(centres));
}

BoxTree adaptiveOctree(const Vec3Field& centres, int leafSize, const OctreeCube& cube) {
  if (leafSize < 1) throw InputError(fmt::format("leaf size {}: must be >= 1", leafSize));
  const Index n = centres.rows();
  BoxTree t;
  const Vec3 lo = cube.lo;
  const double side = cube.side;

  // Finest-level cell and Morton key of each patch; rows sorted by key
  std::vector<std::uint64_t> keyOf(static_cast<size_t>(n));
  for (Index i = 0; i < n; ++i) {
    std::array<long, 3> q{};
    for (int d = 0; d < 3; ++d) {
      const double s = (centres(i, d) - lo[d]) / side * static_cast<double>(kFinestCells);
      q[d] = std::clamp(static_cast<long>(std::floor(s)), 0L, kFinestCells - 1);
    }
    keyOf[static_cast<size_t>(i)] = mortonKey(q);
  }
  t.order.resize(static_cast<size_t>(n));
  std::iota(t.order.begin(), t.order.end(), Index{0});
  std::stable_sort(t.order.begin(), t.order.end(), [&](Index a, Index b) {
    return keyOf[static_cast<size_t>(a)] < keyOf[static_cast<size_t>(b)];
  });
  std::vector<std::uint64_t> key(static_cast<size_t>(n));
  for (Index r = 0; r < n; ++r) key[static_cast<size_t>(r)] = keyOf[static_cast<size_t>(t.order[static_cast<size_t>(r)])];

  // Breadth first: node i's children are appended together when i is
  // reached, so they are contiguous and every parent precedes its children.
  appendNode(t, lo + Vec3::Constant(0.5 * side), 0.5 * side, 0, {0, 0, 0}, -1, 0, n);
  for (int node = 0; node < t.nodes(); ++node) {
    const auto u = static_cast<size_t>(node);
    const Index b = t.patchBegin[u], e = t.patchEnd[u];
    const int level = t.level[u];
    const bool split = e - b > leafSize && level < kMaxOctreeDepth &&
                       key[static_cast<size_t>(b)] != key[static_cast<size_t>(e - 1)];
    t.childBegin[u] = t.childEnd[u] = t.nodes();
    if (!split) continue;
    const double h = 0.5 * t.halfWidth[u];
    // Rows of one octant are contiguous (sorted keys share the node's prefix)
    for (Index r = b; r < e;) {
      const int oct = octantAt(key[static_cast<size_t>(r)], level);
      Index s = r;
      while (s < e && octantAt(key[static_cast<size_t>(s)], level) == oct) ++s;
      const std::array<int, 3> bit = {(oct >> 2) & 1, (oct >> 1) & 1, oct & 1};
      std::array<int, 3> cell{};
      Vec3 centre = t.centre[u];
      for (int d = 0; d < 3; ++d) {
        cell[d] = 2 * t.cell[u][d] + bit[d];
        centre[d] += bit[d] ? h : -h;
      }
      appendNode(t, centre, h, level + 1, cell, node, r, s);
      r = s;
    }
    t.childEnd[u] = t.nodes();
  }

  // Leaves in patch order (breadth-first order is not patch order)
  for (int node = 0; node < t.nodes(); ++node) {
    if (t.isLeaf(node)) t.leaves.push_back(node);
  }
  std::stable_sort(t.leaves.begin(), t.leaves.end(), [&](int a, int b) {
    return t.patchBegin[static_cast<size_t>(a)] < t.patchBegin[static_cast<size_t>(b)];
  });
  for (size_t l = 0; l < t.leaves.size(); ++l) t.leafIndex[static_cast<size_t>(t.leaves[l])] = static_cast<int>(l);
  return t;
}

FinestCells finestCells(const BoxTree& tree, int node) {
  const auto u = static_cast<size_t>(node);
  const int shift = kMaxOctreeDepth - tree.level[u];
  FinestCells f{};
  for (int d = 0; d < 3; ++d) f.lo[d] = static_cast<long>(tree.cell[u][d]) << shift;
  f.size = 1L << shift;
  return f;
}

bool adjacent(const BoxTree& tree, int a, int b) {
  const FinestCells fa = finestCells(tree, a), fb = finestCells(tree, b);
  for (int d = 0; d < 3; ++d) {
    // Closed intervals [lo, lo + size] meet
    if (fa.lo[d] > fb.lo[d] + fb.size || fb.lo[d] > fa.lo[d] + fa.size) return false;
  }
  return true;
}

}  // namespace radfmm
