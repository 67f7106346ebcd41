#include "methods/band_model.hpp"

#include <algorithm>
#include <vector>

#include <fmt/format.h>

#include "core/error.hpp"

namespace radfmm {

BandModel parseBandModel(const std::string& name) {
  if (name == "carry") return BandModel::Carry;
  if (name == "sum") return BandModel::Sum;
  throw InputError(fmt::format("--band '{}': must be carry or sum", name));
}

const char* bandModelName(BandModel model) { return model == BandModel::Carry ? "carry" : "sum"; }

SplitDirectList splitAtBandEdge(const InteractionList& direct, const BoxTree& tree,
                                std::span<const double> reach) {
  // Each node's largest edge among its rows
  std::vector<double> nodeReach(static_cast<size_t>(tree.nodes()), 0.0);
  for (int node = 0; node < tree.nodes(); ++node) {
    const auto u = static_cast<size_t>(node);
    for (Index r = tree.patchBegin[u]; r < tree.patchEnd[u]; ++r) {
      nodeReach[u] = std::max(nodeReach[u], reach[static_cast<size_t>(r)]);
    }
  }
  SplitDirectList out;
  const auto targets = static_cast<int>(direct.begin.size()) - 1;
  out.moment.begin.assign(1, 0);
  out.point.begin.assign(1, 0);
  for (int t = 0; t < targets; ++t) {
    for (int s : direct.of(t)) {
      auto& list = cubeGap(tree, t, s) < nodeReach[static_cast<size_t>(s)] ? out.moment : out.point;
      list.source.push_back(s);
    }
    out.moment.begin.push_back(out.moment.entries());
    out.point.begin.push_back(out.point.entries());
  }
  return out;
}

}  // namespace radfmm
