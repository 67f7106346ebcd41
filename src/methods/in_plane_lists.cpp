#include "methods/in_plane_lists.hpp"

#include <cmath>

namespace radfmm {

InPlaneLists splitByPlane(const InteractionList& list, int nodes, const FlatLeaves& flat,
                          const PlanarNodes& planar) {
  // Kind 0: general; 1 + 2 k + (sign < 0): the plane x_k = c with normal sign e_k
  constexpr int kKinds = 7;
  const auto kindOf = [&](int node) {
    if (!flat.flat(node)) return 0;
    const int k = flat.axis[static_cast<size_t>(node)];
    const double nk = planar.normal[static_cast<size_t>(node)][k];
    if (std::abs(std::abs(nk) - 1.0) > 1e-6) return 0;
    return 1 + 2 * k + (nk < 0.0 ? 1 : 0);
  };
  std::array<InteractionList, kKinds> byKind;
  for (auto& l : byKind) l.begin.assign(1, 0);
  for (int t = 0; t < nodes; ++t) {
    for (int s : list.of(t)) byKind[static_cast<size_t>(kindOf(s))].source.push_back(s);
    for (auto& l : byKind) l.begin.push_back(static_cast<Index>(l.source.size()));
  }
  InPlaneLists out;
  out.general = std::move(byKind[0]);
  for (int kind = 1; kind < kKinds; ++kind) {
    if (byKind[static_cast<size_t>(kind)].source.empty()) continue;
    out.planes.push_back({(kind - 1) / 2, (kind - 1) % 2 == 0 ? 1.0 : -1.0});
    out.lists.push_back(std::move(byKind[static_cast<size_t>(kind)]));
  }
  return out;
}

}  // namespace radfmm
