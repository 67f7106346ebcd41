#include "boxes/box_grid.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "core/error.hpp"
#include "core/physical_memory.hpp"

namespace radfmm {

// Relative growth of the bounding cube so that max-coordinate centres fall
// inside the last cell rather than on its far face.
constexpr double kCubeGrowth = 1e-9;
// 1024^3 cells of 4 bytes: 4 GiB of cell index, far beyond any useful K.
constexpr int kMaxBoxesPerAxis = 1024;

Vec3 BoxGrid::centre(int b) const {
  const auto& c = cell[static_cast<size_t>(b)];
  return lo + halfWidth * Vec3(2 * c[0] + 1, 2 * c[1] + 1, 2 * c[2] + 1);
}

double BoxGrid::outerRadius() const { return std::sqrt(3.0) * halfWidth; }

BoxGrid makeBoxGrid(const Vec3Field& centres, int k) {
  if (k < 1) throw InputError("--boxes must be >= 1");
  // K^3 cells of 4 bytes are indexed: refuse what cannot be held (and the
  // int overflow of k * k * k beyond 1290)
  if (k > kMaxBoxesPerAxis) {
    throw InputError(fmt::format("--boxes {}: at most {} boxes per axis ({}^3 cells)", k,
                                 kMaxBoxesPerAxis, kMaxBoxesPerAxis));
  }
  const double cellBytes = 4.0 * k * k * k;
  if (cellBytes > 0.5 * physicalMemoryBytes()) {
    throw InputError(fmt::format("--boxes {}: the {}^3 cell index needs {:.1f} GiB, more than half "
                                 "the memory", k, k, cellBytes / (1 << 30)));
  }
  const Index n = centres.rows();
  BoxGrid grid;
  grid.k = k;
  if (n == 0) {
    grid.begin = {0};
    return grid;
  }

  // Bounding cube of the centres
  const Vec3 lo = centres.colwise().minCoeff().transpose();
  const Vec3 hi = centres.colwise().maxCoeff().transpose();
  double side = (hi - lo).maxCoeff();
  if (!(side > 0.0)) side = 1.0;  // one patch, or all centres coincident
  side *= 1.0 + kCubeGrowth;
  const Vec3 mid = 0.5 * (lo + hi);
  grid.lo = mid - Vec3::Constant(0.5 * side);
  grid.halfWidth = 0.5 * side / k;

  // Cell of each patch, as a linear index x-major
  std::vector<long> cellOf(static_cast<size_t>(n));
  for (Index i = 0; i < n; ++i) {
    long idx = 0;
    for (int d = 0; d < 3; ++d) {
      const double t = (centres(i, d) - grid.lo[d]) / (2.0 * grid.halfWidth);
      const long c = std::clamp(static_cast<long>(std::floor(t)), 0L, static_cast<long>(k - 1));
      idx = idx * k + c;
    }
    cellOf[static_cast<size_t>(i)] = idx;
  }

  // Sort patches by cell (stable: id order inside each box)
  grid.order.resize(static_cast<size_t>(n));
  for (Index i = 0; i < n; ++i) grid.order[static_cast<size_t>(i)] = i;
  std::stable_sort(grid.order.begin(), grid.order.end(), [&](Index a, Index b) {
    return cellOf[static_cast<size_t>(a)] < cellOf[static_cast<size_t>(b)];
  });

  // Non-empty boxes and their patch ranges
  std::vector<int> boxOfCell(static_cast<size_t>(k) * k * k, -1);
  grid.boxOfPatch.resize(static_cast<size_t>(n));
  for (Index s = 0; s < n; ++s) {
    const Index id = grid.order[static_cast<size_t>(s)];
    const long c = cellOf[static_cast<size_t>(id)];
    if (boxOfCell[static_cast<size_t>(c)] < 0) {
      boxOfCell[static_cast<size_t>(c)] = grid.boxes();
      grid.cell.push_back({static_cast<int>(c / (k * k)), static_cast<int>((c / k) % k),
                           static_cast<int>(c % k)});
      grid.begin.push_back(s);
    }
    grid.boxOfPatch[static_cast<size_t>(id)] = boxOfCell[static_cast<size_t>(c)];
  }
  grid.begin.push_back(n);

  // Neighbourhoods: the box and its non-empty neighbours among the 26
  grid.near.resize(grid.cell.size());
  for (int b = 0; b < grid.boxes(); ++b) {
    const auto& c = grid.cell[static_cast<size_t>(b)];
    for (int dx = -1; dx <= 1; ++dx) {
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dz = -1; dz <= 1; ++dz) {
          const int x = c[0] + dx, y = c[1] + dy, z = c[2] + dz;
          if (x < 0 || y < 0 || z < 0 || x >= k || y >= k || z >= k) continue;
          const int nb = boxOfCell[static_cast<size_t>((x * k + y) * k + z)];
          if (nb >= 0) grid.near[static_cast<size_t>(b)].push_back(nb);
        }
      }
    }
    std::sort(grid.near[static_cast<size_t>(b)].begin(), grid.near[static_cast<size_t>(b)].end());
  }
  return grid;
}

}  // namespace radfmm
