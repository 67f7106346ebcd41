#pragma once
// The seed's "subset" strategy (method.md, section 3): choose P (or M) of a
// box's own patches "so that there is a triangle pointing in every
// direction", and, among patches pointing the same way, spread over the box.

#include <vector>

#include "core/types.hpp"
#include "surfaces/surface.hpp"

namespace radfmm {

// Indices (ascending) of min(count, #patches) of the triangles of `patches`
// (all of them, 0..n-1, when count >= n; none when count <= 0).
//
// Algorithm: greedy farthest-point sampling (Gonzalez 1985) in the combined
// distance
//     d(i, j) = kNormalWeight * |n_i - n_j| + |c_i - c_j| / lengthScale,
// starting from the patch whose centre is nearest the centroid of the
// centres; each further pick is the patch farthest (in d) from all picks so
// far. With lengthScale = h and kNormalWeight = 2 (chosen by measurement,
// see the .cpp), a right-angle turn of the normal outweighs any two
// positions on one face of the box, so the faces of a box-filling cube are
// each covered before any gets a second pick; on a plane (one normal) the
// picks spread over the plane; on curved patches direction and position
// share the picks. As for any farthest-point sampling, every unpicked patch
// lies within some r of a pick and any two picks are at least r apart (a
// 2-approximation of the best covering). Ties (distances equal to 1e-9
// relative) go to the lowest index, so the result is deterministic and the
// same for the same patches shifted or scaled. Cost O(n * count).
//
// lengthScale > 0 (the box half-width is the intended value).
std::vector<Index> coveringSubset(const Surface& patches, Index count, double lengthScale);

}  // namespace radfmm
