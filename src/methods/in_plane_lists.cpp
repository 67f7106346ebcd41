#include "methods/in_plane_lists.hpp"

#include <array>
#include <cmath>

#include "kernel/cube_axes.hpp"

namespace radfmm {

InPlaneLists splitByPlane(const InteractionList& list, const FlatLeaves& flat,
                          const PlanarNodes& planar) {
  // Kind 0: general; 1 + 2 k + (sign < 0): the plane x_k = c with normal sign e_k
  constexpr int kKinds = 7;
  const auto kindOf = [&](int node) {
    if (!flat.flat(node)) return 0;
    const int k = flat.axis[static_cast<size_t>(node)];
    const Vec3& n = planar.normal[static_cast<size_t>(node)];
    if (std::abs(n[otherAxis(k, 0)]) > kPlanarNormalTolerance ||
        std::abs(n[otherAxis(k, 1)]) > kPlanarNormalTolerance) {
      return 0;
    }
    return 1 + 2 * k + (n[k] < 0.0 ? 1 : 0);
  };
  const auto nodes = static_cast<int>(list.begin.size()) - 1;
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
    out.planes.push_back({{(kind - 1) / 2, (kind - 1) % 2 == 0 ? 1.0 : -1.0},
                          std::move(byKind[static_cast<size_t>(kind)])});
  }
  return out;
}

}  // namespace radfmm
