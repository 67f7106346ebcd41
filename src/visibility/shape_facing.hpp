#pragma once
// Which pairs of shapes cannot face each other (shape_geometry.hpp,
// cannotFace): a convex shape seen from outside or a planar one with
// itself, a shape wholly behind a planar one. Every patch pair between
// two such shapes has F_ij = 0 in Eq. (2) (its two cosines are never both
// positive), whatever the boxes around the patches bound: mlfmm drops the
// node pairs made of them before its bounds (methods/zero_by_shape.hpp).
// The copy mlfmm and its near field get may also mark pairs its budget
// drops though they are not exactly zero (droppedSelf below): every user
// of `never` then drops them too. The same proof the visibility audit
// makes first, without its occluder search over shape triples.

#include <cstdint>
#include <vector>

#include "scene/patches.hpp"
#include "visibility/shared_shape_geometries.hpp"

namespace radfmm {

// The shape of a group of patches (a tree node, a block of sources) that
// belong to more than one shape: never proved zero.
constexpr int kSeveralShapes = -1;
static_assert(kSeveralShapes < 0, "ShapeFacing::cannotFace never proves a negative shape");

// A shape's pair with itself that mlfmm's budget models as zero though it
// is not exactly zero (methods/bilinear_self.hpp): every receiver of the
// shape spends `spend` (y's units, the radiosity bounds w) of its budget.
struct DroppedSelfPair {
  int shape = -1;
  Index triangles = 0;
  double unitBound = 0.0;  // sum_j |F_ij| <= this, per receiver
  double spend = 0.0;      // unitBound x the largest w_j of the shape
};

struct ShapeFacing {
  int shapes = 0;
  // #shapes x #shapes, symmetric: 1 where the two shapes cannot face each
  // other, or (only in the copy mlfmm and its near field get) where the
  // pair is one of droppedSelf
  std::vector<std::uint8_t> never;
  Index pairsNever = 0;  // shape pairs (s <= t) that cannot face (droppedSelf not counted)
  double seconds = 0.0;
  std::vector<DroppedSelfPair> droppedSelf;

  // s and t: shapes, or kSeveralShapes for a group of patches of several
  // (never proved: it is negative)
  bool cannotFace(int s, int t) const {
    return s >= 0 && t >= 0 && s < shapes && t < shapes &&
           never[static_cast<std::size_t>(s * shapes + t)] != 0;
  }
};

// Shapes: 1 + the largest patches.shape; none (every pair may face) when
// there are no patches or the patches carry no valid shape per patch.
ShapeFacing shapeFacing(const Patches& patches);
// The same from a solve's shared geometries (seconds counts their making
// only if this is the first get()).
ShapeFacing shapeFacing(const SharedShapeGeometries& shapes);

}  // namespace radfmm
