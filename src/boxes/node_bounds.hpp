#pragma once
// Per-node bounds for classifying pairs of clusters (method.md, section 5,
// "Where the clamps bite"): a bounding sphere of each node's patch centres
// and a cone holding each node's patch normals. A side struct over the node
// ids of a BoxTree (any tree: the one-level tree or an adaptive octree),
// kept apart from BoxTree because only the classification needs it.

#include <vector>

#include "boxes/box_tree.hpp"

namespace radfmm {

// Sphere n: every patch centre of node n lies within radius[n] of centre[n].
// The centre is the middle of the centres' bounding box (not the minimal
// sphere: at most sqrt(3)/2 of the box diagonal, twice the optimum at worst,
// and one pass). Over centres only: a patch's triangle reaches further by
// its own size.
struct BoundingSpheres {
  std::vector<Vec3> centre;
  std::vector<double> radius;
};

// Cone n: every patch normal of node n makes an angle of at most
// halfAngle[n] with axis[n] (unit). The axis is the normalised sum of the
// normals; where the sum nearly vanishes (opposite walls) the cone is the
// whole sphere, halfAngle = pi, axis +z.
struct NormalCones {
  std::vector<Vec3> axis;
  std::vector<double> halfAngle;
};

// centres / normals: #N by 3 in patch id order (tree.order indexes them).
BoundingSpheres boundingSpheres(const BoxTree& tree, const Vec3Field& centres);
NormalCones normalCones(const BoxTree& tree, const Vec3Field& normals);

}  // namespace radfmm
