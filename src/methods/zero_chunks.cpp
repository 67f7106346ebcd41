#include "methods/zero_chunks.hpp"

#include <algorithm>
#include <cmath>

namespace radfmm {

namespace {

// Whether some row in [r0, r1) may face some source in [j0, j1): a pair
// with both a and b at least -margin |d|_1. Sources outer, so that a
// facing chunk is usually settled by its first source; rows inner, a
// leaf's contiguous arrays, vectorised.
template <typename Real>
bool someRowFaces(const PointCloud<Real>& c, Index r0, Index r1, Index j0, Index j1) {
  const Real* __restrict x = c.x.data();
  const Real* __restrict y = c.y.data();
  const Real* __restrict z = c.z.data();
  const Real* __restrict nx = c.nx.data();
  const Real* __restrict ny = c.ny.data();
  const Real* __restrict nz = c.nz.data();
  constexpr auto margin = static_cast<Real>(kZeroChunkMargin);
  for (Index j = j0; j < j1; ++j) {
    const auto s = static_cast<std::size_t>(j);
    const Real sx = x[s], sy = y[s], sz = z[s], snx = nx[s], sny = ny[s], snz = nz[s];
    int faces = 0;
#pragma omp simd reduction(| : faces)
    for (Index r = r0; r < r1; ++r) {
      const Real dx = sx - x[r], dy = sy - y[r], dz = sz - z[r];
      const Real a = nx[r] * dx + ny[r] * dy + nz[r] * dz;
      const Real b = -(snx * dx + sny * dy + snz * dz);
      const Real m = margin * (std::fabs(dx) + std::fabs(dy) + std::fabs(dz));
      faces |= static_cast<int>((a >= -m) & (b >= -m));
    }
    if (faces != 0) return true;
  }
  return false;
}

}  // namespace

template <typename Real>
ZeroChunkCounts dropZeroChunks(const PointCloud<Real>& cloud, const NodeRows& rows,
                               std::span<const int> targets, std::vector<Ranges>& compiled) {
  const auto count = static_cast<Index>(targets.size());
  Index chunks = 0, pairs = 0;
#pragma omp parallel for schedule(dynamic, 1) reduction(+ : chunks, pairs)
  for (Index k = 0; k < count; ++k) {
    const auto node = static_cast<std::size_t>(targets[static_cast<std::size_t>(k)]);
    const Index r0 = rows.begin[node], r1 = rows.end[node];
    Ranges kept;
    for (const auto& [first, last] : compiled[node]) {
      for (Index j0 = first; j0 < last; j0 += kZeroChunk) {
        const Index j1 = std::min(last, j0 + kZeroChunk);
        if (!someRowFaces(cloud, r0, r1, j0, j1)) {
          ++chunks;
          pairs += (r1 - r0) * (j1 - j0);
        } else if (!kept.empty() && kept.back().second == j0) {
          kept.back().second = j1;
        } else {
          kept.emplace_back(j0, j1);
        }
      }
    }
    compiled[node] = std::move(kept);
  }
  return {chunks, pairs};
}

template ZeroChunkCounts dropZeroChunks(const PointCloud<float>&, const NodeRows&,
                                        std::span<const int>, std::vector<Ranges>&);
template ZeroChunkCounts dropZeroChunks(const PointCloud<double>&, const NodeRows&,
                                        std::span<const int>, std::vector<Ranges>&);

}  // namespace radfmm
