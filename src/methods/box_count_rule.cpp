#include "methods/box_count_rule.hpp"

#include <algorithm>
#include <cmath>

namespace radfmm {

// K beyond which boxes hold about one patch each for any scene we meshed:
// the search stops at cbrt(N) + 2 or this, whichever is smaller.
constexpr int kMaxBoxesPerAxis = 64;

double applyCost(BoxMethod method, const BoxGrid& grid, const SurfaceOptions& surfaces) {
  const int boxes = grid.boxes();
  const auto P = static_cast<double>(surfaces.proxies);
  const auto M = static_cast<double>(surfaces.checks);
  std::vector<double> n(static_cast<size_t>(boxes)), p(n.size()), m(n.size());
  double totalN = 0.0, totalP = 0.0;
  for (int b = 0; b < boxes; ++b) {
    const auto k = static_cast<size_t>(b);
    n[k] = static_cast<double>(grid.patchesIn(b));
    p[k] = std::min(P, n[k]);
    m[k] = surfaces.rCheck == RCheckStrategy::Subset ? std::min(M, n[k]) : M;
    totalN += n[k];
    totalP += p[k];
  }
  double cost = 0.0;
  for (int b = 0; b < boxes; ++b) {
    const auto k = static_cast<size_t>(b);
    double nearN = 0.0, nearP = 0.0;
    for (int c : grid.near[k]) {
      nearN += n[static_cast<size_t>(c)];
      nearP += p[static_cast<size_t>(c)];
    }
    cost += n[k] * nearN;
    // A box whose R-checks are all its patches takes the far field exactly
    // and needs no L2P.
    // At K = 1 nothing is far: the method is the direct sum (box_methods.cpp)
    // and builds no expansion.
    const bool fitted = grid.k > 1 && !(surfaces.rCheck == RCheckStrategy::Subset && n[k] <= M);
    switch (method) {
      case BoxMethod::PreFmmS:
        cost += n[k] * (totalP - nearP);
        break;
      case BoxMethod::PreFmmR:
        cost += m[k] * (totalN - nearN) + (fitted ? n[k] * P : 0.0);
        break;
      case BoxMethod::Slfmm:
        cost += m[k] * (totalP - nearP) + (fitted ? n[k] * P : 0.0);
        break;
    }
  }
  return cost;
}

BoxCountChoice chooseBoxCount(BoxMethod method, const Vec3Field& centres,
                              const SurfaceOptions& surfaces) {
  const int kMax = std::min(
      kMaxBoxesPerAxis, static_cast<int>(std::cbrt(static_cast<double>(centres.rows()))) + 2);
  BoxCountChoice best{1, INFINITY};
  for (int k = 1; k <= kMax; ++k) {
    const double cost = applyCost(method, makeBoxGrid(centres, k), surfaces);
    if (cost < best.cost) best = {k, cost};
  }
  return best;
}

}  // namespace radfmm
