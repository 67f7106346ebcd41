#pragma once
// Flat patches on regular grids: a quad cut into u x v cells (a bilinear grid,
// so a slightly non-planar quad such as the Cornell box's left wall is
// followed), and a box whose faces are such grids sharing their edges. Each
// cell is split into two triangles along the same diagonal, which keeps the
// point-rule's edge excess at its smallest (method.md, section 1).

#include <array>

#include "scene/scene_file.hpp"
#include "scene/scene_mesh.hpp"

namespace radfmm {

// Cells along c0->c1 (u) and c0->c3 (v).
struct QuadGrid {
  int u = 1, v = 1;
};

// Mean lengths of the quad's two pairs of opposite sides: (c0c1 & c3c2,
// c0c3 & c1c2).
std::array<double, 2> quadSideLengths(const QuadSpec& quad);
// Area of the two triangles (c0, c1, c2) and (c0, c2, c3); exact when planar.
double quadArea(const QuadSpec& quad);
// The grid with `level` cells along the longer sides and the nearest count
// giving square cells along the shorter ones: 2 u v triangles.
QuadGrid quadGrid(const QuadSpec& quad, int level);
// Triangles (v1-v0) x (v2-v0) face the quad's front; cells by rows of v,
// each row by u.
SceneMesh makeQuadGrid(const QuadSpec& quad, const QuadGrid& grid);

// Cells along the unit cube's x, y and z edges.
using BoxGrid = std::array<int, 3>;

// Edge lengths of the box (the columns of its linear part).
std::array<double, 3> boxEdgeLengths(const BoxSpec& box);
double boxArea(const BoxSpec& box);  // faces not open
// `level` cells along the longest edge, the others near-square.
BoxGrid boxGrid(const BoxSpec& box, int level);
Index boxTriangles(const BoxSpec& box, const BoxGrid& grid);
// Faces in the order -x +x -y +y -z +z, open ones skipped; normals outward,
// or inward when `box.inward`.
SceneMesh makeBoxGrid(const BoxSpec& box, const BoxGrid& grid);

}  // namespace radfmm
