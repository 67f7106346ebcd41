#include "methods/band_model.hpp"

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
  const std::vector<double> nodeReach = nodeMaxima(tree, reach);  // each node's farthest edge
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
