#pragma once
// The audit behind --visibility auto (issue 12, part 5): for each pair of
// shapes (s, t), can any shape cut a segment between a point of s and a
// point of t that face each other? It proves "never" from the patches'
// own triangles, by three facts:
//
//  1. A planar shape (all its vertices on one plane) cuts no segment that
//     leaves it: the segment meets its plane only at its end.
//  2. A convex shape seen from outside (every vertex behind every one of its
//     triangles' planes: a sphere, a closed box) cuts no segment leaving one
//     of its faces to the front; seen from inside (every vertex in front of
//     every plane: a room), none whose far end lies inside it too.
//  3. Any other shape o cuts no segment between s and t if a plane has o on
//     one closed side and s and t on the other: both ends of a segment on
//     the plane would put the whole segment in it, which two patches facing
//     each other (strictly positive cosines, interior sample points) never
//     do. The planes tried: the planar shapes' own planes, the direction
//     from the segment between two shapes' centres to a third's (the
//     capsule argument of scene A's README), centre differences and 64 fixed
//     directions (a Fibonacci sphere); a plane not found means "may
//     cut", never "cuts".
//
// Pairs that cannot face each other at all (t wholly behind planar s, or a
// convex shape with itself; facts 1 and 2 and that one are
// visibility/shape_geometry.hpp's, shared with the fast methods' zero pairs,
// visibility/shape_facing.hpp) need nothing. The answer is per pair of shapes,
// so visibility rays are cast only where the proof fails.

#include <cstdint>
#include <string>
#include <vector>

#include "scene/patches.hpp"
#include "visibility/shared_shape_geometries.hpp"

namespace radfmm {

struct OcclusionAudit {
  int shapes = 0;
  // #shapes x #shapes, symmetric: 1 where rays are needed.
  std::vector<std::uint8_t> needsRays;
  // For each pair needing rays, in order: "'light' may cut segments between
  // 'ceiling' and 'floor'".
  std::vector<std::string> reasons;
  // The shapes named first in some reason, in shape order: what may occlude.
  std::vector<std::string> occluders;
  // For each pair [s * shapes + t], every shape o that may cut its segments
  // (ascending; empty where the pair is proved or cannot face): the far
  // field's culling (visibility/far_field_classifier) looks for these
  // shapes' triangles only.
  std::vector<std::vector<int>> cutters;
  // Per shape: convex seen from outside (fact 2: a closed box, a sphere).
  // Its proof holds for facing points only: a sample point of another
  // triangle behind one of its faces' planes may see that face through
  // the shape itself (the far field's culling adds it back there).
  std::vector<std::uint8_t> convexOutward;
  Index pairsProved = 0;   // shape pairs (s <= t) proved free of occlusion or not facing
  Index pairsNeeding = 0;  // shape pairs (s <= t) needing rays
  double seconds = 0.0;

  bool anyNeedsRays() const { return pairsNeeding > 0; }
  bool needs(int s, int t) const { return needsRays[static_cast<std::size_t>(s * shapes + t)] != 0; }
  const std::vector<int>& cuttersOf(int s, int t) const {
    return cutters[static_cast<std::size_t>(s * shapes + t)];
  }
};

// shapeNames: index = Patches::shape value, at least one name per shape
// (std::invalid_argument otherwise, or for a patch without a shape).
// shapes: the solve's geometries, shared with its zero pairs; seconds
// counts their making only if the audit is the first to get() them.
OcclusionAudit auditOcclusion(const SharedShapeGeometries& shapes,
                              const std::vector<std::string>& shapeNames);
// As above, with geometries of its own.
OcclusionAudit auditOcclusion(const Patches& patches, const std::vector<std::string>& shapeNames);

}  // namespace radfmm
