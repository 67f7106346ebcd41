#pragma once
// A shape whose patches are the triangles of a bilinear quad's grid
// (scene/grid.hpp, makeQuadGrid), recognised from the patches alone, so
// that it holds for whatever made them (the generator, a mesh file in the
// same order): the lattice points P(i / u, j / v) of
//
//   P(s, t) = c0 + s (c1 - c0) + t (c3 - c0) + s t tw,   tw = c0 - c1 + c2 - c3
//
// (tw the twist: 0 for a parallelogram, in the plane of any other planar
// quad, (3.2, 0, 0) mm out of scene B's left wall's; its floor, a planar
// trapezoid, has the same tw in its plane), cells by rows of t, each row
// by s, each cell cut into the
// triangles (i, j) (i+1, j) (i+1, j+1) and (i, j) (i+1, j+1) (i, j+1).
// Each triangle is a right triangle of parameter space, legs along the
// axes, with its right-angle corner at (i+1, j) or (i, j+1): what the
// closed form of methods/bilinear_self.hpp rests on.

#include <array>
#include <vector>

#include "scene/patches.hpp"

namespace radfmm {

struct BilinearGrid {
  int shape = -1;
  Index first = 0;   // patch id of its first triangle; the grid holds 2 u v
  int u = 0, v = 0;  // cells along c0 -> c1 and c0 -> c3
  std::array<Vec3, 4> corners;
  double vertexError = 0.0;  // the largest |vertex - P(lattice point)|, world units

  Index triangles() const { return 2 * static_cast<Index>(u) * v; }
  // The diagonal of the corners' bounding box
  double diameter() const {
    Vec3 lo = corners[0], hi = corners[0];
    for (const Vec3& c : corners) {
      lo = lo.cwiseMin(c);
      hi = hi.cwiseMax(c);
    }
    return (hi - lo).norm();
  }
  Vec3 twist() const { return corners[0] - corners[1] + corners[2] - corners[3]; }
  // P at parameters (s, t) in [0, 1]^2, as makeQuadGrid computes it
  Vec3 at(double s, double t) const {
    return (1 - s) * (1 - t) * corners[0] + s * (1 - t) * corners[1] + s * t * corners[2] +
           (1 - s) * t * corners[3];
  }
};

// A vertex farther than this from its lattice point, relative to the
// grid's diameter, and the shape is not such a grid. makeQuadGrid's own
// vertices are exact (0): the same formula, the same corners.
constexpr double kBilinearVertexTolerance = 1e-12;

// Every shape whose patches (contiguous in patch order, shapes by
// patches.shape) form such a grid, in shape order.
std::vector<BilinearGrid> bilinearGrids(const Patches& patches);

}  // namespace radfmm
