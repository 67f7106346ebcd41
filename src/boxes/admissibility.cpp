#include "boxes/admissibility.hpp"

#include <algorithm>
#include <cmath>

namespace radfmm {

const char* pairClassName(PairClass c) {
  switch (c) {
    case PairClass::Zero: return "zero";
    case PairClass::Facing: return "facing";
    case PairClass::Mixed: return "mixed";
  }
  return "?";
}

NodeBoxes nodeBoxes(const BoxTree& tree, const Vec3Field& centres, const Vec3Field& normals) {
  const auto nodes = static_cast<size_t>(tree.nodes());
  const Vec3 inf = Vec3::Constant(INFINITY);
  NodeBoxes b{std::vector<Vec3>(nodes, inf), std::vector<Vec3>(nodes, -inf),
              std::vector<Vec3>(nodes, inf), std::vector<Vec3>(nodes, -inf),
              std::vector<Vec3>(nodes, Vec3::UnitZ()), std::vector<double>(nodes, 2.0),
              std::vector<double>(nodes, 0.0), std::vector<double>(nodes, 0.0)};
  std::vector<Vec3> sum(nodes, Vec3::Zero());
  // Children come after their parent (breadth first): reverse order is bottom-up
  for (int node = tree.nodes() - 1; node >= 0; --node) {
    const auto u = static_cast<size_t>(node);
    if (tree.isLeaf(node)) {
      for (Index r = tree.patchBegin[u]; r < tree.patchEnd[u]; ++r) {
        const Index id = tree.order[static_cast<size_t>(r)];
        const Vec3 c = centres.row(id).transpose(), n = normals.row(id).transpose();
        b.lo[u] = b.lo[u].cwiseMin(c);
        b.hi[u] = b.hi[u].cwiseMax(c);
        b.nlo[u] = b.nlo[u].cwiseMin(n);
        b.nhi[u] = b.nhi[u].cwiseMax(n);
        sum[u] += n;
      }
    } else {
      for (int k = tree.childBegin[u]; k < tree.childEnd[u]; ++k) {
        const auto c = static_cast<size_t>(k);
        b.lo[u] = b.lo[u].cwiseMin(b.lo[c]);
        b.hi[u] = b.hi[u].cwiseMax(b.hi[c]);
        b.nlo[u] = b.nlo[u].cwiseMin(b.nlo[c]);
        b.nhi[u] = b.nhi[u].cwiseMax(b.nhi[c]);
        sum[u] += sum[c];
      }
    }
    // e_i = n_i.(c_i - o) over the node's patches
    if (tree.patchesIn(node) > 0) {
      const Vec3 o = 0.5 * (b.lo[u] + b.hi[u]);
      double eLo = INFINITY, eHi = -INFINITY;
      for (Index r = tree.patchBegin[u]; r < tree.patchEnd[u]; ++r) {
        const Index id = tree.order[static_cast<size_t>(r)];
        const double e = normals.row(id).dot(centres.row(id) - o.transpose());
        eLo = std::min(eLo, e);
        eHi = std::max(eHi, e);
      }
      b.eLo[u] = eLo;
      b.eHi[u] = eHi;
    }
    // The cone: the chord is measured over the node's patches, not bounded
    // from the children's cones (tighter; O(N x depth) in all)
    const double len = sum[u].norm();
    if (tree.patchesIn(node) == 0 || !(len > 1e-9 * static_cast<double>(tree.patchesIn(node)))) continue;
    const Vec3 axis = sum[u] / len;
    double chord2 = 0.0;
    for (Index r = tree.patchBegin[u]; r < tree.patchEnd[u]; ++r) {
      chord2 = std::max(chord2, (normals.row(tree.order[static_cast<size_t>(r)]).transpose() - axis).squaredNorm());
    }
    b.axis[u] = axis;
    b.chord[u] = std::sqrt(chord2);
  }
  return b;
}

Interval dotRange(const Vec3& nlo, const Vec3& nhi, const Vec3& dlo, const Vec3& dhi) {
  Interval s{0.0, 0.0};
  for (int k = 0; k < 3; ++k) {
    const double p[4] = {nlo[k] * dlo[k], nlo[k] * dhi[k], nhi[k] * dlo[k], nhi[k] * dhi[k]};
    s.lo += std::min(std::min(p[0], p[1]), std::min(p[2], p[3]));
    s.hi += std::max(std::max(p[0], p[1]), std::max(p[2], p[3]));
  }
  return s;
}

namespace {

// n.d over n within `chord` of `axis` and d in [dlo, dhi]: axis.d +- chord |d|max.
Interval coneRange(const Vec3& axis, double chord, const Vec3& dlo, const Vec3& dhi, double dMax) {
  const Interval along = dotRange(axis, axis, dlo, dhi);
  return {along.lo - chord * dMax, along.hi + chord * dMax};
}

Interval intersect(Interval x, Interval y) { return {std::max(x.lo, y.lo), std::min(x.hi, y.hi)}; }

}  // namespace

namespace {

// n.d over the normals of node `own` and d = c - c_own for c in the box
// [lo, hi] of the other node's centres: the box and cone bounds of
// n.(c - o) intersected, less the node's e range.
Interval ownNormalTowards(const NodeBoxes& boxes, size_t own, const Vec3& lo, const Vec3& hi) {
  const Vec3 o = 0.5 * (boxes.lo[own] + boxes.hi[own]);
  const Vec3 rlo = lo - o, rhi = hi - o;
  const double rMax = rlo.cwiseAbs().cwiseMax(rhi.cwiseAbs()).norm();
  const Interval towards = intersect(dotRange(boxes.nlo[own], boxes.nhi[own], rlo, rhi),
                                     coneRange(boxes.axis[own], boxes.chord[own], rlo, rhi, rMax));
  return {towards.lo - boxes.eHi[own], towards.hi - boxes.eLo[own]};
}

}  // namespace

PairBounds pairBounds(const NodeBoxes& boxes, int target, int source) {
  const auto t = static_cast<size_t>(target), s = static_cast<size_t>(source);
  // d = c_j - c_i lies in the box [lo_S - hi_T, hi_S - lo_T]
  const Vec3 dlo = boxes.lo[s] - boxes.hi[t];
  const Vec3 dhi = boxes.hi[s] - boxes.lo[t];
  const double dMax = dlo.cwiseAbs().cwiseMax(dhi.cwiseAbs()).norm();
  // a = n_i.d: the box, cone and own-normal bounds intersected
  Interval a = intersect(dotRange(boxes.nlo[t], boxes.nhi[t], dlo, dhi),
                         coneRange(boxes.axis[t], boxes.chord[t], dlo, dhi, dMax));
  a = intersect(a, ownNormalTowards(boxes, t, boxes.lo[s], boxes.hi[s]));
  // b = -n_j.d = n_j.(c_i - c_j): the same from the source's side
  const Interval nd = intersect(dotRange(boxes.nlo[s], boxes.nhi[s], dlo, dhi),
                                coneRange(boxes.axis[s], boxes.chord[s], dlo, dhi, dMax));
  const Interval b = intersect({-nd.hi, -nd.lo}, ownNormalTowards(boxes, s, boxes.lo[t], boxes.hi[t]));
  return {a, b, dMax};
}

PairClass classify(const PairBounds& p) {
  const double tiny = kZeroCosineTolerance * p.dMax;
  if (p.a.hi <= tiny || p.b.hi <= tiny) return PairClass::Zero;
  if (p.a.lo > 0.0 && p.b.lo > 0.0) return PairClass::Facing;
  return PairClass::Mixed;
}

}  // namespace radfmm
