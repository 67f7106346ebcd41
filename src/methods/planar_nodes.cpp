#include "methods/planar_nodes.hpp"

#include <algorithm>
#include <cmath>

namespace radfmm {

Index PlanarNodes::count() const { return static_cast<Index>(std::count(planar.begin(), planar.end(), char{1})); }

template <typename Real>
PlanarNodes planarNodes(const BoxTree& tree, const Real* nx, const Real* ny, const Real* nz) {
  PlanarNodes out;
  const auto nodes = static_cast<size_t>(tree.nodes());
  out.planar.assign(nodes, 0);
  out.normal.assign(nodes, Vec3::Zero());
  const auto near = [](Real a, Real b) {
    return std::abs(static_cast<double>(a) - static_cast<double>(b)) <= kPlanarNormalTolerance;
  };
  for (size_t u = 0; u < nodes; ++u) {
    const auto begin = static_cast<size_t>(tree.patchBegin[u]), end = static_cast<size_t>(tree.patchEnd[u]);
    if (begin >= end) continue;
    const Real n0 = nx[begin], n1 = ny[begin], n2 = nz[begin];
    bool same = true;
    for (auto i = begin + 1; same && i < end; ++i) same = near(nx[i], n0) && near(ny[i], n1) && near(nz[i], n2);
    if (!same) continue;
    out.planar[u] = 1;
    const auto rounded = [](Real c) { return std::round(static_cast<double>(c) / kPlanarNormalTolerance) * kPlanarNormalTolerance; };
    out.normal[u] = Vec3(rounded(n0), rounded(n1), rounded(n2)).normalized();
  }
  return out;
}

template PlanarNodes planarNodes(const BoxTree&, const float*, const float*, const float*);
template PlanarNodes planarNodes(const BoxTree&, const double*, const double*, const double*);

}  // namespace radfmm
