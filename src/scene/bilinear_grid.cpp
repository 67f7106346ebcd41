#include "scene/bilinear_grid.hpp"

#include <algorithm>

namespace radfmm {

namespace {

Vec3 vertexOf(const Patches& patches, Index patch, int k) {
  return patches.vertices.row(patch).segment<3>(3 * k).transpose();
}

// The grid's cells along u: lattice point (0, 1) is the third vertex of
// the first cell's second triangle and the first of the next row's first
// cell, 2 u triangles on (the same vertex: exact equality). One row when
// no later triangle starts there.
int cellsAlongU(const Patches& patches, Index first, Index count) {
  const Vec3 rowTwo = vertexOf(patches, first + 1, 2);
  const Index cells = count / 2;
  for (Index k = 1; k < cells; ++k) {
    if (cells % k == 0 && vertexOf(patches, first + 2 * k, 0) == rowTwo) return static_cast<int>(k);
  }
  return static_cast<int>(cells);
}

// The grid over patches [first, first + count), or shape -1 when they are not one.
BilinearGrid recognise(const Patches& patches, int shape, Index first, Index count) {
  BilinearGrid g;
  if (count < 2 || count % 2 != 0) return g;
  g.first = first;
  g.u = cellsAlongU(patches, first, count);
  g.v = static_cast<int>(count / 2 / g.u);
  // The corners, from the triangles that hold them
  g.corners[0] = vertexOf(patches, first, 0);
  g.corners[1] = vertexOf(patches, first + 2 * (g.u - 1), 1);
  g.corners[2] = vertexOf(patches, first + count - 1, 1);
  g.corners[3] = vertexOf(patches, first + 2 * static_cast<Index>(g.u) * (g.v - 1) + 1, 2);
  const double diameter = g.diameter();
  if (!(diameter > 0.0)) return g;
  // Every vertex against its lattice point
  const auto lattice = [&](int i, int j) {
    return g.at(static_cast<double>(i) / g.u, static_cast<double>(j) / g.v);
  };
  double error = 0.0;
  for (Index c = 0; c < count / 2; ++c) {
    const int i = static_cast<int>(c % g.u), j = static_cast<int>(c / g.u);
    const std::array<std::array<Vec3, 3>, 2> expected = {
        {{lattice(i, j), lattice(i + 1, j), lattice(i + 1, j + 1)},
         {lattice(i, j), lattice(i + 1, j + 1), lattice(i, j + 1)}}};
    for (int h = 0; h < 2; ++h) {
      for (int k = 0; k < 3; ++k) {
        error = std::max(error, (vertexOf(patches, first + 2 * c + h, k) -
                                 expected[static_cast<size_t>(h)][static_cast<size_t>(k)])
                                    .norm());
      }
    }
  }
  if (!(error <= kBilinearVertexTolerance * diameter)) return g;
  g.vertexError = error;
  g.shape = shape;
  return g;
}

}  // namespace

std::vector<BilinearGrid> bilinearGrids(const Patches& patches) {
  const Index n = patches.size();
  if (static_cast<Index>(patches.shape.size()) != n) return {};
  int shapes = 0;
  for (int s : patches.shape) shapes = std::max(shapes, s + 1);
  // Each shape's first and last patch, and its count
  std::vector<Index> first(static_cast<size_t>(shapes), n), last(static_cast<size_t>(shapes), -1),
      count(static_cast<size_t>(shapes), 0);
  for (Index i = 0; i < n; ++i) {
    const int s = patches.shape[static_cast<size_t>(i)];
    if (s < 0) continue;
    const auto k = static_cast<size_t>(s);
    first[k] = std::min(first[k], i);
    last[k] = i;
    ++count[k];
  }
  std::vector<BilinearGrid> grids;
  for (int s = 0; s < shapes; ++s) {
    const auto k = static_cast<size_t>(s);
    if (count[k] == 0 || last[k] - first[k] + 1 != count[k]) continue;  // not contiguous
    BilinearGrid g = recognise(patches, s, first[k], count[k]);
    if (g.shape >= 0) grids.push_back(g);
  }
  return grids;
}

}  // namespace radfmm
